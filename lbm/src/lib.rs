//! Lattice Boltzmann LES fluid solver (D3Q19, WALE subgrid model) on a
//! uniform Cartesian grid. Knows nothing of solids: immersed-boundary forcing
//! arrives as a per-cell body-force field.
//!
//! - [`lattice`]: the velocity set; [`real`]: storage precision and arithmetic; [`lanes`]: SIMD bundles of cells;
//! - [`collision`]: BGK, TRT, recursive regularized, behind one kernel;
//! - [`wale`]: the subgrid model; [`kernel`]: the AA-pattern sweep;
//! - [`sparse`]: the same sweep on a list of fluid cells (for comparison);
//! - [`boundary`], [`geometry`]: walls, open boundaries, obstacles;
//! - [`units`]: SI to lattice, and the checks that refuse a bad case;
//! - [`fluid`]: the state and its step; [`problems`]: verification problems.

// Index loops over lattice directions and tensor components mirror the
// formulas in the docs; iterator chains over several arrays would hide them.
#![allow(clippy::needless_range_loop)]
// `!(x > 0.0)` is deliberate where it must also reject NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod bench;
pub mod boundary;
pub mod collision;
pub mod error;
pub mod fluid;
pub mod geometry;
pub mod kernel;
pub mod lanes;
pub mod lattice;
pub mod memory;
pub mod problems;
pub mod real;
pub mod sparse;
pub mod units;
pub mod wale;

pub use collision::Operator;
pub use error::{Fault, InputError, LbmError};
pub use fluid::{Fluid, FluidCheckpoint, FluidConfig};
pub use real::Arithmetic;
pub use sparse::SparseFluid;
pub use units::{LatticeUnits, PhysicalFluid, TimeStep};
