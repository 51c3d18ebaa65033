//! Systole: soft robotic heart simulator.
//!
//! This crate is the application layer: the command line, case files,
//! output files and reports. The physics lives in the `lbm`, `fe` and
//! `coupling` crates.

pub mod bench;
pub mod case;
pub mod output;
pub mod plot;
pub mod progress;
pub mod report;
pub mod run;
pub mod units;
pub mod validate;

/// Version of the code, stored in every output file.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
