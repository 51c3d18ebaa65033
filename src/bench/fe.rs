//! Benchmarks of the `fe` crate.

use super::Bench;

pub fn benches() -> Vec<Bench> {
    Vec::new()
}
