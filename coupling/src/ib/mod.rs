//! The immersed boundary: markers on the wall surface, the transfer
//! between markers and the grid, and direct forcing.
//!
//! - [`markers`]: Lagrangian markers refined from a triangulated surface;
//! - [`transfer`]: interpolation and spreading with a discrete delta;
//! - [`forcing`]: multi-direct forcing iterations;
//! - [`wall`]: the forcing stage of one wall in an `lbm` fluid.

pub mod forcing;
pub mod markers;
pub mod transfer;
pub mod wall;

pub use forcing::{DirectForcing, ForcingReport};
pub use markers::MarkerSet;
pub use transfer::Stencils;
pub use wall::ImmersedWall;
