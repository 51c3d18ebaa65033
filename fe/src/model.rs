//! A structural model: mesh, materials per element, loads and constraints,
//! as plain SI data. [`Model::new`] validates everything and resolves set
//! names once, so a solve never looks a name up.
//!
//! All loads and prescribed displacements scale with the load factor
//! $\lambda \in [0, 1]$ of the static solver (linear ramp); the explicit solver
//! scales them with a user ramp of time.

use crate::assembly::local::ActivePoint;
use crate::element::hex8::NQP;
use crate::error::{FeError, check_finite, check_range};
use crate::material::{Material, MaterialSpec};
use crate::mesh::Mesh;

/// Material assignment: an element set and its material. Later entries
/// override earlier ones, so `("all", matrix)` then `("actuators", pam)` works.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    pub element_set: String,
    pub material: MaterialSpec,
}

/// A load, at full magnitude ($\lambda = 1$).
#[derive(Debug, Clone, PartialEq)]
pub enum Load {
    /// Follower pressure [Pa] on a surface set, acting against the facets'
    /// outward normal (positive pressure pushes on the solid).
    Pressure { surface: String, pressure_pa: f64 },
    /// Dead body force per unit reference volume [N/m^3] on an element set.
    BodyForce {
        element_set: String,
        force_per_volume_n_m3: [f64; 3],
    },
    /// Elastic foundation: a linear spring of stiffness [N/m] from each node of
    /// the set to its reference position, in all three directions.
    Spring {
        node_set: String,
        stiffness_n_per_m: f64,
    },
    /// Active fibre tension $T_a$ [Pa], second Piola-Kirchhoff stress
    /// $T_a\,\mathbf f_0\otimes\mathbf f_0$ along the local fibre (Land 2015 P3).
    ActiveTension {
        element_set: String,
        tension_pa: f64,
    },
}

/// Prescribed displacement [m] of the selected components of a node set
/// (zero = fixed).
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    pub node_set: String,
    pub components: [bool; 3],
    pub displacement_m: [f64; 3],
}

impl Constraint {
    /// All three components fixed at zero.
    pub fn fixed(node_set: &str) -> Self {
        Self {
            node_set: node_set.into(),
            components: [true; 3],
            displacement_m: [0.0; 3],
        }
    }
}

/// A validated, resolved model.
#[derive(Debug, Clone)]
pub struct Model {
    pub mesh: Mesh,
    pub parts: Vec<Part>,
    pub loads: Vec<Load>,
    pub constraints: Vec<Constraint>,
    /// Validated materials, one per part.
    pub(crate) materials: Vec<Material>,
    /// Material index per element.
    pub(crate) element_material: Vec<u32>,
    /// Active tension [Pa] per element at lambda = 1.
    pub(crate) active_tension: Vec<f64>,
    /// Pressure facets and their pressure at lambda = 1.
    pub(crate) pressure_faces: Vec<([usize; 4], f64)>,
    /// Body force [N/m^3] per element at lambda = 1.
    pub(crate) body_force: Vec<[f64; 3]>,
    /// Spring stiffness [N/m] per node.
    pub(crate) spring: Vec<f64>,
    /// Active deformation F_a per element and Gauss point (local frame) at
    /// lambda = 1; None = no active strain anywhere.
    pub(crate) active_strain: Option<Vec<[[[f64; 3]; 3]; crate::element::hex8::NQP]>>,
    /// Constrained dofs (3 n + c) and their displacement at lambda = 1.
    pub(crate) prescribed: Vec<(usize, f64)>,
    /// Embedded actuators: per element, an index into `active_points`
    /// (`u32::MAX` = none); set by [`crate::actuator`].
    pub(crate) active_index: Vec<u32>,
    /// Actuator content per Gauss point, with the free stretches reached at
    /// lambda = 1 (the assembly ramps $\lambda_i = 1 + \lambda(\lambda_i^{full} - 1)$).
    pub(crate) active_points: Vec<[ActivePoint; NQP]>,
    /// Blocked fluid cavity (hydrostatic, bulk modulus), set by [`crate::cavity`].
    pub(crate) blocked_cavity: Option<crate::cavity::BlockedCavity>,
    /// Outward-only contact with an epicardial shell, set by [`crate::restraint`].
    pub(crate) shell_contact: Option<crate::restraint::ShellContact>,
    /// Penalty self-contact of a surface, set by [`crate::contact`] (the explicit
    /// solver evaluates it only when asked to).
    pub(crate) self_contact: Option<crate::contact::SelfContact>,
}

impl Model {
    pub fn new(
        mesh: Mesh,
        parts: Vec<Part>,
        loads: Vec<Load>,
        constraints: Vec<Constraint>,
    ) -> Result<Self, FeError> {
        mesh.check()?;
        let ne = mesh.elements.len();
        let nn = mesh.nodes.len();
        if parts.is_empty() {
            return Err(FeError::InvalidParameter {
                name: "parts",
                value: 0.0,
                allowed: "at least one material part",
            });
        }
        let mut materials = Vec::with_capacity(parts.len());
        let mut element_material = vec![u32::MAX; ne];
        for (ip, p) in parts.iter().enumerate() {
            materials.push(p.material.validate()?);
            for &e in mesh.element_set(&p.element_set)? {
                element_material[e] = ip as u32;
            }
        }
        if let Some(e) = element_material.iter().position(|&m| m == u32::MAX) {
            return Err(FeError::InvalidParameter {
                name: "parts (element without material)",
                value: e as f64,
                allowed: "every element covered by a part",
            });
        }
        let mut active_tension = vec![0.0; ne];
        let mut pressure_faces = Vec::new();
        let mut body_force = vec![[0.0; 3]; ne];
        let mut spring = vec![0.0; nn];
        for l in &loads {
            match l {
                Load::Pressure {
                    surface,
                    pressure_pa,
                } => {
                    check_finite("pressure_pa", *pressure_pa)?;
                    for f in mesh.surface_set(surface)? {
                        pressure_faces.push((*f, *pressure_pa));
                    }
                }
                Load::BodyForce {
                    element_set,
                    force_per_volume_n_m3,
                } => {
                    for &c in force_per_volume_n_m3 {
                        check_finite("force_per_volume_n_m3", c)?;
                    }
                    for &e in mesh.element_set(element_set)? {
                        for i in 0..3 {
                            body_force[e][i] += force_per_volume_n_m3[i];
                        }
                    }
                }
                Load::Spring {
                    node_set,
                    stiffness_n_per_m,
                } => {
                    check_range(
                        "stiffness_n_per_m",
                        *stiffness_n_per_m,
                        0.0,
                        f64::INFINITY,
                        true,
                        false,
                        "finite and >= 0",
                    )?;
                    for &n in mesh.node_set(node_set)? {
                        spring[n] += stiffness_n_per_m;
                    }
                }
                Load::ActiveTension {
                    element_set,
                    tension_pa,
                } => {
                    check_finite("tension_pa", *tension_pa)?;
                    for &e in mesh.element_set(element_set)? {
                        active_tension[e] += tension_pa;
                    }
                }
            }
        }
        let mut value = vec![f64::NAN; 3 * nn];
        for c in &constraints {
            for &d in &c.displacement_m {
                check_finite("displacement_m", d)?;
            }
            for &n in mesh.node_set(&c.node_set)? {
                for i in 0..3 {
                    if c.components[i] {
                        value[3 * n + i] = c.displacement_m[i];
                    }
                }
            }
        }
        let prescribed = value
            .iter()
            .enumerate()
            .filter(|(_, v)| !v.is_nan())
            .map(|(d, &v)| (d, v))
            .collect();
        Ok(Self {
            mesh,
            parts,
            loads,
            constraints,
            materials,
            element_material,
            active_tension,
            pressure_faces,
            body_force,
            spring,
            active_strain: None,
            prescribed,
            active_index: vec![u32::MAX; ne],
            active_points: Vec::new(),
            blocked_cavity: None,
            shell_contact: None,
            self_contact: None,
        })
    }

    /// Validated material of element `e`.
    #[inline]
    pub fn material_of(&self, e: usize) -> &Material {
        &self.materials[self.element_material[e] as usize]
    }

    /// Replaces the material of part `index` (for parameter fitting) after
    /// validating it; the mesh, loads and constraints are unchanged, so a
    /// [`crate::solver::statics::StaticSolver`] built for this model stays valid.
    pub fn set_part_material(&mut self, index: usize, spec: MaterialSpec) -> Result<(), FeError> {
        if index >= self.parts.len() {
            return Err(FeError::InvalidParameter {
                name: "part index",
                value: index as f64,
                allowed: "< number of parts",
            });
        }
        self.materials[index] = spec.validate()?;
        self.parts[index].material = spec;
        Ok(())
    }

    /// Scales every load magnitude (pressure, body force, active tension) by
    /// `factor` (for parameter studies); springs and constraints unchanged.
    pub fn scale_loads(&mut self, factor: f64) -> Result<(), FeError> {
        check_finite("factor", factor)?;
        for t in &mut self.active_tension {
            *t *= factor;
        }
        for f in &mut self.pressure_faces {
            f.1 *= factor;
        }
        for b in &mut self.body_force {
            for v in b.iter_mut() {
                *v *= factor;
            }
        }
        Ok(())
    }

    /// Prescribes the full displacement [m] of individual nodes (at lambda = 1),
    /// in addition to the constraints given to [`Model::new`]. Build any
    /// [`crate::solver::statics::StaticSolver`] after calling this.
    pub fn prescribe_nodes(
        &mut self,
        nodes: &[usize],
        displacement_m: &[[f64; 3]],
    ) -> Result<(), FeError> {
        if nodes.len() != displacement_m.len() {
            return Err(FeError::WrongLength {
                name: "displacement_m",
                got: displacement_m.len(),
                expected: nodes.len(),
            });
        }
        let mut value = vec![f64::NAN; self.dofs()];
        for &(d, v) in &self.prescribed {
            value[d] = v;
        }
        for (&n, u) in nodes.iter().zip(displacement_m) {
            if n >= self.mesh.nodes.len() {
                return Err(FeError::InvalidParameter {
                    name: "node id",
                    value: n as f64,
                    allowed: "< number of nodes",
                });
            }
            for i in 0..3 {
                value[3 * n + i] = check_finite("displacement_m", u[i])?;
            }
        }
        self.prescribed = value
            .iter()
            .enumerate()
            .filter(|(_, v)| !v.is_nan())
            .map(|(d, &v)| (d, v))
            .collect();
        Ok(())
    }

    /// Actuator content of element `e` at load factor `lambda` (free
    /// stretches ramped linearly from 1), if the element holds any.
    #[inline]
    pub fn active_at(&self, e: usize, lambda: f64) -> Option<[ActivePoint; NQP]> {
        let i = self.active_index[e];
        if i == u32::MAX {
            return None;
        }
        let mut p = self.active_points[i as usize];
        for q in p.iter_mut() {
            for l in q.stretch.iter_mut() {
                *l = 1.0 + lambda * (*l - 1.0);
            }
        }
        Some(p)
    }

    /// Sets the active (free) deformation $\mathbf F_a$ of element `element` at
    /// every Gauss point, in the element's local frame (fibre, sheet, normal),
    /// at full activation. The solvers ramp it as
    /// $\mathbf F_a(\lambda) = \mathbf I + \lambda(\mathbf F_a - \mathbf I)$ (the thermal-expansion
    /// analogy of the seeds' actuators: $\mathbf F_a = \mathrm{diag}(1+\varepsilon_f, 1+\varepsilon_s, 1+\varepsilon_n)$).
    pub fn set_active_strain(
        &mut self,
        element: usize,
        fa: [[[f64; 3]; 3]; crate::element::hex8::NQP],
    ) -> Result<(), FeError> {
        if element >= self.mesh.elements.len() {
            return Err(FeError::InvalidParameter {
                name: "element",
                value: element as f64,
                allowed: "< number of elements",
            });
        }
        for q in &fa {
            for r in q {
                for &v in r {
                    check_finite("active_strain", v)?;
                }
            }
            let det = crate::element::hex8::det3(q);
            check_range(
                "det(active_strain)",
                det,
                0.0,
                f64::INFINITY,
                false,
                false,
                "> 0",
            )?;
        }
        let ne = self.mesh.elements.len();
        let id = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let v = self
            .active_strain
            .get_or_insert_with(|| vec![[id; crate::element::hex8::NQP]; ne]);
        v[element] = fa;
        Ok(())
    }

    /// Number of degrees of freedom (3 per node).
    pub fn dofs(&self) -> usize {
        3 * self.mesh.nodes.len()
    }
}
