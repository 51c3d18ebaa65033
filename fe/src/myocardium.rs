//! The soft robotic myocardium: an idealized LV shell of a passive matrix
//! with embedded actuator families, an optional epicardial restraint layer,
//! a support, a fluid cavity and rotation markers, solved quasi-statically.
//!
//! Geometry ([`LvShape`]): a truncated prolate ellipsoid with the base plane
//! at z = 0 (the equator) and the apex on $-z$; the epicardium has short
//! radius $R$ and long radius $H$ (= base-to-apex height), the endocardium
//! $R - h$ and $H - h$ for the wall thickness $h$ (uniform at base and apex).
//! A restraint of thickness $h_r$ is one extra, resolved layer of hexahedra
//! outside the epicardium (a solid layer, not a membrane).
//!
//! The static solve ramps the actuators' free strains linearly from 0 to
//! the target activation (the seeds' linear actuation ramp, quasi-static).

use crate::actuator::lv::{LvPlacement, lv_actuators, lv_position};
use crate::actuator::{Actuator, ActuatorType, EmbedReport, embed_actuators};
use crate::cavity::{self, PA_PER_MMHG};
use crate::error::{FeError, check_positive, check_range};
use crate::markers::{MarkerSet, PlaneRotation};
use crate::material::MaterialSpec;
use crate::mesh::{EllipsoidSpec, Mesh};
use crate::model::{Constraint, Load, Model, Part};
use crate::results::Solution;
use crate::solver::statics::{StaticSettings, StaticSolver};

/// LV outer shape (metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LvShape {
    pub outer_radius_m: f64,
    pub base_to_apex_m: f64,
    pub wall_thickness_m: f64,
}

/// Mesh divisions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LvMesh {
    pub circumferential: usize,
    pub longitudinal: usize,
    pub transmural: usize,
}

/// A family of equally spaced actuators of one type.
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorFamily {
    pub name: String,
    pub kind: ActuatorType,
    pub placement: LvPlacement,
    /// Per-actuator activation scale (pathology: 0 = off); empty = all 1.
    pub scales: Vec<f64>,
}

/// Epicardial restraint layer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestraintLayer {
    pub thickness_m: f64,
    pub material: MaterialSpec,
}

/// How the LV is held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Support {
    /// Base nodes fixed (the seeds' default).
    FixedBase,
    /// Base free; springs [N/m per m^2 of epicardium, i.e. Pa/m] in all
    /// directions on the epicardial nodes with height (distance below the
    /// base plane) in [from, to].
    FlexibleBand {
        stiffness_pa_per_m: f64,
        from_base_m: f64,
        to_base_m: f64,
    },
}

/// Cavity condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CavityMode {
    /// p = 0; report dLVV.
    NoLoad,
    /// Enclosed fluid of bulk modulus [Pa]; report dLVP.
    Blocked { bulk_modulus_pa: f64 },
    /// Cavity pressure [Pa] reached at the end of the ramp.
    Prescribed { pressure_pa: f64 },
}

/// A complete structural design.
#[derive(Debug, Clone, PartialEq)]
pub struct Myocardium {
    pub shape: LvShape,
    pub mesh: LvMesh,
    pub matrix: MaterialSpec,
    pub families: Vec<ActuatorFamily>,
    pub restraint: Option<RestraintLayer>,
    pub support: Support,
    pub cavity: CavityMode,
    /// Marker planes: (name, height above the epicardial apex [m]), 4 markers each.
    pub marker_planes: Vec<(String, f64)>,
    /// Angle of marker 1 [rad].
    pub marker_phase_rad: f64,
    /// Target activation in [0, 1].
    pub activation: f64,
    /// Sub-points per direction per Gauss-point octant for membership.
    pub subsamples: usize,
}

/// A built model with its bookkeeping.
#[derive(Debug, Clone)]
pub struct BuiltMyocardium {
    pub model: Model,
    pub actuators: Vec<Actuator>,
    pub embed: EmbedReport,
    pub markers: MarkerSet,
    /// Cap plane height [m] (0: the base plane).
    pub z_cap_m: f64,
    /// Undeformed cavity volume [m^3].
    pub cavity_volume0_m3: f64,
    /// The wall shell (endo to epi).
    pub wall: EllipsoidSpec,
}

/// Results of one run.
#[derive(Debug, Clone)]
pub struct MyocardiumResult {
    pub cavity_volume0_m3: f64,
    pub cavity_volume_m3: f64,
    /// Volume reduction $(V_0 - V)/V_0$ in % (positive = ejection).
    pub dlvv_percent: f64,
    /// Cavity pressure [mmHg] (blocked or prescribed; 0 in no-load).
    pub dlvp_mmhg: f64,
    pub rotations: Vec<PlaneRotation>,
    pub solution: Solution,
}

impl Myocardium {
    /// The wall shell as an [`EllipsoidSpec`] (endo to epi).
    pub fn wall_spec(&self) -> Result<EllipsoidSpec, FeError> {
        let s = self.shape;
        check_positive("outer_radius_m", s.outer_radius_m)?;
        check_positive("base_to_apex_m", s.base_to_apex_m)?;
        check_range(
            "wall_thickness_m",
            s.wall_thickness_m,
            0.0,
            0.8 * s.outer_radius_m.min(s.base_to_apex_m),
            false,
            false,
            "in (0, 0.8 min(outer radius, base-to-apex))",
        )?;
        Ok(EllipsoidSpec {
            endo_short_radius_m: s.outer_radius_m - s.wall_thickness_m,
            endo_long_radius_m: s.base_to_apex_m - s.wall_thickness_m,
            epi_short_radius_m: s.outer_radius_m,
            epi_long_radius_m: s.base_to_apex_m,
            base_z_m: 0.0,
            circumferential_divisions: self.mesh.circumferential,
            longitudinal_divisions: self.mesh.longitudinal,
            transmural_divisions: self.mesh.transmural,
            helix_endo_rad: 0.0,
            helix_epi_rad: 0.0,
        })
    }

    /// Mesh (with the restraint layer, if any) and the wall spec.
    fn build_mesh(&self) -> Result<(Mesh, EllipsoidSpec, EllipsoidSpec), FeError> {
        let wall = self.wall_spec()?;
        let Some(r) = self.restraint else {
            let mesh = wall.build()?;
            return Ok((mesh, wall, wall));
        };
        check_positive("restraint thickness_m", r.thickness_m)?;
        let mut outer = wall;
        outer.epi_short_radius_m += r.thickness_m;
        outer.epi_long_radius_m += r.thickness_m;
        outer.transmural_divisions += 1;
        let mut mesh = outer.build()?;
        // re-place the nodes: layers 0..=nt through the wall, nt+1 on the restraint's outside
        let (nc, nl, nt) = (
            wall.circumferential_divisions,
            wall.longitudinal_divisions,
            wall.transmural_divisions,
        );
        let per_layer = 1 + nl * nc;
        let dv = 2.0 * std::f64::consts::PI / nc as f64;
        for (n, p) in mesh.nodes.iter_mut().enumerate() {
            let k = n / per_layer;
            let rem = n % per_layer;
            let (i, j) = if rem == 0 {
                (0, 0)
            } else {
                ((rem - 1) % nc, 1 + (rem - 1) / nc)
            };
            let (s, v) = (j as f64 / nl as f64, i as f64 * dv);
            *p = if k <= nt {
                lv_position(&wall, k as f64 / nt as f64, s, v)
            } else {
                lv_position(&outer, 1.0, s, v)
            };
        }
        mesh.check()?;
        Ok((mesh, wall, outer))
    }

    /// Builds the model, embeds the actuators and places the markers.
    pub fn build(&self) -> Result<BuiltMyocardium, FeError> {
        let (mut mesh, wall, mesh_spec) = self.build_mesh()?;
        let nt = wall.transmural_divisions;
        let mut parts = vec![Part {
            element_set: "all".into(),
            material: self.matrix,
        }];
        if let Some(r) = self.restraint {
            parts.push(Part {
                element_set: format!("layer_{nt}"),
                material: r.material,
            });
        }
        // endocardial node ring at the base (the cavity rim)
        let mut loads = Vec::new();
        let mut constraints = Vec::new();
        match self.support {
            Support::FixedBase => constraints.push(Constraint::fixed("base")),
            Support::FlexibleBand {
                stiffness_pa_per_m,
                from_base_m,
                to_base_m,
            } => {
                check_positive("support stiffness_pa_per_m", stiffness_pa_per_m)?;
                check_range(
                    "support to_base_m",
                    to_base_m,
                    from_base_m,
                    self.shape.base_to_apex_m,
                    false,
                    false,
                    "in (from_base_m, base_to_apex)",
                )?;
                // nodal tributary areas of the outer surface, grouped by ring
                let faces = mesh.surface_set("epi")?.to_vec();
                let mut area = vec![0.0f64; mesh.nodes.len()];
                for f in &faces {
                    let xf: [[f64; 3]; 4] = std::array::from_fn(|a| mesh.nodes[f[a]]);
                    let na = crate::element::quad4::nodal_area_vectors(&xf);
                    for a in 0..4 {
                        area[f[a]] +=
                            (na[a][0].powi(2) + na[a][1].powi(2) + na[a][2].powi(2)).sqrt();
                    }
                }
                let (nc, nl) = (wall.circumferential_divisions, wall.longitudinal_divisions);
                let per_layer = 1 + nl * nc;
                let k = mesh_spec.transmural_divisions;
                let mut any = false;
                for j in 1..=nl {
                    let ids: Vec<usize> = (0..nc)
                        .map(|i| k * per_layer + 1 + (j - 1) * nc + i)
                        .collect();
                    let depth = -mesh.nodes[ids[0]][2];
                    if depth < from_base_m || depth > to_base_m {
                        continue;
                    }
                    let name = format!("band_ring_{j}");
                    let a = area[ids[0]];
                    mesh.node_sets.insert(name.clone(), ids);
                    loads.push(Load::Spring {
                        node_set: name,
                        stiffness_n_per_m: stiffness_pa_per_m * a,
                    });
                    any = true;
                }
                if !any {
                    return Err(FeError::InvalidParameter {
                        name: "support band (from_base_m)",
                        value: from_base_m,
                        allowed: "a band that contains at least one epicardial node ring",
                    });
                }
            }
        }
        if let CavityMode::Prescribed { pressure_pa } = self.cavity {
            loads.push(Load::Pressure {
                surface: "endo".into(),
                pressure_pa,
            });
        }
        let mut model = Model::new(mesh, parts, loads, constraints)?;
        let z_cap = 0.0;
        if let CavityMode::Blocked { bulk_modulus_pa } = self.cavity {
            model.set_blocked_cavity("endo", z_cap, bulk_modulus_pa)?;
        }
        let mut actuators = Vec::new();
        for fam in &self.families {
            let mut acts = lv_actuators(&wall, &fam.name, &fam.kind, &fam.placement, 96)?;
            if !fam.scales.is_empty() {
                if fam.scales.len() != acts.len() {
                    return Err(FeError::WrongLength {
                        name: "actuator family scales",
                        got: fam.scales.len(),
                        expected: acts.len(),
                    });
                }
                for (a, &s) in acts.iter_mut().zip(&fam.scales) {
                    a.scale = s;
                }
            }
            actuators.extend(acts);
        }
        let embed = embed_actuators(&mut model, &actuators, self.activation, self.subsamples)?;
        let mut markers = MarkerSet::default();
        let z_apex = -self.shape.base_to_apex_m;
        for (name, h) in &self.marker_planes {
            markers.add_lv_plane(
                &model.mesh,
                &mesh_spec,
                &wall,
                nt - 1,
                name,
                z_apex + h,
                4,
                self.marker_phase_rad,
            )?;
        }
        let v0 = cavity::volume(model.mesh.surface_set("endo")?, &model.mesh.nodes, z_cap);
        Ok(BuiltMyocardium {
            model,
            actuators,
            embed,
            markers,
            z_cap_m: z_cap,
            cavity_volume0_m3: v0,
            wall,
        })
    }

    /// Builds and solves.
    pub fn run(
        &self,
        settings: &StaticSettings,
    ) -> Result<(BuiltMyocardium, MyocardiumResult), FeError> {
        let built = self.build()?;
        let res = built.solve(settings)?;
        Ok((built, res))
    }
}

impl BuiltMyocardium {
    /// Solves the built model and evaluates volume, pressure and rotations.
    pub fn solve(&self, settings: &StaticSettings) -> Result<MyocardiumResult, FeError> {
        let mut solver = StaticSolver::new(&self.model, *settings)?;
        let sol = solver.solve(&self.model)?;
        Ok(self.evaluate(sol))
    }

    /// Volume, pressure and rotations of a solution.
    pub fn evaluate(&self, sol: Solution) -> MyocardiumResult {
        let faces = self.model.mesh.surface_set("endo").expect("endo surface");
        let v = cavity::volume(faces, &sol.position, self.z_cap_m);
        let p = match self.model.blocked_cavity() {
            Some(c) => c.pressure(v),
            None => self
                .model
                .loads
                .iter()
                .find_map(|l| match l {
                    Load::Pressure {
                        surface,
                        pressure_pa,
                    } if surface == "endo" => Some(*pressure_pa),
                    _ => None,
                })
                .unwrap_or(0.0),
        };
        let v0 = self.cavity_volume0_m3;
        MyocardiumResult {
            cavity_volume0_m3: v0,
            cavity_volume_m3: v,
            dlvv_percent: 100.0 * (v0 - v) / v0,
            dlvp_mmhg: p / PA_PER_MMHG,
            rotations: self
                .markers
                .plane_rotations(&self.model.mesh, &sol.position),
            solution: sol,
        }
    }
}
