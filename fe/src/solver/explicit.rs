//! Explicit dynamics: central differences with a lumped mass matrix.
//!
//! $$ \mathbf v^{n+1/2} = \frac{(1 - \tfrac12\alpha\Delta t)\,\mathbf v^{n-1/2}
//!      + \Delta t\,\mathbf M^{-1}\left(\mathbf f_{ext}^n - \mathbf f_{int}^n\right)}{1 + \tfrac12\alpha\Delta t},
//!    \qquad \mathbf x^{n+1} = \mathbf x^n + \Delta t\,\mathbf v^{n+1/2}, $$
//!
//! with $\mathbf M$ the row-sum lumped mass ($m_a = \int \rho N_a\,dV$), optional
//! mass-proportional damping $\alpha$ [1/s], and bulk viscosity in the element
//! pressure (see [`crate::assembly::local::ElementInput::velocity`]).
//!
//! Stable time step: $\Delta t = s\,\min_e L_e / (\sqrt3\,c_d)$, with $L_e = V_e / A_{max}$
//! (element volume over its largest face area, current configuration),
//! $c_d = \sqrt{(K + \tfrac43\mu)/\rho}$ ($\mu$ the stiffest Gauss point's, embedded
//! actuators included) and the safety factor $s$. It is
//! re-estimated every `dt_update_interval` steps. Mass scaling raises the
//! density of every element whose own step is below `target_time_step` so
//! that it reaches it; the added mass is reported.
//!
//! **Dynamic mass scaling** ([`ExplicitSettings::rescale_mass`]). The
//! elements shorten as the wall deforms, so a step that the initial mass
//! scaling met stops being met: on the coarse systolic case the stable step
//! over the coupling step falls from 0.99 to 0.53 over the ramp, and from
//! 0.04 s on every interval takes two explicit steps (three near the
//! ramp's end). With the option on, each re-estimate also raises the
//! density scale $s_e$ of every element whose step in the current
//! configuration has fallen below the target by half the
//! [`ExplicitSettings::interval_stretch`] (so that it still takes one step
//! per interval), to $s_e (\Delta t_{target}/\Delta t_e)^2$, which brings it
//! back to the target. The new mass joins each node at rest
//! with the node (momentum $m\mathbf v$ kept: $\mathbf v \leftarrow
//! \mathbf v\,m/(m + \Delta m)$, a perfectly inelastic join), and the kinetic
//! energy this takes, $\tfrac12 (m v^2 - (m + \Delta m) v'^2)$, counts as
//! dissipated, so the energy balance holds. The added mass only grows; it
//! is reported ([`ExplicitDynamics::added_mass_kg`]). The other half of
//! the stretch is the drift allowed until the next re-estimate.
//!
//! A blocked cavity ([`crate::cavity`]) adds its follower pressure
//! $p = -K(V - V_0)/V_0$ at the current volume, and a self-contact
//! ([`crate::contact`]) its penalty forces when
//! [`ExplicitSettings::self_contact_search_interval`] is set; both are
//! conservative and their energies count as internal.
//!
//! Energies: kinetic $\tfrac12\sum m v^2$, internal (strain energy of the
//! elements and springs, the cavity's $\frac{K}{2V_0}(V-V_0)^2$ and the contact's penalty), external work $\sum \tfrac12(\mathbf f^n_{ext}+\mathbf f^{n+1}_{ext})\cdot\Delta\mathbf x$
//! and damping dissipation. The balance
//! $E_{kin} + E_{int} + E_{damp} - W_{ext}$ stays near zero for a correct run.
//!
//! # FSI interface
//!
//! [`ExplicitDynamics::advance`] integrates over a given interval with
//! given tractions [Pa] on the nodes of the coupling surface and returns the
//! surface positions and velocities. It allocates nothing: every buffer is
//! created in [`ExplicitDynamics::new`].

use crate::assembly::global::{self, Extras, Pattern};
use crate::assembly::local::{self, ReferencePoint};
use crate::cavity::CavityWork;
use crate::contact::{Candidate, ContactTotals};
use crate::element::hex8::{self, FACES, NQP, QP_XI};
use crate::element::quad4;
use crate::error::{FeError, StepFailure, check_range};
use crate::model::Model;
use crate::results::{self, Solution};

/// Settings of the explicit solver (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct ExplicitSettings {
    /// Fraction of the estimated stable step used, in (0, 1].
    pub time_step_safety: f64,
    /// Mass scaling target step [s] (None: no mass scaling).
    pub target_time_step: Option<f64>,
    /// Linear and quadratic bulk viscosity coefficients (Abaqus defaults 0.06, 1.2).
    pub bulk_viscosity: [f64; 2],
    /// Mass-proportional damping alpha [1/s].
    pub mass_damping_per_s: f64,
    /// Steps between stable-step re-estimates.
    pub dt_update_interval: usize,
    /// How far a step may exceed the stable step (safety included) so that
    /// an [`ExplicitDynamics::advance`] interval splits into equal steps:
    /// an interval of $n$ steps is $\lceil \Delta t_{int} / ((1 + s)\,\Delta t_{stable}) \rceil$
    /// equal steps. An interval slightly longer than the stable step (a
    /// mass-scaled model deforming) then takes one step, not a full step
    /// and a sliver that costs as much. With safety 0.8 and $s = 0.05$ a
    /// step uses at most 0.84 of the estimated critical step. In [0, 0.25].
    pub interval_stretch: f64,
    /// Surface set exchanged with the fluid (None: no coupling surface).
    pub coupling_surface: Option<String>,
    /// Steps between searches for the self-contact's candidate pairs (the
    /// facing node-facet pairs within one facet size, [`crate::contact::SelfContact::candidates`]);
    /// 0: the model's self-contact is not evaluated (the FSI wall, whose
    /// cavity does not fold). A node moves far less than a facet size in
    /// that many steps.
    pub self_contact_search_interval: usize,
    /// Dynamic mass scaling (with `target_time_step`; see the module doc):
    /// at each stable-step re-estimate, the elements whose step in the
    /// current configuration has fallen below the target (by half the
    /// `interval_stretch`) get the density that brings it back. Off by
    /// default.
    pub rescale_mass: bool,
}

impl Default for ExplicitSettings {
    fn default() -> Self {
        Self {
            time_step_safety: 0.8,
            target_time_step: None,
            bulk_viscosity: [0.06, 1.2],
            mass_damping_per_s: 0.0,
            dt_update_interval: 50,
            interval_stretch: 0.05,
            coupling_surface: None,
            self_contact_search_interval: 0,
            rescale_mass: false,
        }
    }
}

/// Energy history sample.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnergySample {
    pub time_s: f64,
    pub kinetic_j: f64,
    pub internal_j: f64,
    pub external_work_j: f64,
    pub damping_j: f64,
}

impl EnergySample {
    /// $E_{kin} + E_{int} + E_{damp} - W_{ext}$ [J].
    pub fn balance_error_j(&self) -> f64 {
        self.kinetic_j + self.internal_j + self.damping_j - self.external_work_j
    }
}

/// Borrowed view of the coupling surface after [`ExplicitDynamics::advance`].
#[derive(Debug, Clone, Copy)]
pub struct SurfaceState<'a> {
    /// Node ids of the coupling surface (the order of the two arrays below).
    pub nodes: &'a [usize],
    pub positions: &'a [[f64; 3]],
    pub velocities: &'a [[f64; 3]],
}

/// A saved [`ExplicitDynamics`] state (see [`ExplicitDynamics::save_checkpoint`]).
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct ExplicitCheckpoint {
    x: Vec<[f64; 3]>,
    v: Vec<[f64; 3]>,
    residual: Vec<f64>,
    external: Vec<f64>,
    external_prev: Vec<f64>,
    coupling_force: Vec<[f64; 3]>,
    coupling_area: Vec<[f64; 3]>,
    lambda: f64,
    time_s: f64,
    steps: usize,
    dt_s: f64,
    energy: EnergySample,
    strain_energy: f64,
    /// The lumped masses, density scales and added mass (dynamic mass
    /// scaling changes them; empty in a checkpoint written before it).
    #[serde(default)]
    mass: Vec<f64>,
    #[serde(default)]
    density_scale: Vec<f64>,
    #[serde(default)]
    added_mass_kg: f64,
}

/// Explicit dynamics state and scratch.
pub struct ExplicitDynamics {
    pub model: Model,
    pub settings: ExplicitSettings,
    pat: Pattern,
    mass: Vec<f64>,
    /// Mass added by mass scaling [kg].
    pub added_mass_kg: f64,
    pub total_mass_kg: f64,
    x: Vec<[f64; 3]>,
    v: Vec<[f64; 3]>,
    residual: Vec<f64>,
    external: Vec<f64>,
    external_prev: Vec<f64>,
    /// Per-element internal forces (scratch of the assembly).
    element_forces: Vec<[f64; 24]>,
    coupling_nodes: Vec<usize>,
    coupling_faces: Vec<[usize; 4]>,
    /// Position of each face node in `coupling_nodes`.
    coupling_face_local: Vec<[usize; 4]>,
    coupling_force: Vec<[f64; 3]>,
    coupling_area: Vec<[f64; 3]>,
    surface_x: Vec<[f64; 3]>,
    surface_v: Vec<[f64; 3]>,
    /// Per-element density scale (mass scaling), for the stable step.
    density_scale: Vec<f64>,
    /// The elements' reference Gauss-point data, computed once (the
    /// reference mesh does not change; every step evaluates every element).
    reference_points: Vec<[ReferencePoint; NQP]>,
    lambda: f64,
    pub time_s: f64,
    pub steps: usize,
    pub dt_s: f64,
    pub energy: EnergySample,
    strain_energy: f64,
    /// Blocked cavity's residual terms (see [`crate::cavity`]).
    cavity: Option<CavityWork>,
    /// Self-contact candidates (refreshed every `self_contact_search_interval` steps).
    contact_candidates: Vec<Candidate>,
    /// Self-contact of the current state.
    pub contact: ContactTotals,
}

impl ExplicitDynamics {
    pub fn new(model: Model, settings: ExplicitSettings) -> Result<Self, FeError> {
        check_range(
            "time_step_safety",
            settings.time_step_safety,
            0.0,
            1.0,
            false,
            true,
            "in (0, 1]",
        )?;
        if let Some(t) = settings.target_time_step {
            check_range(
                "target_time_step",
                t,
                0.0,
                f64::INFINITY,
                false,
                false,
                "finite and > 0",
            )?;
        }
        check_range(
            "bulk_viscosity[0]",
            settings.bulk_viscosity[0],
            0.0,
            10.0,
            true,
            true,
            "in [0, 10]",
        )?;
        check_range(
            "bulk_viscosity[1]",
            settings.bulk_viscosity[1],
            0.0,
            10.0,
            true,
            true,
            "in [0, 10]",
        )?;
        check_range(
            "mass_damping_per_s",
            settings.mass_damping_per_s,
            0.0,
            f64::INFINITY,
            true,
            false,
            "finite and >= 0",
        )?;
        check_range(
            "interval_stretch",
            settings.interval_stretch,
            0.0,
            0.25,
            true,
            true,
            "in [0, 0.25]",
        )?;
        check_range(
            "dt_update_interval",
            settings.dt_update_interval as f64,
            1.0,
            1e9,
            true,
            true,
            ">= 1",
        )?;
        let pat = Pattern::new(&model);
        let cavity = CavityWork::new(&model, &pat);
        let mesh = &model.mesh;
        let nn = mesh.nodes.len();
        let ne = mesh.elements.len();
        let mut density_scale = vec![1.0; ne];
        if let Some(target) = settings.target_time_step {
            for e in 0..ne {
                let dt = element_stable_dt(&model, e, &mesh.nodes, 1.0) * settings.time_step_safety;
                if dt < target {
                    density_scale[e] = (target / dt).powi(2);
                }
            }
        }
        let reference_points: Vec<[ReferencePoint; NQP]> = (0..ne)
            .map(|e| local::reference_points(&mesh.element_coords(e, &mesh.nodes), &mesh.frames[e]))
            .collect();
        let mut mass = vec![0.0; nn];
        let mut added = 0.0;
        let mut total = 0.0;
        for (e, el) in mesh.elements.iter().enumerate() {
            for m in point_masses(&model, e, &reference_points[e]) {
                for a in 0..8 {
                    mass[el[a]] += m[a] * density_scale[e];
                    total += m[a];
                    added += m[a] * (density_scale[e] - 1.0);
                }
            }
        }
        let (coupling_nodes, coupling_faces) = match &settings.coupling_surface {
            Some(name) => {
                let faces = mesh.surface_set(name)?.to_vec();
                let mut nodes: Vec<usize> = faces.iter().flatten().copied().collect();
                nodes.sort_unstable();
                nodes.dedup();
                (nodes, faces)
            }
            None => (Vec::new(), Vec::new()),
        };
        let coupling_face_local = coupling_faces
            .iter()
            .map(|f| {
                std::array::from_fn(|a| {
                    coupling_nodes
                        .binary_search(&f[a])
                        .expect("face node in list")
                })
            })
            .collect();
        let nc = coupling_nodes.len();
        let n = pat.n;
        let x = mesh.nodes.clone();
        let mut s = Self {
            settings,
            pat,
            mass,
            added_mass_kg: added,
            total_mass_kg: total,
            v: vec![[0.0; 3]; nn],
            residual: vec![0.0; n],
            external: vec![0.0; n],
            external_prev: vec![0.0; n],
            element_forces: Vec::new(),
            coupling_nodes,
            coupling_faces,
            coupling_face_local,
            coupling_force: vec![[0.0; 3]; nc],
            coupling_area: vec![[0.0; 3]; nc],
            surface_x: vec![[0.0; 3]; nc],
            surface_v: vec![[0.0; 3]; nc],
            density_scale,
            reference_points,
            lambda: 0.0,
            time_s: 0.0,
            steps: 0,
            dt_s: 0.0,
            energy: EnergySample::default(),
            strain_energy: 0.0,
            cavity,
            contact_candidates: Vec::new(),
            contact: ContactTotals::default(),
            x,
            model,
        };
        s.dt_s = s.stable_time_step();
        s.compute_forces()
            .map_err(|cause| FeError::ExplicitFailed {
                step: 0,
                time: 0.0,
                cause,
            })?;
        s.external_prev.copy_from_slice(&s.external);
        Ok(s)
    }

    /// Current stable time step estimate [s] (with the safety factor).
    pub fn stable_time_step(&self) -> f64 {
        let ne = self.model.mesh.elements.len();
        (0..ne)
            .map(|e| element_stable_dt(&self.model, e, &self.x, self.density_scale[e]))
            .fold(f64::INFINITY, f64::min)
            * self.settings.time_step_safety
    }

    /// Sets the load factor applied to every load and prescribed displacement.
    pub fn set_load_factor(&mut self, lambda: f64) {
        self.lambda = lambda;
    }

    pub fn positions(&self) -> &[[f64; 3]] {
        &self.x
    }
    pub fn velocities(&self) -> &[[f64; 3]] {
        &self.v
    }
    /// Nodes of the coupling surface.
    pub fn coupling_nodes(&self) -> &[usize] {
        &self.coupling_nodes
    }

    fn compute_forces(&mut self) -> Result<(), StepFailure> {
        let ex = Extras {
            x: &self.x,
            lambda: self.lambda,
            multipliers: None,
            velocity: Some((&self.v, self.settings.bulk_viscosity)),
            lift: None,
            reference_points: Some(&self.reference_points),
        };
        let tot = global::assemble_with::<false>(
            &self.model,
            &self.pat,
            &ex,
            &mut [],
            &mut self.residual,
            Some(&mut self.external),
            Some(&mut self.element_forces),
        )?;
        self.strain_energy = tot.strain_energy;
        if let (Some(w), Some(cav)) = (self.cavity.as_mut(), &self.model.blocked_cavity) {
            let (v, _) =
                w.add::<false>(&self.model, &self.pat, &self.x, &mut [], &mut self.residual);
            let dv = v - cav.reference_volume_m3;
            self.strain_energy += 0.5 * w.c * dv * dv;
        }
        let every = self.settings.self_contact_search_interval;
        if let (Some(c), true) = (&self.model.self_contact, every > 0) {
            if self.steps.is_multiple_of(every) {
                c.candidates_into(&self.x, &mut self.contact_candidates);
            }
            self.contact = c.add(
                &self.x,
                &self.contact_candidates,
                &self.pat,
                &mut self.residual,
                None,
            );
            self.strain_energy += self.contact.energy_j;
        }
        // coupling tractions -> nodal forces with the current lumped areas
        if !self.coupling_nodes.is_empty() {
            self.coupling_area.iter_mut().for_each(|a| *a = [0.0; 3]);
            for (f, loc) in self.coupling_faces.iter().zip(&self.coupling_face_local) {
                let xf: [[f64; 3]; 4] = std::array::from_fn(|a| self.x[f[a]]);
                let na = quad4::nodal_area_vectors(&xf);
                for a in 0..4 {
                    for i in 0..3 {
                        self.coupling_area[loc[a]][i] += na[a][i];
                    }
                }
            }
            for (k, &nd) in self.coupling_nodes.iter().enumerate() {
                let a = self.coupling_area[k];
                let area = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
                for i in 0..3 {
                    let f = self.coupling_force[k][i] * area;
                    self.residual[3 * nd + i] -= f;
                    self.external[3 * nd + i] += f;
                }
            }
        }
        Ok(())
    }

    /// One central-difference step of size `dt`.
    fn step(&mut self, dt: f64) -> Result<(), StepFailure> {
        let alpha = self.settings.mass_damping_per_s;
        let c1 = 1.0 - 0.5 * alpha * dt;
        let c2 = 1.0 / (1.0 + 0.5 * alpha * dt);
        let mut kinetic = 0.0;
        let mut damping = 0.0;
        let mut work = 0.0;
        for nidx in 0..self.x.len() {
            let m = self.mass[nidx];
            for i in 0..3 {
                let d = 3 * nidx + i;
                let v_old = self.v[nidx][i];
                let v_new = if self.pat.constrained[d] {
                    0.0
                } else {
                    (c1 * v_old + dt * (-self.residual[d]) / m) * c2
                };
                let v_mid = 0.5 * (v_old + v_new);
                damping += alpha * m * v_mid * v_mid * dt;
                self.v[nidx][i] = v_new;
                let dx = dt * v_new;
                work += 0.5 * self.external_prev[d] * dx;
                self.x[nidx][i] += dx;
                kinetic += 0.5 * m * v_new * v_new;
            }
        }
        // prescribed motion
        for &(d, u) in &self.model.prescribed {
            let (nidx, i) = (d / 3, d % 3);
            let target = self.model.mesh.nodes[nidx][i] + self.lambda * u;
            self.v[nidx][i] = (target - self.x[nidx][i]) / dt;
            self.x[nidx][i] = target;
        }
        self.compute_forces()?;
        for nidx in 0..self.x.len() {
            for i in 0..3 {
                let d = 3 * nidx + i;
                work += 0.5 * self.external[d] * dt * self.v[nidx][i];
            }
        }
        if let Some(d) = self.residual.iter().position(|r| !r.is_finite()) {
            return Err(StepFailure::NonFinite {
                dof: d,
                node: d / 3,
            });
        }
        self.external_prev.copy_from_slice(&self.external);
        self.time_s += dt;
        self.steps += 1;
        self.energy.time_s = self.time_s;
        self.energy.kinetic_j = kinetic;
        self.energy.internal_j = self.strain_energy;
        self.energy.damping_j += damping;
        self.energy.external_work_j += work;
        if self.steps.is_multiple_of(self.settings.dt_update_interval) {
            if self.settings.rescale_mass {
                self.rescale_mass();
            }
            self.dt_s = self.stable_time_step();
        }
        Ok(())
    }

    /// Dynamic mass scaling (see the module doc): every element whose step
    /// in the current configuration has fallen below the target gets the
    /// density scale that brings it back; its new mass joins its nodes with
    /// their momentum kept, the kinetic energy lost counted as dissipated.
    fn rescale_mass(&mut self) {
        let Some(target) = self.settings.target_time_step else {
            return;
        };
        let safety = self.settings.time_step_safety;
        // half the stretch below the target: still one step per interval,
        // with the other half left for the drift until the next re-estimate
        let trigger = target / (1.0 + 0.5 * self.settings.interval_stretch);
        let mut dissipated = 0.0;
        for e in 0..self.model.mesh.elements.len() {
            let old = self.density_scale[e];
            let dt = element_stable_dt(&self.model, e, &self.x, old) * safety;
            if dt.is_nan() || dt >= trigger {
                continue;
            }
            // the step scales as 1/sqrt(density)
            let new = old * (target / dt).powi(2);
            let mut m = [0.0; 8];
            for q in point_masses(&self.model, e, &self.reference_points[e]) {
                for a in 0..8 {
                    m[a] += q[a];
                }
            }
            for (a, &nd) in self.model.mesh.elements[e].iter().enumerate() {
                let dm = m[a] * (new - old);
                let (m0, m1) = (self.mass[nd], self.mass[nd] + dm);
                let v = &mut self.v[nd];
                let v0 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
                for vi in v.iter_mut() {
                    *vi *= m0 / m1;
                }
                let v1 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
                dissipated += 0.5 * (m0 * v0 - m1 * v1);
                self.mass[nd] = m1;
                self.added_mass_kg += dm;
            }
            self.density_scale[e] = new;
        }
        self.energy.damping_j += dissipated;
    }

    /// Advances by `interval` [s] with the tractions [Pa] (one per coupling
    /// node, current configuration, held constant over the interval) and
    /// returns the coupling surface state. Allocation-free.
    pub fn advance(
        &mut self,
        interval: f64,
        tractions: &[[f64; 3]],
    ) -> Result<SurfaceState<'_>, FeError> {
        if tractions.len() != self.coupling_nodes.len() {
            return Err(FeError::WrongLength {
                name: "tractions",
                got: tractions.len(),
                expected: self.coupling_nodes.len(),
            });
        }
        check_range(
            "interval",
            interval,
            0.0,
            f64::INFINITY,
            true,
            false,
            "finite and >= 0",
        )?;
        if let Some((k, _)) = tractions
            .iter()
            .enumerate()
            .find(|(_, t)| !t.iter().all(|v| v.is_finite()))
        {
            return Err(FeError::InvalidParameter {
                name: "tractions (non-finite entry)",
                value: k as f64,
                allowed: "finite values",
            });
        }
        // the residual of the current state carries the previous interval's
        // tractions: swap in the new ones (same lumped areas, same state)
        for (k, &nd) in self.coupling_nodes.iter().enumerate() {
            let a = self.coupling_area[k];
            let area = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
            for i in 0..3 {
                let df = (tractions[k][i] - self.coupling_force[k][i]) * area;
                self.residual[3 * nd + i] -= df;
                self.external[3 * nd + i] += df;
            }
        }
        self.coupling_force.copy_from_slice(tractions);
        let t_end = self.time_s + interval;
        while self.time_s < t_end - 1e-15 * t_end.abs().max(1e-300) {
            // equal steps over what is left (the stable step may have been
            // re-estimated by the last one)
            let longest = self.dt_s * (1.0 + self.settings.interval_stretch);
            let left = t_end - self.time_s;
            let steps = (left / longest).ceil().max(1.0);
            let dt = left / steps;
            self.step(dt).map_err(|cause| FeError::ExplicitFailed {
                step: self.steps,
                time: self.time_s,
                cause,
            })?;
        }
        for (k, &nd) in self.coupling_nodes.iter().enumerate() {
            self.surface_x[k] = self.x[nd];
            self.surface_v[k] = self.v[nd];
        }
        Ok(SurfaceState {
            nodes: &self.coupling_nodes,
            positions: &self.surface_x,
            velocities: &self.surface_v,
        })
    }

    /// Faces of the coupling surface (node ids, oriented out of the solid).
    pub fn coupling_faces(&self) -> &[[usize; 4]] {
        &self.coupling_faces
    }

    /// Lumped area [m²] of each coupling node in the current configuration
    /// (the area an [`ExplicitDynamics::advance`] traction acts on).
    pub fn coupling_node_areas_m2(&self, out: &mut [f64]) {
        for (o, a) in out.iter_mut().zip(&self.coupling_area) {
            *o = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        }
    }

    /// The current load factor.
    pub fn load_factor(&self) -> f64 {
        self.lambda
    }

    /// Euclidean norm of the out-of-balance force on the free dofs [N]
    /// (internal minus external, the inertial and damping forces of the
    /// step): zero at a static equilibrium.
    pub fn out_of_balance_n(&self) -> f64 {
        self.residual
            .iter()
            .zip(&self.pat.constrained)
            .filter(|(_, c)| !**c)
            .map(|(r, _)| r * r)
            .sum::<f64>()
            .sqrt()
    }

    /// Recomputes the forces of the current state (after
    /// [`ExplicitDynamics::set_load_factor`], for example).
    pub fn refresh_forces(&mut self) -> Result<(), FeError> {
        self.compute_forces()
            .map_err(|cause| FeError::ExplicitFailed {
                step: self.steps,
                time: self.time_s,
                cause,
            })
    }

    /// Advances by `steps` steps of the current stable size, the load
    /// factor set before each by `load(time_s)` (no coupling tractions
    /// change). Allocation-free apart from the contact search.
    pub fn run_steps(&mut self, steps: usize, load: impl Fn(f64) -> f64) -> Result<(), FeError> {
        for _ in 0..steps {
            let dt = self.dt_s;
            self.lambda = load(self.time_s + dt);
            self.step(dt).map_err(|cause| FeError::ExplicitFailed {
                step: self.steps,
                time: self.time_s,
                cause,
            })?;
        }
        Ok(())
    }

    /// Copy the dynamic state into `into`, reusing its buffers (the FSI
    /// sub-iteration returns to it before each pass).
    pub fn save_checkpoint(&self, into: &mut ExplicitCheckpoint) {
        into.x.clone_from(&self.x);
        into.v.clone_from(&self.v);
        into.residual.clone_from(&self.residual);
        into.external.clone_from(&self.external);
        into.external_prev.clone_from(&self.external_prev);
        into.coupling_force.clone_from(&self.coupling_force);
        into.coupling_area.clone_from(&self.coupling_area);
        into.lambda = self.lambda;
        into.time_s = self.time_s;
        into.steps = self.steps;
        into.dt_s = self.dt_s;
        into.energy = self.energy;
        into.strain_energy = self.strain_energy;
        // the masses change only with dynamic mass scaling; without, the
        // checkpoint leaves them out (a restore then keeps the model's)
        if self.settings.rescale_mass {
            into.mass.clone_from(&self.mass);
            into.density_scale.clone_from(&self.density_scale);
        } else {
            into.mass.clear();
            into.density_scale.clear();
        }
        into.added_mass_kg = self.added_mass_kg;
    }

    /// Return to a checkpoint of this model.
    pub fn restore_checkpoint(&mut self, from: &ExplicitCheckpoint) -> Result<(), FeError> {
        let scaled = !from.mass.is_empty();
        if from.x.len() != self.x.len()
            || from.coupling_force.len() != self.coupling_force.len()
            || (scaled
                && (from.mass.len() != self.mass.len()
                    || from.density_scale.len() != self.density_scale.len()))
        {
            return Err(FeError::WrongLength {
                name: "explicit checkpoint nodes",
                got: from.x.len(),
                expected: self.x.len(),
            });
        }
        self.x.copy_from_slice(&from.x);
        self.v.copy_from_slice(&from.v);
        self.residual.copy_from_slice(&from.residual);
        self.external.copy_from_slice(&from.external);
        self.external_prev.copy_from_slice(&from.external_prev);
        self.coupling_force.copy_from_slice(&from.coupling_force);
        self.coupling_area.copy_from_slice(&from.coupling_area);
        self.lambda = from.lambda;
        self.time_s = from.time_s;
        self.steps = from.steps;
        self.dt_s = from.dt_s;
        self.energy = from.energy;
        self.strain_energy = from.strain_energy;
        if scaled {
            self.mass.copy_from_slice(&from.mass);
            self.density_scale.copy_from_slice(&from.density_scale);
            self.added_mass_kg = from.added_mass_kg;
        }
        Ok(())
    }

    /// Nodal and element results of the current state.
    pub fn solution(&self) -> Solution {
        let mut s = results::postprocess(&self.model, &self.x, self.lambda);
        s.velocity = self.v.clone();
        s
    }
}

/// Element `e`'s lumped (row-sum) mass [kg], unscaled, per Gauss point
/// $q$ and node $a$: $\rho\,N_a(\xi_q)\,|J_q| w_q$; node $a$'s mass is the
/// sum over the points.
fn point_masses(model: &Model, e: usize, points: &[ReferencePoint; NQP]) -> [[f64; 8]; NQP] {
    let rho = model.material_of(e).density;
    std::array::from_fn(|q| {
        let n = hex8::shape(QP_XI[q]);
        std::array::from_fn(|a| rho * n[a] * points[q].volume_m3)
    })
}

/// The largest shear modulus [Pa] among the Gauss points of element `e`:
/// the matrix's, or where actuators are embedded the mixture
/// $(1-\phi)\,\mu_m + \phi\,\mu_a$ (their isochoric response is mixed in,
/// the volumetric one is the matrix's; see [`crate::assembly::local`]). A
/// 3 mm McKibben (15.34 MPa) in Ecoflex raises $K + \tfrac43\mu$ from 1.05 to
/// 8.9 MPa, the dilatational wave speed 2.9-fold: where the mesh is fine enough
/// for an element to lie inside an actuator, the matrix's step is unstable.
fn stiffest_shear_modulus(model: &Model, e: usize) -> f64 {
    let mu_m = model.material_of(e).shear_modulus();
    let i = model.active_index[e];
    if i == u32::MAX {
        return mu_m;
    }
    model.active_points[i as usize]
        .iter()
        .map(|p| (1.0 - p.fraction) * mu_m + p.fraction * p.material.shear_modulus())
        .fold(mu_m, f64::max)
}

/// Stable step of one element [s]: $L_e / (\sqrt3\, c_d)$ with $L_e = V_e/A_{max}$
/// (exact for the dilatational mode of a cubic Q1/P0 element with lumped mass:
/// $\omega_{max} = 2\sqrt3\,c_d/h$).
fn element_stable_dt(model: &Model, e: usize, x: &[[f64; 3]], density_scale: f64) -> f64 {
    let xe = model.mesh.element_coords(e, x);
    let vol: f64 = QP_XI.iter().map(|&xi| hex8::gradients(&xe, xi).1).sum();
    let mut amax = 0.0f64;
    for f in &FACES {
        let xf: [[f64; 3]; 4] = std::array::from_fn(|a| xe[f[a]]);
        let na = quad4::nodal_area_vectors(&xf);
        let mut s = [0.0; 3];
        for v in &na {
            for i in 0..3 {
                s[i] += v[i];
            }
        }
        amax = amax.max((s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt());
    }
    let m = model.material_of(e);
    let cd = ((m.bulk_modulus + 4.0 / 3.0 * stiffest_shear_modulus(model, e))
        / (m.density * density_scale))
        .sqrt();
    if vol > 0.0 && amax > 0.0 {
        vol / amax / (3f64.sqrt() * cd)
    } else {
        f64::INFINITY
    }
}
