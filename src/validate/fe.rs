//! Verification problems of the `fe` crate.

use super::Problem;

pub fn problems() -> Vec<Problem> {
    Vec::new()
}
