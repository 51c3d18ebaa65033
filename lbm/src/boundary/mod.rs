//! Boundary conditions.
//!
//! - Walls (half-way bounce-back, moving-wall correction, momentum exchange)
//!   live in the sweep itself, [`crate::kernel`], as per-link checks on the
//!   flag field: they must see every link at streaming time.
//! - Periodicity is the default of the index arithmetic; a non-periodic
//!   axis must be closed by solid or open-boundary nodes on both faces.
//! - Open boundaries (velocity inlet, pressure outlet) are in [`open`].
//! - Curved walls of analytic obstacles: [`interpolated`] corrects the
//!   sweep's half-way values after each step (interpolated bounce-back).

pub mod interpolated;
pub mod open;

pub use open::{Face, OpenBoundary, OpenKind};
