//! Two-relaxation-time operator (Ginzburg, Verhaeghe and d'Humières 2008,
//! Commun. Comput. Phys. 3, 427).
//!
//! The symmetric part $f^{+}_i = (f_i + f_{\bar i})/2$ relaxes with
//! $\omega^+ = \omega$ (it sets the viscosity), the antisymmetric part
//! $f^{-}_i = (f_i - f_{\bar i})/2$ with $\omega^-$ from the magic parameter
//! $\Lambda = (1/\omega^+ - 1/2)(1/\omega^- - 1/2)$. $\Lambda = 3/16$ puts
//! half-way bounce-back walls exactly half-way for Poiseuille flow.
//!
//! Per pair, $\mathcal R_i = k^+ f^{neq,+}_i + k^- f^{neq,-}_i = \alpha f^{neq}_i + \beta f^{neq}_{\bar i}$
//! with $k^\pm = 1-\omega^\pm$, $\alpha = (k^+ + k^-)/2$, $\beta = (k^+ - k^-)/2$; the rest
//! direction, its own opposite, gets $(\alpha + \beta) f^{neq}_0 = k^+ f^{neq}_0$.

use super::{CellMoments, Relaxation};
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
    /// $(\alpha, \beta)$.
    type Cell<N: Num> = [N; 2];

    #[inline(always)]
    fn prepare<N: Num>(&self, _m: &CellMoments<N>, omega: N) -> [N; 2] {
        let one = N::splat(1.0);
        let half = N::splat(0.5);
        // 1/omega- - 1/2 = Lambda / t with t = 1/omega+ - 1/2, so omega- = t / (Lambda + t/2)
        let t = one / omega - half;
        let omega_minus = t / (N::splat(self.magic) + half * t);
        let kp = one - omega;
        let km = one - omega_minus;
        [half * (kp + km), half * (kp - km)]
    }

    #[inline(always)]
    fn relax_pair<N: Num>(&self, ab: &[N; 2], _i: usize, fneq: (N, N), b: (N, N)) -> (N, N) {
        let [alpha, beta] = *ab;
        (
            alpha.mul_add(fneq.0, beta.mul_add(fneq.1, b.0)),
            alpha.mul_add(fneq.1, beta.mul_add(fneq.0, b.1)),
        )
    }
}
