//! Two-relaxation-time operator (Ginzburg, Verhaeghe and d'Humières 2008,
//! Commun. Comput. Phys. 3, 427).
//!
//! The symmetric part $f^{+}_i = (f_i + f_{\bar i})/2$ relaxes with
//! $\omega^+ = \omega$ (it sets the viscosity), the antisymmetric part
//! $f^{-}_i = (f_i - f_{\bar i})/2$ with $\omega^-$ from the magic parameter
//! $\Lambda = (1/\omega^+ - 1/2)(1/\omega^- - 1/2)$. $\Lambda = 3/16$ puts
//! half-way bounce-back walls exactly half-way for Poiseuille flow.

use super::{Relaxation, opposite};
use crate::lattice::Q;
use crate::real::Num;

#[derive(Debug, Clone, Copy)]
pub struct Trt {
    /// Magic parameter $\Lambda$ (dimensionless).
    pub magic: f64,
}

impl Default for Trt {
    fn default() -> Self {
        Trt { magic: 3.0 / 16.0 }
    }
}

impl Relaxation for Trt {
    const NAME: &'static str = "trt";
    #[inline(always)]
    fn relax<N: Num>(&self, fneq: &mut [N; Q], _rho: N, _u: [N; 3], omega: N) {
        let one = N::splat(1.0);
        let half = N::splat(0.5);
        // 1/omega- = Lambda / (1/omega+ - 1/2) + 1/2
        let omega_minus = one / (N::splat(self.magic) / (one / omega - half) + half);
        let kp = one - omega;
        let km = one - omega_minus;
        let orig = *fneq;
        for i in 0..Q {
            let o = opposite(&orig, i);
            let plus = half * (orig[i] + o);
            let minus = half * (orig[i] - o);
            fneq[i] = kp * plus + km * minus;
        }
    }
}
