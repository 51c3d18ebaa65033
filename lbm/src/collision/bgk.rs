//! Single-relaxation-time BGK (Bhatnagar, Gross and Krook 1954; Qian,
//! d'Humières and Lallemand 1992): $\mathcal R(f^{neq}) = (1-\omega) f^{neq}$.

use super::{CellMoments, Relaxation};
use crate::real::Num;

#[derive(Debug, Clone, Copy, Default)]
pub struct Bgk;

impl Relaxation for Bgk {
    const NAME: &'static str = "bgk";
    /// $1 - \omega$.
    type Cell<N: Num> = N;

    #[inline(always)]
    fn prepare<N: Num>(&self, _m: &CellMoments<N>, omega: N) -> N {
        N::splat(1.0) - omega
    }

    #[inline(always)]
    fn relax_pair<N: Num>(&self, keep: &N, _i: usize, fneq: (N, N), b: (N, N)) -> (N, N) {
        (keep.mul_add(fneq.0, b.0), keep.mul_add(fneq.1, b.1))
    }
}
