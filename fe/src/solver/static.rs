//! Implicit quasi-static solution: Newton-Raphson with the consistent
//! tangent, a backtracking line search, and adaptive load stepping with
//! cut-back.
//!
//! The load factor $\lambda$ ramps every load and prescribed displacement from
//! 0 to 1. Each increment $\Delta\lambda$ is solved by Newton iterations
//! $\mathbf K\,\Delta\mathbf x = -\mathbf R$, $\mathbf x \leftarrow \mathbf x + \alpha\,\Delta\mathbf x$. The prescribed
//! displacements are not moved ahead of the free nodes: the first iteration
//! of an increment solves $\mathbf K_{ff}\Delta\mathbf x_f = -(\mathbf R_f + \mathbf K_{fc}\Delta\mathbf u_c)$ at the last
//! equilibrium and moves both together (taken whole, $\alpha = 1$; an inversion
//! cuts the increment back), which leaves a residual second order in
//! $\Delta\lambda$. (Moving the constrained nodes alone first concentrates the
//! increment in the elements next to them: far from equilibrium, indefinite
//! tangents, 3-8 times the iterations on a dog-bone pull.) An increment has
//! converged when the residual norm satisfies
//! $\|\mathbf R\| \le \epsilon_R\, \max(\|\mathbf R_0\|, \|\mathbf f_{ext}\|)$ or the energy norm
//! $|\Delta\mathbf x\cdot\mathbf R| \le \epsilon_E\,|\Delta\mathbf x_0\cdot\mathbf R_0|$. If it does not converge
//! in `max_newton_iterations`, or every line-search trial inverts an element,
//! the state is restored and $\Delta\lambda$ halved; when $\Delta\lambda$ falls below
//! `min_increment` the solve stops with [`FeError::StaticSolveFailed`], naming
//! the step, the load factor and the cause (with the element id and position
//! for an inversion), unless [`Stabilization`] is set (the default): then
//! the increments go on with a pseudo-viscous term that carries the solve
//! past the instability, and the state at full load is relaxed until plain
//! Newton converges (a verified static equilibrium). Converged increments in
//! few iterations grow $\Delta\lambda$.

use std::time::Instant;

use crate::assembly::global::{self, Extras, Pattern};
use crate::cavity::CavityWork;
use crate::element::hex8;
use crate::error::{FeError, StepFailure, check_range};
use crate::model::Model;
use crate::results::{self, Solution, SolveStats};
use crate::solver::linear::{FactorReuse, LinearSolver, LinearSolverKind};
use crate::solver::ordering::FillOrdering;

/// Settings of the static solver (dimensionless).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticSettings {
    /// First load increment, fraction of the full load, in (0, 1].
    pub initial_increment: f64,
    /// Smallest increment before giving up.
    pub min_increment: f64,
    pub max_increment: f64,
    pub max_newton_iterations: usize,
    /// Relative residual tolerance $\epsilon_R$.
    pub residual_tolerance: f64,
    /// Relative energy tolerance $\epsilon_E$.
    pub energy_tolerance: f64,
    pub line_search: bool,
    pub linear_solver: LinearSolverKind,
    /// Fill-reducing ordering for Cholesky (LU uses COLAMD).
    pub ordering: FillOrdering,
    /// Conjugate gradients preconditioned by the last Cholesky factor before
    /// refactoring (see [`FactorReuse`]); `None` refactors every Newton iteration.
    pub factor_reuse: Option<FactorReuse>,
    /// Augmented-Lagrangian (Uzawa) enforcement of near-incompressibility:
    /// after the full load has converged, the element pressure multipliers
    /// are updated, $\hat p_e \leftarrow \hat p_e + K(\bar J_e - 1)$, and Newton re-run,
    /// until $\max_e|\bar J_e - 1| \le$ `volume_tolerance`. Lets a moderate penalty
    /// K (good Newton convergence) reach the incompressible limit.
    pub augmented_lagrangian: Option<AugmentedLagrangian>,
    /// Viscous stabilization used only where plain Newton stops (see
    /// [`Stabilization`]); `None` stops there with the error.
    pub stabilization: Option<Stabilization>,
}

/// Pseudo-viscous stabilization of a quasi-static solve past a local
/// instability (a buckle or crease of the wall, where the tangent turns
/// singular and load-controlled Newton stalls), after Abaqus/Standard's
/// automatic stabilization.
///
/// Once the increment has been cut below `min_increment`, every later
/// increment solves
/// $$ \mathbf R(\mathbf x) + \frac{c}{\Delta\lambda}\,\mathbf V\,(\mathbf x - \mathbf x_n) = 0, $$
/// with $\mathbf V$ the nodal volumes [m^3] (a unit-density lumped mass),
/// $\mathbf x_n$ the previous increment's state and $c$ [Pa] chosen so
/// that an increment like the last plain one would dissipate
/// `dissipated_energy_fraction` of the strain energy $W$:
/// $c = f\,W\,\Delta\lambda_{last} / \sum_a V_a|\Delta\mathbf x_a|^2_{last}$.
/// If the stabilized increments stall too, $c$ is raised tenfold (at most
/// three times). At full load the damping is relaxed (pseudo-time steps
/// doubling in length) until plain Newton converges from the state reached
/// (the tolerance relative to the largest force scale of the increments):
/// the returned state is a true static equilibrium, the damping only
/// chose the path to it. The dissipated energy is reported in
/// [`SolveStats::stabilization_dissipation`]; where no equilibrium exists
/// (a load beyond a limit point) the solve fails with
/// [`StepFailure::NoEquilibriumAfterStabilization`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stabilization {
    /// Dissipation per increment over strain energy that sets $c$, in (0, 1).
    pub dissipated_energy_fraction: f64,
    /// Pseudo-time steps at full load before giving up, in [1, 1000].
    pub max_relaxation_steps: usize,
}

impl Default for Stabilization {
    fn default() -> Self {
        Self {
            dissipated_energy_fraction: 2e-4,
            max_relaxation_steps: 40,
        }
    }
}

/// Settings of the Uzawa loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AugmentedLagrangian {
    /// Allowed max |Jbar - 1|.
    pub volume_tolerance: f64,
    pub max_updates: usize,
}

impl Default for StaticSettings {
    fn default() -> Self {
        Self {
            initial_increment: 0.25,
            min_increment: 1e-4,
            max_increment: 1.0,
            max_newton_iterations: 25,
            residual_tolerance: 1e-8,
            energy_tolerance: 1e-20,
            line_search: true,
            linear_solver: LinearSolverKind::Auto,
            ordering: FillOrdering::NestedDissection,
            factor_reuse: Some(FactorReuse::default()),
            augmented_lagrangian: None,
            stabilization: Some(Stabilization::default()),
        }
    }
}

impl StaticSettings {
    pub fn validate(&self) -> Result<(), FeError> {
        if let Some(r) = self.factor_reuse {
            check_range(
                "factor_reuse.tolerance",
                r.tolerance,
                0.0,
                1e-3,
                false,
                true,
                "in (0, 1e-3]",
            )?;
            check_range(
                "factor_reuse.max_forcing",
                r.max_forcing,
                r.tolerance,
                0.5,
                true,
                true,
                "in [factor_reuse.tolerance, 0.5]",
            )?;
            check_range(
                "factor_reuse.max_iterations",
                r.max_iterations as f64,
                1.0,
                1000.0,
                true,
                true,
                "in [1, 1000]",
            )?;
        }
        check_range(
            "initial_increment",
            self.initial_increment,
            0.0,
            1.0,
            false,
            true,
            "in (0, 1]",
        )?;
        check_range(
            "min_increment",
            self.min_increment,
            0.0,
            self.initial_increment,
            false,
            true,
            "in (0, initial_increment]",
        )?;
        check_range(
            "max_increment",
            self.max_increment,
            self.initial_increment,
            1.0,
            true,
            true,
            "in [initial_increment, 1]",
        )?;
        check_range(
            "max_newton_iterations",
            self.max_newton_iterations as f64,
            1.0,
            1000.0,
            true,
            true,
            "in [1, 1000]",
        )?;
        check_range(
            "residual_tolerance",
            self.residual_tolerance,
            0.0,
            1.0,
            false,
            false,
            "in (0, 1)",
        )?;
        if let Some(st) = self.stabilization {
            check_range(
                "stabilization.dissipated_energy_fraction",
                st.dissipated_energy_fraction,
                0.0,
                1.0,
                false,
                false,
                "in (0, 1)",
            )?;
            check_range(
                "stabilization.max_relaxation_steps",
                st.max_relaxation_steps as f64,
                1.0,
                1000.0,
                true,
                true,
                "in [1, 1000]",
            )?;
        }
        check_range(
            "energy_tolerance",
            self.energy_tolerance,
            0.0,
            1.0,
            false,
            false,
            "in (0, 1)",
        )?;
        Ok(())
    }
}

/// A static solver bound to one mesh and constraint set. Reuse it to solve
/// the same model with other material parameters or load magnitudes: the
/// pattern, coloring and symbolic factorization are kept.
pub struct StaticSolver {
    pub settings: StaticSettings,
    pat: Pattern,
    lin: LinearSolver,
    values: Vec<f64>,
    residual: Vec<f64>,
    trial_residual: Vec<f64>,
    dx: Vec<f64>,
    /// Pending motion of the prescribed dofs to their targets [m] (zero on free dofs).
    lift: Vec<f64>,
    n_nodes: usize,
    n_elements: usize,
    prescribed_dofs: Vec<usize>,
    n_pressure_faces: usize,
    /// Blocked fluid cavity terms (see [`crate::cavity`]).
    cavity: Option<CavityWork>,
    /// Scratch for the two right-hand sides of the Sherman-Morrison solve.
    rhs2: Vec<f64>,
    /// Round-off force level [N]: 1e-6 mu_max V^(2/3); residuals below
    /// `residual_tolerance` times this count as zero.
    force_floor: f64,
    multipliers: Vec<f64>,
    jbar: Vec<f64>,
    /// Nodal volume [m^3] (row sums of the unit-density consistent mass)
    /// of each dof's node, 0 on constrained dofs: the V of the damping.
    dof_volume: Vec<f64>,
    /// Largest force scale of the increments so far [N].
    load_scale: f64,
    /// Node pairs the pattern couples for the self-contact, beyond the
    /// elements' (see [`crate::contact`]); grows during a solve.
    contact_links: Vec<(usize, usize)>,
    /// The self-contact's candidate pairs of the current Newton solve.
    contact_candidates: Vec<crate::contact::Candidate>,
}

/// The pseudo-viscous term of a stabilized Newton solve: the force
/// `rate` V (x - `anchor`) on the free dofs, `rate` = c / dlambda [Pa].
#[derive(Clone, Copy)]
struct Damping<'a> {
    rate: f64,
    anchor: &'a [[f64; 3]],
}

/// How one Newton solve runs.
#[derive(Clone, Copy)]
struct NewtonMode<'a> {
    max_iterations: usize,
    /// Floor on the force scale of the convergence test [N]: 0, except
    /// when relaxing at full load, whose start is already near equilibrium
    /// (its own residual is no scale).
    min_scale: f64,
    damping: Option<Damping<'a>>,
}

/// Where the stabilization stands during one solve.
struct StabilizedRun {
    /// Damping coefficient c [Pa].
    coefficient: f64,
    /// Load factor and cause where plain Newton stopped.
    stalled_at: f64,
    first_cause: StepFailure,
    /// Increment to restart from after raising c.
    restart_increment: f64,
    raises: usize,
}

impl StabilizedRun {
    /// The failure of a stabilized solve that found no equilibrium, having
    /// reached load factor `reached`; `cause` is its last Newton failure.
    fn no_equilibrium(
        &self,
        load_step: usize,
        increment: f64,
        reached: f64,
        relaxation_steps: usize,
        cause: &StepFailure,
    ) -> FeError {
        let (residual, tolerance) = match cause {
            StepFailure::NotConverged {
                residual,
                tolerance,
                ..
            } => (*residual, *tolerance),
            _ => (f64::NAN, f64::NAN),
        };
        FeError::StaticSolveFailed {
            load_step,
            load_factor: self.stalled_at,
            increment,
            cause: StepFailure::NoEquilibriumAfterStabilization {
                stalled_at: self.stalled_at,
                first_cause: Box::new(self.first_cause.clone()),
                reached,
                relaxation_steps,
                residual,
                tolerance,
            },
        }
    }
}

/// Solves `model` from the reference configuration (convenience wrapper
/// around [`StaticSolver`]).
pub fn solve_static(model: &Model, settings: &StaticSettings) -> Result<Solution, FeError> {
    StaticSolver::new(model, *settings)?.solve(model)
}

/// True if every boundary edge of the pressure surfaces is fully fixed
/// (then the load stiffness is symmetric on the free dofs).
fn pressure_boundary_fixed(model: &Model) -> bool {
    use std::collections::HashMap;
    let mut edges: HashMap<(usize, usize), i32> = HashMap::new();
    let cavity_faces = model.blocked_cavity.iter().flat_map(|c| c.faces.iter());
    for f in model
        .pressure_faces
        .iter()
        .map(|(f, _)| f)
        .chain(cavity_faces)
    {
        for a in 0..4 {
            let (p, q) = (f[a], f[(a + 1) % 4]);
            if p != q {
                *edges.entry((p.min(q), p.max(q))).or_default() += 1;
            }
        }
    }
    let mut fixed = vec![0u8; model.mesh.nodes.len()];
    for &(d, _) in &model.prescribed {
        fixed[d / 3] += 1;
    }
    edges
        .iter()
        .filter(|(_, c)| **c == 1)
        .all(|((p, q), _)| fixed[*p] == 3 && fixed[*q] == 3)
}

impl StaticSolver {
    pub fn new(model: &Model, settings: StaticSettings) -> Result<Self, FeError> {
        settings.validate()?;
        let pat = Pattern::new(model);
        let symmetric = (model.pressure_faces.is_empty() && model.blocked_cavity.is_none())
            || pressure_boundary_fixed(model);
        let lin = LinearSolver::new(
            &pat,
            settings.linear_solver,
            symmetric,
            settings.ordering,
            settings.factor_reuse,
        )
        .map_err(|cause| FeError::StaticSolveFailed {
            load_step: 0,
            load_factor: 0.0,
            increment: 0.0,
            cause,
        })?;
        let n = pat.n;
        let cavity = CavityWork::new(model, &pat);
        let dof_volume = dof_volumes(model, &pat.constrained);
        Ok(Self {
            rhs2: if cavity.is_some() {
                vec![0.0; 2 * n]
            } else {
                Vec::new()
            },
            cavity,
            settings,
            values: vec![0.0; pat.nnz()],
            residual: vec![0.0; n],
            trial_residual: vec![0.0; n],
            dx: vec![0.0; n],
            lift: vec![0.0; n],
            pat,
            lin,
            n_nodes: model.mesh.nodes.len(),
            n_elements: model.mesh.elements.len(),
            prescribed_dofs: model.prescribed.iter().map(|p| p.0).collect(),
            n_pressure_faces: model.pressure_faces.len(),
            multipliers: vec![0.0; model.mesh.elements.len()],
            jbar: vec![0.0; model.mesh.elements.len()],
            dof_volume,
            load_scale: 0.0,
            contact_links: Vec::new(),
            contact_candidates: Vec::new(),
            force_floor: 1e-6
                * model
                    .materials
                    .iter()
                    .map(|m| m.shear_modulus())
                    .fold(0.0, f64::max)
                * model.mesh.volume().powf(2.0 / 3.0),
        })
    }

    fn check_compatible(&self, model: &Model) -> Result<(), FeError> {
        let same = model.mesh.nodes.len() == self.n_nodes
            && model.mesh.elements.len() == self.n_elements
            && model.pressure_faces.len() == self.n_pressure_faces
            && model.blocked_cavity.is_some() == self.cavity.is_some()
            && model.prescribed.len() == self.prescribed_dofs.len()
            && model
                .prescribed
                .iter()
                .zip(&self.prescribed_dofs)
                .all(|(a, b)| a.0 == *b);
        if same {
            Ok(())
        } else {
            Err(FeError::IncompatibleModel { reason: "node, element, pressure-facet or constrained-dof sets differ from the model the solver was built for".into() })
        }
    }

    /// Solves the model from its reference configuration.
    pub fn solve(&mut self, model: &Model) -> Result<Solution, FeError> {
        self.check_compatible(model)?;
        let t0 = Instant::now();
        self.load_scale = 0.0;
        let s = self.settings;
        let mut stats = SolveStats::default();
        self.multipliers.iter_mut().for_each(|m| *m = 0.0);
        // a solve is independent of earlier ones: no factor is carried over,
        // and the pattern is the elements' again
        self.lin.forget_factor();
        if !self.contact_links.is_empty() {
            self.set_contact_links(model, Vec::new()).map_err(|cause| {
                FeError::StaticSolveFailed {
                    load_step: 0,
                    load_factor: 0.0,
                    increment: 0.0,
                    cause,
                }
            })?;
        }
        let mut x: Vec<[f64; 3]> = model.mesh.nodes.clone();
        let mut x_saved = x.clone();
        let mut x_trial = x.clone();
        let mut lambda = 0.0f64;
        let mut dl = s.initial_increment;
        let mut step = 0usize;
        let mut energy = 0.0;
        // (increment, sum_a V_a |dx_a|^2) of the last converged plain increment
        let mut last_plain: Option<(f64, f64)> = None;
        let mut stab: Option<StabilizedRun> = None;
        while lambda < 1.0 - 1e-12 {
            step += 1;
            let dl_now = dl.min(1.0 - lambda);
            let target = lambda + dl_now;
            x_saved.copy_from_slice(&x);
            let damping = stab.as_ref().map(|st| Damping {
                rate: st.coefficient / dl_now,
                anchor: &x_saved,
            });
            let mode = NewtonMode {
                damping,
                ..self.plain()
            };
            match self.newton(model, &mut x, &mut x_trial, target, mode, &mut stats) {
                Ok((iters, e)) => {
                    energy = e;
                    lambda = target;
                    stats.load_steps += 1;
                    stats.history.push((lambda, iters));
                    if let Some(c) = model.blocked_cavity() {
                        let v = crate::cavity::volume(&c.faces, &x, c.z_cap_m);
                        stats
                            .cavity_pressure_history_pa
                            .push((lambda, c.pressure(v)));
                    }
                    let moved = volume_weighted_motion(&self.dof_volume, &x, &x_saved);
                    match damping {
                        Some(d) => stats.stabilization_dissipation += d.rate * moved,
                        None => last_plain = Some((dl_now, moved)),
                    }
                    if iters <= 5 {
                        dl = (dl_now * 1.5).min(s.max_increment);
                    } else {
                        dl = dl_now;
                    }
                }
                Err(cause) => {
                    x.copy_from_slice(&x_saved);
                    stats.cutbacks += 1;
                    dl = 0.5 * dl_now;
                    if dl < s.min_increment {
                        let fail = |cause| FeError::StaticSolveFailed {
                            load_step: step,
                            load_factor: lambda,
                            increment: dl_now,
                            cause,
                        };
                        let Some(settings) = s.stabilization else {
                            return Err(fail(cause));
                        };
                        match stab.as_mut() {
                            None => {
                                // engage: c from the last plain increment
                                let Some((dl_last, moved)) = last_plain else {
                                    return Err(fail(cause));
                                };
                                if moved <= 0.0 || energy <= 0.0 {
                                    return Err(fail(cause));
                                }
                                let coefficient =
                                    settings.dissipated_energy_fraction * energy * dl_last / moved;
                                stats.stabilized_from = Some(lambda);
                                stats.stabilization_coefficient = coefficient;
                                stab = Some(StabilizedRun {
                                    coefficient,
                                    stalled_at: lambda,
                                    first_cause: cause,
                                    restart_increment: dl_last,
                                    raises: 0,
                                });
                                dl = dl_last;
                            }
                            Some(st) if st.raises < 3 => {
                                st.coefficient *= 10.0;
                                st.raises += 1;
                                stats.stabilization_coefficient = st.coefficient;
                                dl = st.restart_increment;
                            }
                            Some(st) => {
                                return Err(st.no_equilibrium(step, dl_now, lambda, 0, &cause));
                            }
                        }
                    }
                }
            }
        }
        if let Some(st) = stab {
            // relax the damping at full load until plain Newton converges
            let mut tau = dl.min(1.0);
            let mut relaxation = 0usize;
            let max_steps = s.stabilization.map_or(0, |z| z.max_relaxation_steps);
            loop {
                // plain Newton after 0, 1, 2, 4, 8, ... relaxation steps
                if relaxation == 0 || relaxation.is_power_of_two() || relaxation == max_steps {
                    x_saved.copy_from_slice(&x);
                    step += 1;
                    let probe = NewtonMode {
                        // a state close enough to converge does so quickly:
                        // the attempts before the last are cut short
                        max_iterations: if relaxation < max_steps {
                            s.max_newton_iterations.min(10)
                        } else {
                            s.max_newton_iterations
                        },
                        // the tolerance is relative to the load's force scale
                        min_scale: self.load_scale,
                        damping: None,
                    };
                    match self.newton(model, &mut x, &mut x_trial, 1.0, probe, &mut stats) {
                        Ok((iters, e)) => {
                            energy = e;
                            stats.history.push((1.0, iters));
                            break;
                        }
                        Err(cause) => {
                            x.copy_from_slice(&x_saved);
                            if relaxation >= max_steps {
                                return Err(
                                    st.no_equilibrium(step, 0.0, lambda, relaxation, &cause)
                                );
                            }
                        }
                    }
                }
                relaxation += 1;
                stats.relaxation_steps = relaxation;
                x_saved.copy_from_slice(&x);
                let damping = Damping {
                    rate: st.coefficient / tau,
                    anchor: &x_saved,
                };
                let mode = NewtonMode {
                    damping: Some(damping),
                    ..self.plain()
                };
                step += 1;
                match self.newton(model, &mut x, &mut x_trial, 1.0, mode, &mut stats) {
                    Ok((iters, _)) => {
                        stats.history.push((1.0, iters));
                        stats.stabilization_dissipation +=
                            damping.rate * volume_weighted_motion(&self.dof_volume, &x, &x_saved);
                        tau *= 2.0;
                    }
                    Err(_) => {
                        x.copy_from_slice(&x_saved);
                        tau *= 0.25;
                    }
                }
            }
        }
        if let Some(al) = s.augmented_lagrangian {
            for _ in 0..=al.max_updates {
                global::mean_dilatations(model, &x, &mut self.jbar);
                let dev = self.jbar.iter().fold(0.0f64, |m, j| m.max((j - 1.0).abs()));
                stats.max_volume_change = dev;
                if dev <= al.volume_tolerance || stats.augmented_updates == al.max_updates {
                    break;
                }
                for (e, m) in self.multipliers.iter_mut().enumerate() {
                    *m += model.material_of(e).bulk_modulus * (self.jbar[e] - 1.0);
                }
                stats.augmented_updates += 1;
                step += 1;
                match self.newton(model, &mut x, &mut x_trial, 1.0, self.plain(), &mut stats) {
                    Ok((iters, e)) => {
                        energy = e;
                        stats.history.push((1.0, iters));
                    }
                    Err(cause) => {
                        return Err(FeError::StaticSolveFailed {
                            load_step: step,
                            load_factor: 1.0,
                            increment: 0.0,
                            cause,
                        });
                    }
                }
            }
        } else {
            global::mean_dilatations(model, &x, &mut self.jbar);
            stats.max_volume_change = self.jbar.iter().fold(0.0f64, |m, j| m.max((j - 1.0).abs()));
        }
        stats.strain_energy = energy;
        stats.cholesky_factorizations = self.lin.factorizations.0;
        stats.lu_factorizations = self.lin.factorizations.1;
        stats.indefinite_factorizations = self.lin.factorizations.2;
        stats.symbolic_seconds = self.lin.symbolic_seconds;
        stats.factor_entries = self.lin.factor_entries;
        stats.factor_flops = self.lin.factor_flops;
        stats.reused_factor_solves = self.lin.reused_solves;
        stats.cg_iterations = self.lin.cg_iterations;
        stats.numeric_factor_seconds = self.lin.factor_seconds;
        stats.cg_seconds = self.lin.cg_seconds;
        stats.dofs = self.pat.n;
        stats.matrix_entries = self.pat.nnz();
        stats.total_seconds = t0.elapsed().as_secs_f64();
        let mut sol = results::postprocess(model, &x, 1.0);
        sol.stats = stats;
        Ok(sol)
    }

    /// Newton iterations at load factor `lambda`; returns (iterations,
    /// strain energy). With self-contact, the active-set loop of
    /// [`crate::contact`]: Newton on the candidates within one facet size of
    /// its iterates, then again from the converged state while it has pairs
    /// in contact that were not candidates.
    fn newton(
        &mut self,
        model: &Model,
        x: &mut [[f64; 3]],
        x_trial: &mut [[f64; 3]],
        lambda: f64,
        mode: NewtonMode,
        stats: &mut SolveStats,
    ) -> Result<(usize, f64), StepFailure> {
        const ROUNDS: usize = 8;
        let Some(contact) = &model.self_contact else {
            return self.newton_on_candidates(model, x, x_trial, lambda, mode, stats);
        };
        self.contact_candidates.clear();
        let mut iterations = 0;
        let (mut missed, mut node) = (0, None);
        for round in 0..ROUNDS {
            if round > 0 {
                stats.contact_rounds += 1;
            }
            let (it, energy) = self.newton_on_candidates(model, x, x_trial, lambda, mode, stats)?;
            iterations += it;
            (missed, node) = contact.missed(x, &self.contact_candidates);
            if missed == 0 {
                return Ok((iterations, energy));
            }
        }
        let node = node.unwrap_or(0);
        Err(StepFailure::ContactNotSettled {
            rounds: ROUNDS,
            new_pairs: missed,
            node,
            x: x[node][0],
            y: x[node][1],
            z: x[node][2],
        })
    }

    /// Adds the self-contact's candidates at `x` to the solve's (they are
    /// never dropped within a solve) and grows the pattern by their links.
    fn gather_contact_candidates(
        &mut self,
        model: &Model,
        x: &[[f64; 3]],
        stats: &mut SolveStats,
    ) -> Result<(), StepFailure> {
        let Some(contact) = &model.self_contact else {
            return Ok(());
        };
        let before = self.contact_candidates.len();
        self.contact_candidates.extend(contact.candidates(x));
        self.contact_candidates.sort_unstable();
        self.contact_candidates.dedup();
        if self.contact_candidates.len() == before {
            return Ok(());
        }
        let need = contact.links(&self.contact_candidates);
        if need
            .iter()
            .any(|l| self.contact_links.binary_search(l).is_err())
        {
            let mut all = std::mem::take(&mut self.contact_links);
            all.extend(need);
            all.sort_unstable();
            all.dedup();
            self.set_contact_links(model, all)?;
            stats.contact_pattern_rebuilds += 1;
        }
        Ok(())
    }

    /// Newton iterations at load factor `lambda`, the self-contact's
    /// candidates gathered at every iterate; returns (iterations, strain energy).
    fn newton_on_candidates(
        &mut self,
        model: &Model,
        x: &mut [[f64; 3]],
        x_trial: &mut [[f64; 3]],
        lambda: f64,
        mode: NewtonMode,
        stats: &mut SolveStats,
    ) -> Result<(usize, f64), StepFailure> {
        let s = self.settings;
        let mut scale = 0.0f64;
        let mut e0 = 0.0f64;
        let mut rnorm_last = f64::INFINITY;
        let mut rnorm_before;
        for iter in 0..mode.max_iterations {
            // prescribed dofs still short of their targets at this load factor
            let mut lifting = false;
            for &(d, u) in &model.prescribed {
                let du = model.mesh.nodes[d / 3][d % 3] + lambda * u - x[d / 3][d % 3];
                self.lift[d] = du;
                lifting |= du != 0.0;
            }
            self.gather_contact_candidates(model, x, stats)?;
            let ta = Instant::now();
            let tot = global::assemble_with::<true>(
                model,
                &self.pat,
                &Extras {
                    x,
                    lambda,
                    multipliers: Some(&self.multipliers),
                    velocity: None,
                    lift: lifting.then_some(&self.lift[..]),
                    reference_points: None,
                },
                &mut self.values,
                &mut self.residual,
                None,
                None,
            )?;
            if let Some(w) = self.cavity.as_mut() {
                w.add::<true>(model, &self.pat, x, &mut self.values, &mut self.residual);
            }
            if let Some(c) = &model.self_contact {
                let t = c.add(
                    x,
                    &self.contact_candidates,
                    &self.pat,
                    &mut self.residual,
                    Some(&mut self.values),
                );
                stats.contact_active_pairs = t.active_pairs;
                stats.contact_max_overlap_m = t.max_overlap_m;
            }
            if let Some(d) = mode.damping {
                add_damping_force(&self.dof_volume, d, x, &mut self.residual);
                for (dof, &v) in self.dof_volume.iter().enumerate() {
                    if v != 0.0 {
                        self.values[self.pat.diag[dof] as usize] += d.rate * v;
                    }
                }
            }
            stats.assembly_seconds += ta.elapsed().as_secs_f64();
            stats.assemblies += 1;
            let rnorm = norm(&self.residual);
            if iter == 0 {
                stats.last_increment_residuals.clear();
            }
            stats.last_increment_residuals.push(rnorm);
            if let Some(d) = self.residual.iter().position(|v| !v.is_finite()) {
                return Err(StepFailure::NonFinite {
                    dof: d,
                    node: d / 3,
                });
            }
            if iter == 0 {
                scale = rnorm
                    .max(tot.external_norm)
                    .max(self.force_floor)
                    .max(mode.min_scale);
                self.load_scale = self.load_scale.max(scale);
            }
            if !lifting && rnorm <= s.residual_tolerance * scale {
                return Ok((iter, tot.strain_energy));
            }
            rnorm_before = rnorm_last;
            rnorm_last = rnorm;
            for (d, r) in self.dx.iter_mut().zip(&self.residual) {
                *d = -r;
            }
            // inexact Newton forcing term for an iterative solve: the quadratic
            // rate (|R_k| / |R_k-1|)^2 (Eisenstat and Walker 1996, choice 2 with
            // gamma = 1), but no tighter than needed to land two digits below
            // the Newton tolerance (the linear solve must not limit the accuracy)
            let forcing = if iter == 0 {
                1.0
            } else {
                (rnorm / rnorm_before).powi(2)
            }
            .max(0.01 * s.residual_tolerance * scale / rnorm);
            let tf = Instant::now();
            if let Some(w) = self.cavity.as_mut() {
                // two right-hand sides with one factorization, then Sherman-Morrison
                let n = self.dx.len();
                self.rhs2[..n].copy_from_slice(&self.dx);
                self.rhs2[n..].copy_from_slice(&w.n_vec);
                self.lin
                    .solve_to(&self.pat, &self.values, &mut self.rhs2, forcing)?;
                self.dx.copy_from_slice(&self.rhs2[..n]);
                w.z.copy_from_slice(&self.rhs2[n..]);
                w.rank_one_correct(&mut self.dx);
            } else {
                self.lin
                    .solve_to(&self.pat, &self.values, &mut self.dx, forcing)?;
            }
            stats.factorization_seconds += tf.elapsed().as_secs_f64();
            stats.newton_iterations += 1;
            if lifting {
                for &(d, _) in &model.prescribed {
                    self.dx[d] = self.lift[d];
                }
            }
            let en = dot(&self.dx, &self.residual).abs();
            if iter == 0 {
                e0 = en.max(1e-300);
            }
            // line search on the energy (directional derivative)
            // g(alpha) = dx . R(x + alpha dx), Bonet and Wood (2008) sec. 7.6.3:
            // accept unless the step overshoots the energy minimum along dx by more
            // than a factor 2 (g(alpha)/g(0) < -1); then
            // move to the secant root; halve on inversion.
            let g0 = dot(&self.dx, &self.residual);
            // with self-contact, no surface node moves more than its facet
            // size in one iteration: the candidates of the solve cover that
            // band, so no node passes through a facet unseen
            let mut alpha = match (&model.self_contact, lifting) {
                (Some(c), false) => c.step_limit(&self.dx).min(1.0),
                _ => 1.0f64,
            };
            let mut accepted = None;
            let mut last_inversion = None;
            let mut refinements = 0;
            for _ in 0..12 {
                for (n, xt) in x_trial.iter_mut().enumerate() {
                    for i in 0..3 {
                        xt[i] = x[n][i] + alpha * self.dx[3 * n + i];
                    }
                }
                let ta = Instant::now();
                let r = global::assemble_with::<false>(
                    model,
                    &self.pat,
                    &Extras {
                        x: x_trial,
                        lambda,
                        multipliers: Some(&self.multipliers),
                        velocity: None,
                        lift: None,
                        reference_points: None,
                    },
                    &mut [],
                    &mut self.trial_residual,
                    None,
                    None,
                );
                if let (Ok(_), Some(w)) = (&r, self.cavity.as_mut()) {
                    w.add::<false>(model, &self.pat, x_trial, &mut [], &mut self.trial_residual);
                }
                if let (Ok(_), Some(c)) = (&r, &model.self_contact) {
                    c.add(
                        x_trial,
                        &self.contact_candidates,
                        &self.pat,
                        &mut self.trial_residual,
                        None,
                    );
                }
                if let (Ok(_), Some(d)) = (&r, mode.damping) {
                    add_damping_force(&self.dof_volume, d, x_trial, &mut self.trial_residual);
                }
                stats.assembly_seconds += ta.elapsed().as_secs_f64();
                match r {
                    // the step that carries the prescribed motion is taken whole
                    // (a fraction of it is not a state of this load factor):
                    // if it inverts an element, the increment is cut back
                    Err(e) if lifting => return Err(e),
                    Err(e) => {
                        last_inversion = Some(e);
                        alpha *= 0.5;
                    }
                    Ok(_) => {
                        let g = dot(&self.dx, &self.trial_residual);
                        if !g.is_finite() && !lifting {
                            alpha *= 0.5;
                            continue;
                        }
                        let rho = if g0 != 0.0 { g / g0 } else { 0.0 };
                        if !s.line_search || lifting || rho >= -1.0 || refinements >= 2 {
                            accepted = Some(alpha);
                            break;
                        }
                        // derivative changed sign: secant root on [0, alpha]
                        alpha *= (1.0 / (1.0 - rho)).max(0.1);
                        refinements += 1;
                    }
                }
            }
            let Some(alpha) = accepted else {
                return Err(last_inversion.unwrap_or_else(|| {
                    not_converged(iter + 1, &self.residual, x, s.residual_tolerance * scale)
                }));
            };
            for (n, xn) in x.iter_mut().enumerate() {
                for i in 0..3 {
                    xn[i] += alpha * self.dx[3 * n + i];
                }
            }
            if lifting {
                // land exactly on the targets (alpha = 1; no round-off left to lift)
                for &(d, u) in &model.prescribed {
                    x[d / 3][d % 3] = model.mesh.nodes[d / 3][d % 3] + lambda * u;
                }
            }
            if iter > 0 && !lifting && alpha == 1.0 && en <= s.energy_tolerance * e0 {
                let tot = global::assemble_with::<false>(
                    model,
                    &self.pat,
                    &Extras {
                        x,
                        lambda,
                        multipliers: Some(&self.multipliers),
                        velocity: None,
                        lift: None,
                        reference_points: None,
                    },
                    &mut [],
                    &mut self.trial_residual,
                    None,
                    None,
                )?;
                return Ok((iter + 1, tot.strain_energy));
            }
        }
        Err(not_converged(
            mode.max_iterations,
            &self.residual,
            x,
            s.residual_tolerance * scale,
        ))
    }
}

impl StaticSolver {
    /// Rebuilds the pattern with the elements' couplings and `links`, and
    /// the linear solver and cavity terms on it (the ordering and symbolic
    /// factorization are redone; the counters carry on).
    fn set_contact_links(
        &mut self,
        model: &Model,
        links: Vec<(usize, usize)>,
    ) -> Result<(), StepFailure> {
        self.contact_links = links;
        self.pat = Pattern::with_links(model, &self.contact_links);
        self.lin = self.lin.rebuilt_for(&self.pat)?;
        self.values = vec![0.0; self.pat.nnz()];
        self.cavity = CavityWork::new(model, &self.pat);
        Ok(())
    }

    /// Newton as the settings say: no damping, no floor on the force scale.
    fn plain(&self) -> NewtonMode<'static> {
        NewtonMode {
            max_iterations: self.settings.max_newton_iterations,
            min_scale: 0.0,
            damping: None,
        }
    }
}

/// r += rate V (x - x_n) on the free dofs (`dof_volume` 0 elsewhere).
fn add_damping_force(dof_volume: &[f64], d: Damping, x: &[[f64; 3]], r: &mut [f64]) {
    for (dof, &v) in dof_volume.iter().enumerate() {
        if v != 0.0 {
            r[dof] += d.rate * v * (x[dof / 3][dof % 3] - d.anchor[dof / 3][dof % 3]);
        }
    }
}

/// sum_d V_d (x_d - y_d)^2 over the free dofs [m^5]; times the damping
/// rate it is the energy the damping dissipates over the step from y to x.
fn volume_weighted_motion(dof_volume: &[f64], x: &[[f64; 3]], y: &[[f64; 3]]) -> f64 {
    dof_volume
        .iter()
        .enumerate()
        .map(|(dof, &v)| v * (x[dof / 3][dof % 3] - y[dof / 3][dof % 3]).powi(2))
        .sum()
}

/// Per dof, the nodal volume of its node in the reference mesh [m^3],
/// $V_a = \int N_a\,dV$, and 0 on the `constrained` dofs.
fn dof_volumes(model: &Model, constrained: &[bool]) -> Vec<f64> {
    let mesh = &model.mesh;
    let mut v = vec![0.0; mesh.nodes.len()];
    for (e, el) in mesh.elements.iter().enumerate() {
        let x = mesh.element_coords(e, &mesh.nodes);
        for &xi in &hex8::QP_XI {
            let (_, det) = hex8::gradients(&x, xi);
            let n = hex8::shape(xi);
            for a in 0..8 {
                v[el[a]] += n[a] * det;
            }
        }
    }
    (0..3 * v.len())
        .map(|d| if constrained[d] { 0.0 } else { v[d / 3] })
        .collect()
}

/// The failure of a Newton solve that ran out of iterations: the residual
/// norm of the last assembled residual `r` and where its largest component sits.
fn not_converged(iterations: usize, r: &[f64], x: &[[f64; 3]], tolerance: f64) -> StepFailure {
    let worst = r
        .iter()
        .enumerate()
        .fold(
            (0, 0.0f64),
            |b, (d, v)| if v.abs() > b.1 { (d, v.abs()) } else { b },
        )
        .0;
    let node = worst / 3;
    StepFailure::NotConverged {
        iterations,
        residual: norm(r),
        tolerance,
        node,
        x: x[node][0],
        y: x[node][1],
        z: x[node][2],
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|a| a * a).sum::<f64>().sqrt()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
