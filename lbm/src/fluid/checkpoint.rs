//! Checkpoints of the fluid state, and solid/fluid changes between steps.
//!
//! A coupling that advances the fluid several times from the same state
//! (one pass per interface sub-iteration, when the traction needs the
//! advanced fluid) saves the state at the start of the step and returns to
//! it before each pass; a restart file stores it (it is serde-serializable).
//! [`FluidCheckpoint`] holds everything a step reads and writes: the
//! populations, the WALE velocity history, the step counter (the AA
//! pattern's parity), the momentum-exchange forces and the open-boundary
//! values. It also holds the cell kinds, so that a geometry change made
//! after the save (a valve closing) is undone by the restore.
//!
//! [`Fluid::set_cells_solid`] turns cells solid or fluid at run time (a
//! valve). It is only allowed between an odd and an even step, where the
//! AA pattern stores every population in its own cell; a cell that becomes
//! fluid starts at rest at equilibrium with the mean density of its fluid
//! neighbours, so no mass pulse enters.

use super::Fluid;
use crate::boundary::OpenKind;
use crate::collision;
use crate::error::InputError;
use crate::kernel::{ObstacleMomentum, kind};
use crate::lattice::{C, Q};
use crate::memory::Field;
use crate::real::Storage;

/// A saved fluid state; reuse one for many saves (no allocation after the first).
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
#[serde(bound = "T: Storage")]
pub struct FluidCheckpoint<T: Storage> {
    pops: Field<T>,
    velocity: [Field<T>; 2],
    current_velocity: usize,
    time_step: u64,
    obstacle_force: ObstacleMomentum,
    link_momentum: ObstacleMomentum,
    open: Vec<OpenKind>,
    kind: Vec<u8>,
    obstacle: Vec<u8>,
    ready: bool,
    cells: usize,
}

impl<T: Storage> Fluid<T> {
    /// Which axes wrap around.
    pub fn periodic(&self) -> [bool; 3] {
        self.periodic
    }

    /// Copy the state into `into`, reusing its buffers.
    pub fn save_checkpoint(&self, into: &mut FluidCheckpoint<T>) {
        into.pops.copy_from_parallel(&self.pops);
        into.velocity[0].copy_from_parallel(&self.velocity[0]);
        into.velocity[1].copy_from_parallel(&self.velocity[1]);
        into.current_velocity = self.current_velocity;
        into.time_step = self.time_step;
        into.obstacle_force = self.obstacle_force;
        into.link_momentum = self.link_momentum;
        into.open.clear();
        into.open.extend(self.open.iter().map(|b| b.kind.clone()));
        into.kind.clone_from(&self.kind);
        into.obstacle.clone_from(&self.obstacle);
        into.ready = self.ready;
        into.cells = self.n;
    }

    /// A new checkpoint of the current state.
    pub fn checkpoint(&self) -> FluidCheckpoint<T> {
        let mut c = FluidCheckpoint::default();
        self.save_checkpoint(&mut c);
        c
    }

    /// Return to a checkpoint of this fluid. A checkpoint of another grid
    /// (other cell or open-boundary count) is refused.
    pub fn restore_checkpoint(&mut self, from: &FluidCheckpoint<T>) -> Result<(), InputError> {
        if from.cells != self.n || from.open.len() != self.open.len() {
            return Err(InputError::Geometry {
                what: format!(
                    "checkpoint of {} cells and {} open boundaries restored into a fluid of {} \
                     cells and {} open boundaries",
                    from.cells,
                    from.open.len(),
                    self.n,
                    self.open.len()
                ),
            });
        }
        self.pops.copy_from_parallel(&from.pops);
        self.velocity[0].copy_from_parallel(&from.velocity[0]);
        self.velocity[1].copy_from_parallel(&from.velocity[1]);
        self.current_velocity = from.current_velocity;
        self.time_step = from.time_step;
        self.obstacle_force = from.obstacle_force;
        self.link_momentum = from.link_momentum;
        for (b, k) in self.open.iter_mut().zip(&from.open) {
            b.kind.clone_from(k);
        }
        if self.kind != from.kind || self.obstacle != from.obstacle {
            self.kind.copy_from_slice(&from.kind);
            self.obstacle.copy_from_slice(&from.obstacle);
            self.geometry_changed();
        } else {
            self.ready = from.ready;
        }
        Ok(())
    }

    /// Make `cells` solid (part of obstacle `id`) or fluid between steps.
    /// Refused after an odd number of steps (see the module doc), for a
    /// cell index outside the grid, and for an unknown obstacle id.
    pub fn set_cells_solid(
        &mut self,
        cells: &[usize],
        solid: bool,
        id: usize,
    ) -> Result<(), InputError> {
        if !self.time_step.is_multiple_of(2) {
            return Err(InputError::OutOfRange {
                name: "time step parity for a solid/fluid change",
                value: self.time_step as f64,
                allowed: "an even step count (the AA pattern's natural layout)".into(),
            });
        }
        if id >= self.obstacles {
            return Err(InputError::OutOfRange {
                name: "obstacle id",
                value: id as f64,
                allowed: format!("0 ..= {}", self.obstacles - 1),
            });
        }
        if let Some(&c) = cells.iter().find(|&&c| c >= self.n) {
            return Err(InputError::OutOfRange {
                name: "cell index",
                value: c as f64,
                allowed: format!("0 ..= {}", self.n - 1),
            });
        }
        let n = self.n;
        if solid {
            for &c in cells {
                self.kind[c] = kind::SOLID;
                self.obstacle[c] = id as u8;
            }
            self.geometry_changed();
            return Ok(());
        }
        // densities first, from the neighbours that are fluid now
        let mut rho = Vec::with_capacity(cells.len());
        for &c in cells {
            let p = self.cell_ijk(c);
            let (mut sum, mut count) = (0.0, 0usize);
            for ci in C.iter().skip(1) {
                let q = [0, 1, 2].map(|a| {
                    (p[a] as isize + ci[a] as isize).rem_euclid(self.dims[a] as isize) as usize
                });
                let m = self.cell_index(q);
                if self.kind[m] != kind::SOLID && !cells.contains(&m) {
                    sum += self.density_velocity_lattice(m).0;
                    count += 1;
                }
            }
            rho.push(if count > 0 { sum / count as f64 } else { 1.0 });
        }
        let les = !self.velocity[0].is_empty();
        for (&c, &r) in cells.iter().zip(&rho) {
            let mut feq = [0.0; Q];
            collision::equilibrium(r, [0.0; 3], &mut feq);
            for (i, f) in feq.iter().enumerate() {
                self.pops[i * n + c] = T::from_f64(*f);
            }
            if les {
                for a in 0..3 {
                    self.velocity[0][a * n + c] = T::from_f64(0.0);
                    self.velocity[1][a * n + c] = T::from_f64(0.0);
                }
            }
            self.kind[c] = kind::BULK;
            self.obstacle[c] = 0;
        }
        self.geometry_changed();
        Ok(())
    }
}
