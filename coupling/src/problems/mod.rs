//! Verification problems of the coupling, run by `systole validate` and,
//! at CI size, by the tests.
//!
//! - [`ib_poiseuille`]: wall shear stress of an immersed pipe wall;
//! - [`moving_wall_mass`]: volume ejected by a prescribed contracting wall;
//! - [`turek_hron`]: the Turek-Hron FSI benchmark (elastic flag behind a
//!   cylinder, two-way coupled).

pub mod ib_poiseuille;
pub mod moving_wall_mass;
pub mod turek_hron;
