//! Verification problems of the `lbm` crate.

use super::Problem;

pub fn problems() -> Vec<Problem> {
    Vec::new()
}
