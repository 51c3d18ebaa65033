//! The soft robotic myocardium: an idealized LV shell of a passive matrix
//! with embedded actuator families, an optional epicardial restraint layer,
//! a support, a fluid cavity and rotation markers, solved quasi-statically.
//!
//! Geometry ([`LvShape`]): a truncated prolate ellipsoid with the base plane
//! at z = 0 (the equator) and the apex on $-z$; the epicardium has short
//! radius $R$ and long radius $H$ (= base-to-apex height), the endocardium
//! $R - h$ and $H - h$ for the wall thickness $h$ (uniform at base and apex).
//! A restraint is either a frictionless, outward-only contact with an
//! elastic shell around the epicardium ([`RestraintModel::Contact`], see
//! [`crate::restraint`]) or one extra, resolved layer of hexahedra of
//! thickness $h_r$ bonded outside it ([`RestraintModel::BondedSolid`]).
//!
//! The static solve ramps the actuators' free strains linearly from 0 to
//! the target activation (the seeds' linear actuation ramp, quasi-static).

use crate::actuator::lv::{LvPlacement, lv_actuators, lv_position};
use crate::actuator::{Actuator, ActuatorType, ActuatorVolume, EmbedReport, embed_actuators};
use crate::cavity::{self, PA_PER_MMHG};
use crate::contact::SelfContactSpec;
use crate::error::{FeError, check_positive, check_range};
use crate::markers::{MarkerSet, PlaneRotation};
use crate::material::MaterialSpec;
use crate::mesh::{ApexCap, EllipsoidSpec, Mesh};
use crate::model::{Constraint, Load, Model, Part};
use crate::restraint::ShellSpec;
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
    /// How the mesh closes the apex ([`ApexCap::Pole`] in the cases).
    pub apex: ApexCap,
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

/// Epicardial restraint layer (seed 1: TPU sheet 0.3 mm / 18.8 MPa, rigid
/// shell 2 mm / 2.5 GPa).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestraintLayer {
    pub thickness_m: f64,
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
    pub model: RestraintModel,
}

/// How a restraint acts on the wall.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RestraintModel {
    /// A frictionless shell around the undeformed epicardium that pushes back
    /// on outward motion only, with its membrane's normal stiffness (see
    /// [`crate::restraint`]): it limits bulging and elongation, not the
    /// epicardium's circumferential shortening.
    Contact,
    /// A resolved layer of hexahedra bonded to the epicardium (compressible
    /// neo-Hookean from E and nu): also resists shortening and compression.
    BondedSolid,
}

impl RestraintLayer {
    fn bonded_material(&self) -> MaterialSpec {
        MaterialSpec::NeoHookeanFromYoungs {
            youngs_modulus_pa: self.youngs_modulus_pa,
            poisson_ratio: self.poisson_ratio,
            density_kg_m3: 1200.0,
        }
    }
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
    /// Whether the actuators' Gauss points carry the sampled or the nominal
    /// actuator volume (see [`ActuatorVolume`]).
    pub actuator_volume: ActuatorVolume,
    /// Frictionless penalty contact of the endocardium with itself (static
    /// solves; see [`crate::contact`]), the penalty from the matrix's
    /// $E = 3\mu$; `None`: no contact, a collapsing cavity may pass through
    /// itself.
    pub self_contact: Option<SelfContactSpec>,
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
    /// Where the endocardium has passed through itself (without self-contact,
    /// or where the contact's penalty gave way; see [`crate::penetration`]):
    /// none for a physical result.
    pub endocardial_penetration: crate::penetration::Penetration,
    pub solution: Solution,
}

impl MyocardiumResult {
    /// Blocked mode: the largest cavity pressure over the ramp, as (load
    /// factor, i.e. the fraction of the design's activation, and pressure
    /// [mmHg]), at the static solver's load steps or at the quasi-static
    /// run's history samples; `None` without a blocked cavity. A
    /// peak above [`MyocardiumResult::dlvp_mmhg`] means the final state is
    /// past a limit point: the wall gave way on the way there.
    pub fn blocked_pressure_peak(&self) -> Option<(f64, f64)> {
        let history = self.pressure_history();
        largest_sample(history).map(|i| (history[i].0, history[i].1 / PA_PER_MMHG))
    }

    /// Blocked mode: [`MyocardiumResult::blocked_pressure_peak`] where it
    /// lies more than [`PAST_MAXIMUM_MARGIN`] above the final pressure, the
    /// state being past a limit point; `None` otherwise.
    pub fn blocked_pressure_passed_maximum(&self) -> Option<(f64, f64)> {
        self.blocked_pressure_peak()
            .filter(|&(_, peak)| peak > (1.0 + PAST_MAXIMUM_MARGIN) * self.dlvp_mmhg)
    }

    /// Blocked mode: the load factors of the recorded samples either side
    /// of the largest pressure (0 before the first, 1 after the last), the
    /// interval that holds the maximum; their spacing is the resolution of
    /// [`MyocardiumResult::blocked_pressure_peak`].
    pub fn blocked_pressure_peak_bracket(&self) -> Option<(f64, f64)> {
        let history = self.pressure_history();
        largest_sample(history).map(|i| {
            let below = if i == 0 { 0.0 } else { history[i - 1].0 };
            (below, history.get(i + 1).map_or(1.0, |h| h.0))
        })
    }

    /// Blocked mode: the vertex of the parabola through the largest
    /// recorded cavity pressure and its two neighbours (see
    /// [`parabolic_maximum`]), as (load factor, pressure [mmHg]). It
    /// estimates where between the samples the maximum lies; its distance
    /// from [`MyocardiumResult::blocked_pressure_peak`] is the sampling
    /// error of the latter. `None` without a blocked cavity or where the
    /// largest sample is the first or the last (no maximum passed).
    pub fn blocked_pressure_peak_parabola(&self) -> Option<(f64, f64)> {
        parabolic_maximum(self.pressure_history()).map(|(lambda, p)| (lambda, p / PA_PER_MMHG))
    }

    fn pressure_history(&self) -> &[(f64, f64)] {
        &self.solution.stats.cavity_pressure_history_pa
    }
}

/// Relative margin by which a blocked pressure's maximum must exceed the
/// final pressure for the run to report the state as past the maximum.
pub const PAST_MAXIMUM_MARGIN: f64 = 0.01;

/// Index of the sample $(x, y)$ with the largest $y$; `None` when empty.
pub fn largest_sample(samples: &[(f64, f64)]) -> Option<usize> {
    samples
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.1.total_cmp(&b.1.1))
        .map(|(i, _)| i)
}

/// Largest ratio of the two sample spacings around a maximum for which
/// [`parabolic_maximum`] fits a parabola.
pub const PARABOLA_SPACING_RATIO: f64 = 2.0;

/// The vertex of the parabola through the largest sample $(x_i, y_i)$ of
/// `samples` (in increasing $x$) and its neighbours $i - 1$, $i + 1$.
/// With the divided differences $d_l = (y_i - y_{i-1})/(x_i - x_{i-1})$
/// and $d_r = (y_{i+1} - y_i)/(x_{i+1} - x_i)$, the parabola's curvature
/// $c = (d_r - d_l)/(x_{i+1} - x_{i-1})$ and its slope at $x_i$,
/// $s_i = d_l + c\,(x_i - x_{i-1})$, the vertex is
/// $$ x^* = \tfrac12 (x_{i-1} + x_i) - \frac{d_l}{2c}, \qquad
///    y^* = y_i + s_i (x^* - x_i) + c\,(x^* - x_i)^2 . $$
/// `None` where the largest sample is the first or the last, where the
/// three are not strictly concave, or where the two spacings differ by more
/// than a factor of [`PARABOLA_SPACING_RATIO`]: a load-controlled solver
/// cuts its increments at a limit point, where the curve has a kink that
/// no parabola follows (seed 1's optimized design on 72 x 30 x 9: spacings
/// 0.034 and 0.0002 of the activation put a vertex 21 mmHg above every
/// sample).
pub fn parabolic_maximum(samples: &[(f64, f64)]) -> Option<(f64, f64)> {
    let uneven = |a: f64, b: f64| a > PARABOLA_SPACING_RATIO * b || b > PARABOLA_SPACING_RATIO * a;
    let i = largest_sample(samples)?;
    if i == 0 || i + 1 >= samples.len() {
        return None;
    }
    let ((x0, y0), (x1, y1), (x2, y2)) = (samples[i - 1], samples[i], samples[i + 1]);
    if uneven(x1 - x0, x2 - x1) {
        return None;
    }
    let d_l = (y1 - y0) / (x1 - x0);
    let d_r = (y2 - y1) / (x2 - x1);
    let c = (d_r - d_l) / (x2 - x0);
    if !(c.is_finite() && c < 0.0) {
        return None;
    }
    let x = 0.5 * (x0 + x1) - d_l / (2.0 * c);
    let slope_at_x1 = d_l + c * (x1 - x0);
    let y = y1 + slope_at_x1 * (x - x1) + c * (x - x1) * (x - x1);
    Some((x, y))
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
            apex: self.mesh.apex,
        })
    }

    /// Mesh (with the restraint layer, if any) and the wall spec.
    fn build_mesh(&self) -> Result<(Mesh, EllipsoidSpec, EllipsoidSpec), FeError> {
        let wall = self.wall_spec()?;
        let Some(r) = self
            .restraint
            .filter(|r| r.model == RestraintModel::BondedSolid)
        else {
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
        let nt = wall.transmural_divisions;
        for (p, (k, s, v)) in mesh.nodes.iter_mut().zip(outer.node_parameters()) {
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
        if let Some(r) = self
            .restraint
            .filter(|r| r.model == RestraintModel::BondedSolid)
        {
            parts.push(Part {
                element_set: format!("layer_{nt}"),
                material: r.bonded_material(),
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
                let k = mesh_spec.transmural_divisions;
                let mut any = false;
                for j in 1..=nl {
                    let ids: Vec<usize> = (0..nc).map(|i| mesh_spec.ring_node(i, j, k)).collect();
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
        if let Some(r) = self
            .restraint
            .filter(|r| r.model == RestraintModel::Contact)
        {
            model.set_shell_contact(
                "epi",
                &ShellSpec {
                    short_radius_m: self.shape.outer_radius_m,
                    long_radius_m: self.shape.base_to_apex_m,
                    thickness_m: r.thickness_m,
                    youngs_modulus_pa: r.youngs_modulus_pa,
                    poisson_ratio: r.poisson_ratio,
                },
            )?;
        }
        if let Some(spec) = &self.self_contact {
            let e = 3.0 * self.matrix.validate()?.shear_modulus();
            model.set_self_contact("endo", e, spec)?;
        }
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
        let embed = embed_actuators(
            &mut model,
            &actuators,
            self.activation,
            self.subsamples,
            self.actuator_volume,
        )?;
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
            endocardial_penetration: crate::penetration::surface_self_penetration(
                faces,
                &sol.position,
            ),
            solution: sol,
        }
    }
}

/// The seeds' designs as Rust values (the `cases/seed*.toml` files map onto
/// the same numbers). Where the seeds are silent the choice is stated here.
pub mod presets {
    use super::*;

    /// Mesh of the cases. For the control design (rings only, s = 0.25) it
    /// is within 0.2 % (blocked dLVP) and 4.5 % (no-load dLVV) of 48 x 20 x 6;
    /// for the helical designs see the actuator-resolution study in
    /// cases/README.md (`systole validate myocardium-convergence`).
    pub const CASE_MESH: LvMesh = LvMesh {
        circumferential: 32,
        longitudinal: 14,
        transmural: 4,
        apex: ApexCap::Pole,
    };
    /// Coarse mesh of the CI trend tests.
    pub const CI_MESH: LvMesh = LvMesh {
        circumferential: 24,
        longitudinal: 10,
        transmural: 3,
        apex: ApexCap::Pole,
    };

    /// Seed 1 geometry: mean wall 13.4 mm (given); outer radius 42 mm and
    /// base-to-apex 71 mm are seed 0's LV (seed 1 gives no other size).
    pub fn seed1_shape() -> LvShape {
        LvShape {
            outer_radius_m: 42e-3,
            base_to_apex_m: 71e-3,
            wall_thickness_m: 13.4e-3,
        }
    }

    /// Ecoflex 00-30, seed 1: C10 = 0.0113333 MPa, D1 = 1.96 1/MPa.
    pub fn ecoflex_neo_hookean() -> MaterialSpec {
        MaterialSpec::NeoHookeanAbaqus {
            c10_pa: 11333.3,
            d1_per_pa: 1.96e-6,
            density_kg_m3: 1070.0,
        }
    }

    fn linear(e_pa: f64, nu: f64, rho: f64) -> MaterialSpec {
        MaterialSpec::NeoHookeanFromYoungs {
            youngs_modulus_pa: e_pa,
            poisson_ratio: nu,
            density_kg_m3: rho,
        }
    }

    /// Cylindrical McKibben (3DMcK): E = 15.34 MPa (seed 1), 3 mm diameter
    /// (seed 1's baseline); nu = 0.3 and density 1100 kg/m^3 chosen. Free
    /// strains axial -s, transverse +s (equal; ratio 1 chosen, s calibrated).
    pub fn mckibben_3d(s: f64) -> ActuatorType {
        ActuatorType {
            name: "3DMcK".into(),
            material: linear(15.34e6, 0.3, 1100.0),
            cross_section: crate::actuator::CrossSection::Circular { diameter_m: 3e-3 },
            free_strain: crate::actuator::FreeStrain {
                axial: -s,
                transverse_1: s,
                transverse_2: s,
            },
        }
    }

    /// Flattened McKibben (2DMcK): seed 1 gives no modulus or size; chosen
    /// as the 3DMcK's modulus, 8 mm x 2 mm, free strains axial -s, width 0,
    /// thickness (transmural) +2s (the same first-order area change as the
    /// 3DMcK, all of it in one transverse direction, as seed 1 describes).
    pub fn flat_mckibben(s: f64) -> ActuatorType {
        ActuatorType {
            name: "2DMcK".into(),
            material: linear(15.34e6, 0.3, 1100.0),
            cross_section: crate::actuator::CrossSection::Flat {
                width_m: 8e-3,
                thickness_m: 2e-3,
            },
            free_strain: crate::actuator::FreeStrain {
                axial: -s,
                transverse_1: 0.0,
                transverse_2: 2.0 * s,
            },
        }
    }

    /// Flat pleated PAM: E = 0.5 MPa (seed 1); 8 mm x 2 mm and free strains
    /// axial -s, both transverse +s chosen ("highly expanding in both directions").
    pub fn fppam(s: f64) -> ActuatorType {
        ActuatorType {
            name: "fPPAM".into(),
            material: linear(0.5e6, 0.3, 1100.0),
            cross_section: crate::actuator::CrossSection::Flat {
                width_m: 8e-3,
                thickness_m: 2e-3,
            },
            free_strain: crate::actuator::FreeStrain {
                axial: -s,
                transverse_1: s,
                transverse_2: s,
            },
        }
    }

    /// Transmural depth of seed 1's layers: centres of the wall's thirds.
    pub fn layer_depth(layer: &str) -> f64 {
        match layer {
            "endo" => 1.0 / 6.0,
            "mid" => 0.5,
            _ => 5.0 / 6.0,
        }
    }

    /// A family of `count` actuators on `layer` at `angle_deg`; helices and
    /// ring stacks span s in [0.3, 0.95] (chosen: from near the base to
    /// about a fifth of the height above the apex).
    pub fn family(layer: &str, kind: ActuatorType, angle_deg: f64, count: usize) -> ActuatorFamily {
        ActuatorFamily {
            name: layer.into(),
            kind,
            placement: LvPlacement {
                depth: layer_depth(layer),
                helix_angle_rad: angle_deg.to_radians(),
                count,
                s_lo: 0.3,
                s_hi: 0.95,
                phase_rad: 0.0,
            },
            scales: vec![],
        }
    }

    /// Seed 1 design with base fixed and a sub-apical marker plane at 25 %
    /// of the height above the apex (17.75 mm; seed 1 does not state it).
    pub fn seed1(mesh: LvMesh, families: Vec<ActuatorFamily>, cavity: CavityMode) -> Myocardium {
        Myocardium {
            shape: seed1_shape(),
            mesh,
            matrix: ecoflex_neo_hookean(),
            families,
            restraint: None,
            support: Support::FixedBase,
            cavity,
            marker_planes: vec![("subapical".into(), 0.25 * 71e-3)],
            marker_phase_rad: std::f64::consts::FRAC_PI_4,
            activation: 1.0,
            subsamples: 3,
            actuator_volume: ActuatorVolume::Sampled,
            self_contact: Some(SelfContactSpec::default()),
        }
    }

    /// Seed 1's endo + mid design (3 x 3DMcK at +60 deg endo, 3 rings mid).
    pub fn seed1_endo_mid(mesh: LvMesh, s: f64, cavity: CavityMode) -> Myocardium {
        seed1(
            mesh,
            vec![
                family("endo", mckibben_3d(s), 60.0, 3),
                family("mid", mckibben_3d(s), 0.0, 3),
            ],
            cavity,
        )
    }

    /// Seed 1's optimized design (`cases/seed1_optimized.toml`): 3 x 3DMcK
    /// endocardial helices at -60 deg (seed 1: "a negative angle") and 3
    /// 2DMcK rings mid-wall.
    pub fn seed1_optimized(mesh: LvMesh, s: f64, cavity: CavityMode) -> Myocardium {
        seed1(
            mesh,
            vec![
                family("endo", mckibben_3d(s), -60.0, 3),
                family("mid", flat_mckibben(s), 0.0, 3),
            ],
            cavity,
        )
    }

    /// Free-strain magnitude s of seed 0's PAM (axial -s, transverse +s),
    /// CALIBRATED on one seed 0 configuration only: the rigid-base apical
    /// rotation 7.78 deg of [`seed0`] with 8 PAMs on [`CASE_MESH`] (secant,
    /// 4 evaluations: s = 0.07794 gives 7.7793 deg;
    /// `cargo run --release -p fe --example myocardium_calibrate -- seed0`).
    /// Seed 0's PAM (5 mm, E = 1.78 MPa, 20 psi) is its own actuator, so it
    /// does not share seed 1's McKibben value; seed 0 does not give it.
    pub const SEED0_PAM_STRAIN: f64 = 0.0779;

    /// Seed 0's PAM: E = 1.78 MPa, 5 mm diameter, density 450 kg/m^3
    /// (given); nu = 0.3 chosen; free strains axial -s, transverse +s.
    pub fn seed0_pam(s: f64) -> ActuatorType {
        ActuatorType {
            name: "PAM2014".into(),
            material: linear(1.78e6, 0.3, 450.0),
            cross_section: crate::actuator::CrossSection::Circular { diameter_m: 5e-3 },
            free_strain: crate::actuator::FreeStrain {
                axial: -s,
                transverse_1: s,
                transverse_2: s,
            },
        }
    }

    /// Seed 0's LV: base to apex 71 mm, wall 10 mm, radius 42 mm, linear
    /// elastic Ecoflex E = 68.9 kPa, nu = 0.499 (given); `count` epicardial
    /// PAMs (seed 0 does not give the number; 8 chosen in the cases) in a
    /// left-handed helix at -60 deg, centred 6.5 mm from the endocardium
    /// (1 mm of matrix outside the 5 mm PAM; chosen), spanning s in
    /// [0.25, 0.95] (about 75 mm long, the PAMs' length). Apical, mid and
    /// basal marker planes at 20, 50 and 85 % of the height above the apex
    /// (chosen), marker 1 midway between PAMs 0 and 1 at the apical plane's
    /// azimuth... (markers start at angle 0: on PAM 0's basal end azimuth).
    pub fn seed0(
        mesh: LvMesh,
        count: usize,
        s: f64,
        scales: Vec<f64>,
        support: Support,
    ) -> Myocardium {
        Myocardium {
            shape: LvShape {
                outer_radius_m: 42e-3,
                base_to_apex_m: 71e-3,
                wall_thickness_m: 10e-3,
            },
            mesh,
            matrix: linear(68.9e3, 0.499, 1070.0),
            families: vec![ActuatorFamily {
                name: "epi".into(),
                kind: seed0_pam(s),
                placement: LvPlacement {
                    depth: 0.65,
                    helix_angle_rad: (-60.0f64).to_radians(),
                    count,
                    s_lo: 0.25,
                    s_hi: 0.95,
                    phase_rad: 0.0,
                },
                scales,
            }],
            restraint: None,
            support,
            cavity: CavityMode::NoLoad,
            marker_planes: vec![
                ("apical".into(), 0.2 * 71e-3),
                ("mid".into(), 0.5 * 71e-3),
                ("basal".into(), 0.85 * 71e-3),
            ],
            marker_phase_rad: 0.0,
            activation: 1.0,
            subsamples: 3,
            actuator_volume: ActuatorVolume::Sampled,
            self_contact: Some(SelfContactSpec::default()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::parabolic_maximum;

    /// Samples of y = 10 - 40 (x - 0.47)^2 at unequal spacing: the vertex
    /// is recovered exactly, and only where a maximum lies inside.
    #[test]
    fn parabolic_maximum_recovers_a_parabola_from_unequal_samples() {
        let f = |x: f64| 10.0 - 40.0 * (x - 0.47) * (x - 0.47);
        let samples: Vec<(f64, f64)> = [0.125, 0.35, 0.5, 0.6, 0.8]
            .iter()
            .map(|&x| (x, f(x)))
            .collect();
        let (x, y) = parabolic_maximum(&samples).expect("an inner maximum");
        approx::assert_abs_diff_eq!(x, 0.47, epsilon = 1e-12);
        approx::assert_abs_diff_eq!(y, 10.0, epsilon = 1e-12);
        // The largest sample (0.5) lies 0.036 below the vertex's value.
        assert!(y > f(0.5) + 0.03);
        let rising: Vec<(f64, f64)> = [0.1, 0.2, 0.3].iter().map(|&x| (x, x)).collect();
        assert_eq!(parabolic_maximum(&rising), None);
        assert_eq!(parabolic_maximum(&samples[..1]), None);
        // Spacings 0.1 and 0.02 around the largest sample: too uneven.
        let kinked: Vec<(f64, f64)> = [0.3, 0.4, 0.42, 0.6].iter().map(|&x| (x, f(x))).collect();
        assert_eq!(parabolic_maximum(&kinked), None);
        assert!(parabolic_maximum(&[(0.3, f(0.3)), (0.45, f(0.45)), (0.55, f(0.55))]).is_some());
    }
}
