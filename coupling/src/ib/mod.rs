//! The immersed boundary: markers on the wall surface, the transfer
//! between markers and the grid, and direct forcing.
//!
//! - [`markers`]: Lagrangian markers refined from a triangulated surface;
//! - [`transfer`]: interpolation and spreading with a discrete delta;
//! - [`forcing`]: multi-direct forcing iterations.

pub mod forcing;
pub mod markers;
pub mod transfer;

pub use forcing::{DirectForcing, ForcingReport};
pub use markers::MarkerSet;
pub use transfer::Stencils;
