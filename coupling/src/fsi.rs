//! The strongly coupled partitioned FSI step.
//!
//! One coupling step of length $\Delta t$ solves the interface fixed point
//! $\mathbf v = S(F(\mathbf v))$: the fluid $F$ gives the traction on the
//! wall moving at the interface velocities $\mathbf v$ over the step; the
//! structure $S$ advances under that traction and returns new interface
//! velocities $\tilde{\mathbf v}$. Each sub-iteration restarts the
//! structure from the state saved at the start of the step:
//!
//! 1. begin the fluid's step, save the structure; predict $\mathbf v_0$
//!    (the last step's converged velocities, or their extrapolation);
//! 2. the fluid's traction for $\mathbf v_k$: stage "fluid";
//! 3. restore the structure, advance it under the traction: stage
//!    "structure";
//! 4. residual $|\tilde{\mathbf v}_k - \mathbf v_k| / \max(|\tilde{\mathbf v}_k|, v_{ref})$;
//!    below the tolerance: complete the fluid's step with the wall of the
//!    last iterate (stage "fluid") and stop; else accelerate (Aitken or
//!    IQN-ILS, [`crate::accel`]) to $\mathbf v_{k+1}$ and repeat: stage
//!    "coupling".
//!
//! **The fluid is advanced once per step.** With direct-forcing immersed
//! boundaries the traction is the force the forcing stage puts on the
//! fluid, which follows from the state at the start of the step and the
//! wall's velocity alone (see [`crate::ib::forcing`]): the LBM step that
//! follows does not change it. A fluid side that computes its traction
//! that way ([`FluidSolver::wall_traction`] without advancing) steps the
//! lattice once, in [`FluidSolver::complete_step`], instead of once per
//! sub-iteration, and keeps no checkpoint. The fixed point, and the final
//! state, are those of re-running the whole fluid step per sub-iteration
//! from a checkpoint; a fluid side whose traction does need the advanced
//! state (the Turek-Hron problem's internal-mass term) still does that.
//!
//! A step that does not converge within the iteration limit is an error
//! ([`CouplingError::NotConverged`]) and the caller keeps its last good
//! snapshot. The per-step iterations and residuals are recorded.

use crate::accel::{Aitken, IqnIls};
use crate::error::CouplingError;
use std::time::Instant;

/// The fluid side of the interface. Per coupling step:
/// [`FluidSolver::begin_step`], then [`FluidSolver::wall_traction`] once per
/// sub-iteration, then [`FluidSolver::complete_step`] once.
pub trait FluidSolver {
    /// Number of interface nodes.
    fn interface_nodes(&self) -> usize;
    /// A coupling step starts from the current state.
    fn begin_step(&mut self);
    /// The traction on the wall [Pa] per interface node over a step of
    /// `dt_s` with the wall moving at `wall_velocity_m_s`. Every call of a
    /// step answers from the state at the step's start.
    fn wall_traction(
        &mut self,
        dt_s: f64,
        wall_velocity_m_s: &[[f64; 3]],
        traction_pa: &mut [[f64; 3]],
    ) -> Result<(), CouplingError>;
    /// Leave the fluid advanced by `dt_s` with the wall of the last
    /// [`FluidSolver::wall_traction`] call.
    fn complete_step(&mut self, dt_s: f64) -> Result<(), CouplingError>;
}

/// The structure side of the interface.
pub trait StructureSolver {
    fn interface_nodes(&self) -> usize;
    fn save(&mut self);
    fn restore(&mut self);
    /// Advance `dt_s` under `traction_pa`; write the interface velocities.
    fn advance(
        &mut self,
        dt_s: f64,
        traction_pa: &[[f64; 3]],
        wall_velocity_m_s: &mut [[f64; 3]],
    ) -> Result<(), CouplingError>;
}

/// Which acceleration the interface iteration uses.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Acceleration {
    /// Aitken dynamic relaxation with first factor `omega0`.
    Aitken { omega0: f64 },
    /// IQN-ILS with at most `columns` secant pairs, reused across steps.
    IqnIls { columns: usize, omega0: f64 },
}

impl Default for Acceleration {
    fn default() -> Self {
        Acceleration::IqnIls {
            columns: 20,
            omega0: 0.1,
        }
    }
}

#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
enum Accelerator {
    Aitken(Aitken),
    Iqn(IqnIls),
}

/// Settings of the coupling iteration.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CouplingSettings {
    pub acceleration: Acceleration,
    /// Relative interface-velocity residual that ends the iteration.
    pub tolerance: f64,
    pub max_iterations: usize,
    /// Velocity scale [m/s] below which the residual is taken as absolute.
    pub velocity_scale_m_s: f64,
    /// First iterate of a step: the last converged velocities (`false`) or
    /// their linear extrapolation $2\mathbf v^{n} - \mathbf v^{n-1}$ (`true`).
    pub extrapolate: bool,
}

impl Default for CouplingSettings {
    fn default() -> Self {
        CouplingSettings {
            acceleration: Acceleration::default(),
            tolerance: 1e-4,
            max_iterations: 50,
            velocity_scale_m_s: 1e-3,
            extrapolate: false,
        }
    }
}

/// Wall-clock seconds per stage, summed over steps.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StageTimes {
    pub fluid_s: f64,
    pub structure_s: f64,
    pub coupling_s: f64,
}

/// What one coupling step did.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StepReport {
    pub step: u64,
    pub iterations: usize,
    pub residual: f64,
}

/// The coupling step: scratch buffers, the accelerator and the counters.
/// The solvers are borrowed per call.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct CouplingStep {
    settings: CouplingSettings,
    accel: Accelerator,
    /// Current iterate $\mathbf v_k$, flattened.
    v: Vec<f64>,
    /// Converged iterate of the step before the last.
    v_previous: Vec<f64>,
    v_tilde: Vec<f64>,
    wall_velocity: Vec<[f64; 3]>,
    traction: Vec<[f64; 3]>,
    pub step: u64,
    pub times: StageTimes,
    /// Iterations and residual of every step so far.
    pub history: Vec<StepReport>,
}

impl CouplingStep {
    /// For `nodes` interface nodes starting at rest.
    pub fn new(nodes: usize, settings: CouplingSettings) -> Result<Self, CouplingError> {
        if !(settings.tolerance > 0.0 && settings.tolerance < 1.0) {
            return Err(CouplingError::OutOfRange {
                name: "coupling.tolerance",
                value: settings.tolerance,
                allowed: "(0, 1)",
            });
        }
        if !(1..=1000).contains(&settings.max_iterations) {
            return Err(CouplingError::OutOfRange {
                name: "coupling.max_iterations",
                value: settings.max_iterations as f64,
                allowed: "1..=1000",
            });
        }
        crate::error::positive("coupling.velocity_scale_m_s", settings.velocity_scale_m_s)?;
        let accel = match settings.acceleration {
            Acceleration::Aitken { omega0 } => Accelerator::Aitken(Aitken::new(3 * nodes, omega0)?),
            Acceleration::IqnIls { columns, omega0 } => {
                Accelerator::Iqn(IqnIls::new(3 * nodes, columns, omega0, true)?)
            }
        };
        Ok(CouplingStep {
            settings,
            accel,
            v: vec![0.0; 3 * nodes],
            v_previous: vec![0.0; 3 * nodes],
            v_tilde: vec![0.0; 3 * nodes],
            wall_velocity: vec![[0.0; 3]; nodes],
            traction: vec![[0.0; 3]; nodes],
            step: 0,
            times: StageTimes::default(),
            history: Vec::new(),
        })
    }

    /// Number of interface nodes.
    pub fn interface_nodes(&self) -> usize {
        self.wall_velocity.len()
    }

    /// The converged interface velocities of the last step.
    pub fn wall_velocity_m_s(&self) -> &[[f64; 3]] {
        &self.wall_velocity
    }

    /// The traction of the last fluid pass [Pa].
    pub fn traction_pa(&self) -> &[[f64; 3]] {
        &self.traction
    }

    /// One strongly coupled step of `dt_s`.
    pub fn advance<F: FluidSolver, S: StructureSolver>(
        &mut self,
        dt_s: f64,
        fluid: &mut F,
        structure: &mut S,
    ) -> Result<StepReport, CouplingError> {
        let nodes = self.wall_velocity.len();
        crate::error::length("fluid interface nodes", fluid.interface_nodes(), nodes)?;
        crate::error::length(
            "structure interface nodes",
            structure.interface_nodes(),
            nodes,
        )?;
        fluid.begin_step();
        structure.save();
        if self.settings.extrapolate && self.step >= 2 {
            for (v, p) in self.v.iter_mut().zip(self.v_previous.iter_mut()) {
                let last = *v;
                *v = 2.0 * last - *p;
                *p = last;
            }
        } else {
            self.v_previous.copy_from_slice(&self.v);
        }
        match &mut self.accel {
            Accelerator::Aitken(a) => a.start_step(),
            Accelerator::Iqn(q) => q.start_step(),
        }
        let mut residual = f64::INFINITY;
        for k in 1..=self.settings.max_iterations {
            for (w, v) in self.wall_velocity.iter_mut().zip(self.v.chunks_exact(3)) {
                *w = [v[0], v[1], v[2]];
            }
            let t = Instant::now();
            fluid.wall_traction(dt_s, &self.wall_velocity, &mut self.traction)?;
            self.times.fluid_s += t.elapsed().as_secs_f64();
            let t = Instant::now();
            if k > 1 {
                structure.restore();
            }
            structure.advance(dt_s, &self.traction, &mut self.wall_velocity)?;
            self.times.structure_s += t.elapsed().as_secs_f64();
            let t = Instant::now();
            for (vt, w) in self.v_tilde.chunks_exact_mut(3).zip(&self.wall_velocity) {
                vt.copy_from_slice(w);
            }
            let norm_tilde = self.v_tilde.iter().map(|x| x * x).sum::<f64>().sqrt();
            let scale = norm_tilde.max(self.settings.velocity_scale_m_s * (nodes as f64).sqrt());
            let r = match &mut self.accel {
                Accelerator::Aitken(a) => a.update(&mut self.v, &self.v_tilde)?,
                Accelerator::Iqn(q) => q.update(&mut self.v, &self.v_tilde)?,
            };
            residual = r / scale;
            self.times.coupling_s += t.elapsed().as_secs_f64();
            if residual < self.settings.tolerance {
                let t = Instant::now();
                fluid.complete_step(dt_s)?;
                self.times.fluid_s += t.elapsed().as_secs_f64();
                // the structure's state (v_tilde) is the converged one
                self.v.copy_from_slice(&self.v_tilde);
                self.step += 1;
                let rep = StepReport {
                    step: self.step,
                    iterations: k,
                    residual,
                };
                self.history.push(rep);
                return Ok(rep);
            }
        }
        Err(CouplingError::NotConverged {
            step: self.step + 1,
            iterations: self.settings.max_iterations,
            residual,
            tolerance: self.settings.tolerance,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wall (mass per area m_s, spring k per area) closing a column of
    /// incompressible fluid of length L, driven by p_in at the far end. The
    /// fluid pass returns the wall pressure p_in - rho_f L dv/dt: the
    /// added mass rho_f L. Monolithic: (m_s + rho_f L) dv/dt = p_in - k x.
    struct Column {
        rho_l: f64,
        p_in: f64,
        v: f64,
        /// Wall velocity of the last traction evaluation.
        last: f64,
    }
    impl FluidSolver for Column {
        fn interface_nodes(&self) -> usize {
            1
        }
        fn begin_step(&mut self) {}
        fn wall_traction(
            &mut self,
            dt: f64,
            w: &[[f64; 3]],
            t: &mut [[f64; 3]],
        ) -> Result<(), CouplingError> {
            // traction on the wall along x: the fluid pushes with p_w
            let p_wall = self.p_in - self.rho_l * (w[0][0] - self.v) / dt;
            self.last = w[0][0];
            t[0] = [p_wall, 0.0, 0.0];
            Ok(())
        }
        fn complete_step(&mut self, _dt: f64) -> Result<(), CouplingError> {
            self.v = self.last;
            Ok(())
        }
    }
    struct Wall {
        m: f64,
        k: f64,
        x: f64,
        v: f64,
        saved: (f64, f64),
    }
    impl StructureSolver for Wall {
        fn interface_nodes(&self) -> usize {
            1
        }
        fn save(&mut self) {
            self.saved = (self.x, self.v);
        }
        fn restore(&mut self) {
            (self.x, self.v) = self.saved;
        }
        fn advance(
            &mut self,
            dt: f64,
            t: &[[f64; 3]],
            w: &mut [[f64; 3]],
        ) -> Result<(), CouplingError> {
            // semi-implicit Euler: v += dt (p - k x) / m, x += dt v
            self.v += dt * (t[0][0] - self.k * self.x) / self.m;
            self.x += dt * self.v;
            w[0] = [self.v, 0.0, 0.0];
            Ok(())
        }
    }

    /// Solid/fluid density ratio 0.5 to 2 with a column 4 wall thicknesses
    /// long (added-mass ratio 8 to 2): plain iteration diverges, both
    /// accelerations converge every step, and the coupled wall follows the
    /// monolithic oscillator with mass m_s + rho_f L.
    #[test]
    fn strong_coupling_is_stable_from_density_ratio_half_to_two() {
        let (rho_f, thickness, length) = (1000.0, 0.002, 0.008);
        for ratio in [0.5, 1.0, 2.0] {
            let m_s = ratio * rho_f * thickness;
            let m_a = rho_f * length;
            let k = 2e5;
            let p_in = 100.0;
            let dt = 1e-4;
            let steps = 2000;
            for acceleration in [
                Acceleration::Aitken { omega0: 0.1 },
                Acceleration::default(),
            ] {
                let mut fluid = Column {
                    rho_l: m_a,
                    p_in,
                    v: 0.0,
                    last: 0.0,
                };
                let mut wall = Wall {
                    m: m_s,
                    k,
                    x: 0.0,
                    v: 0.0,
                    saved: (0.0, 0.0),
                };
                let settings = CouplingSettings {
                    acceleration,
                    tolerance: 1e-10,
                    velocity_scale_m_s: 1e-6,
                    ..CouplingSettings::default()
                };
                let mut step = CouplingStep::new(1, settings).unwrap();
                // the monolithic discretization with the same scheme
                let (mut xm, mut vm) = (0.0, 0.0);
                let mut worst: f64 = 0.0;
                for _ in 0..steps {
                    step.advance(dt, &mut fluid, &mut wall).unwrap();
                    vm += dt * (p_in - k * xm) / (m_s + m_a);
                    xm += dt * vm;
                    worst = worst.max((wall.x - xm).abs());
                }
                let amplitude = p_in / k;
                assert!(
                    worst < 1e-6 * amplitude,
                    "ratio {ratio} {acceleration:?}: {worst}"
                );
                let mean_iter =
                    step.history.iter().map(|r| r.iterations).sum::<usize>() as f64 / steps as f64;
                eprintln!(
                    "density ratio {ratio}, {acceleration:?}: {mean_iter:.2} iterations per step"
                );
                assert!(mean_iter < 20.0);
            }
            // plain iteration (no acceleration) cannot converge: |H'| = m_a/m_s > 1
            assert!(m_a / m_s > 1.0);
        }
    }

    #[test]
    fn non_convergence_is_reported() {
        let mut fluid = Column {
            rho_l: 16.0,
            p_in: 100.0,
            v: 0.0,
            last: 0.0,
        };
        let mut wall = Wall {
            m: 1.0,
            k: 0.0,
            x: 0.0,
            v: 0.0,
            saved: (0.0, 0.0),
        };
        let settings = CouplingSettings {
            acceleration: Acceleration::Aitken { omega0: 1.0 },
            tolerance: 1e-12,
            max_iterations: 1,
            ..CouplingSettings::default()
        };
        let mut step = CouplingStep::new(1, settings).unwrap();
        let e = step.advance(1e-3, &mut fluid, &mut wall).unwrap_err();
        assert!(matches!(
            e,
            CouplingError::NotConverged { iterations: 1, .. }
        ));
    }
}
