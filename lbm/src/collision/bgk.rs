//! Single-relaxation-time BGK (Bhatnagar, Gross and Krook 1954; Qian,
//! d'Humières and Lallemand 1992): $\mathcal R(f^{neq}) = (1-\omega) f^{neq}$.

use super::Relaxation;
use crate::lattice::Q;
use crate::real::Num;

#[derive(Debug, Clone, Copy, Default)]
pub struct Bgk;

impl Relaxation for Bgk {
    const NAME: &'static str = "bgk";
    #[inline(always)]
    fn relax<N: Num>(&self, fneq: &mut [N; Q], _rho: N, _u: [N; 3], omega: N) {
        let k = N::splat(1.0) - omega;
        for v in fneq.iter_mut() {
            *v = k * *v;
        }
    }
}
