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
    fn relax_pair<N: Num>(&self, keep: &N, _i: usize, fneq_i: N, fneq_opp: N) -> (N, N) {
        (*keep * fneq_i, *keep * fneq_opp)
    }
}
