//! Immersed-boundary fluid-structure coupling of the `lbm` fluid and the
//! `fe` myocardium, the valve and aortic load, tracer particles, wall shear
//! stress and the haemodynamic metrics of a systole.
//!
//! - [`grid`]: the Cartesian grid description shared with `lbm`;
//! - [`delta`]: discrete delta kernels; [`ib`]: markers, transfer, forcing;
//! - [`surface`]: triangulated-surface geometry;
//! - [`valve`], [`aortic`]: the outlet: valve and aortic pressure;
//! - [`particles`]: tracers and the low-velocity fraction;
//! - [`wss`]: wall shear stress, TAWSS and OSI; [`wall_layer`]: the
//!   unresolved laminar boundary layer as a wall model for it;
//! - [`accel`]: Aitken and IQN-ILS acceleration of the interface iteration;
//! - [`fsi`]: the strongly coupled partitioned step over solver traits;
//! - [`problems`]: verification problems (`ib-poiseuille`, `moving-wall-mass`);
//! - [`metrics`]: ejection fraction, pressures, rotation, time series.

pub mod accel;
pub mod aortic;
pub mod delta;
pub mod error;
mod explicit_structure;
pub mod fsi;
pub mod grid;
pub mod ib;
pub mod metrics;
pub mod particles;
pub mod problems;
pub mod surface;
pub mod systole;
pub mod units;
pub mod valve;
pub mod wall_layer;
pub mod wss;

pub use error::CouplingError;
pub use grid::Grid;

/// Runs `f` on a rayon pool of `threads` threads (tests that a parallel
/// stage gives the same bits for any thread count).
#[cfg(test)]
pub(crate) fn on_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a rayon pool")
        .install(f)
}
