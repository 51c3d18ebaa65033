//! The structure side of the interface iteration over the explicit FE
//! solver, shared by every coupled problem: advance under the traction,
//! return the interface velocities $(\mathbf x_1 - \mathbf x_0)/\Delta t$
//! [m/s] of the step.

use crate::error::{CouplingError, structure_error};
use crate::fsi::StructureSolver;
use fe::solver::explicit::{ExplicitCheckpoint, ExplicitDynamics};
use std::time::Instant;

/// Explicit FE over one coupling step under the interface traction.
pub(crate) struct ExplicitStructure<'a> {
    pub structure: &'a mut ExplicitDynamics,
    pub checkpoint: &'a mut ExplicitCheckpoint,
    /// Interface positions at the start of the step [m].
    pub x_start: &'a [[f64; 3]],
    /// Time spent saving and restoring the checkpoint [s].
    pub checkpoint_s: f64,
}

/// `f()`, with its wall time added to `seconds`.
pub(crate) fn timed<R>(seconds: &mut f64, f: impl FnOnce() -> R) -> R {
    let t = Instant::now();
    let r = f();
    *seconds += t.elapsed().as_secs_f64();
    r
}

/// Positions $\mathbf x_0 + \Delta t\,\mathbf v$ [m] of the interface nodes.
pub(crate) fn advanced_positions(
    out: &mut [[f64; 3]],
    x_start: &[[f64; 3]],
    velocity_m_s: &[[f64; 3]],
    dt_s: f64,
) {
    for ((m, x), v) in out.iter_mut().zip(x_start).zip(velocity_m_s) {
        *m = [0, 1, 2].map(|a| x[a] + dt_s * v[a]);
    }
}

impl StructureSolver for ExplicitStructure<'_> {
    fn interface_nodes(&self) -> usize {
        self.x_start.len()
    }

    fn save(&mut self) {
        timed(&mut self.checkpoint_s, || {
            self.structure.save_checkpoint(self.checkpoint)
        });
    }

    fn restore(&mut self) {
        timed(&mut self.checkpoint_s, || {
            self.structure
                .restore_checkpoint(self.checkpoint)
                .expect("a checkpoint of this model")
        });
    }

    fn advance(
        &mut self,
        dt_s: f64,
        traction_pa: &[[f64; 3]],
        wall_velocity_m_s: &mut [[f64; 3]],
    ) -> Result<(), CouplingError> {
        let s = self
            .structure
            .advance(dt_s, traction_pa)
            .map_err(structure_error)?;
        for ((w, x1), x0) in wall_velocity_m_s
            .iter_mut()
            .zip(s.positions)
            .zip(self.x_start)
        {
            *w = [0, 1, 2].map(|a| (x1[a] - x0[a]) / dt_s);
        }
        Ok(())
    }
}
