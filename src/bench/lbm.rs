//! Benchmarks of the `lbm` crate.

use super::Bench;

pub fn benches() -> Vec<Bench> {
    Vec::new()
}
