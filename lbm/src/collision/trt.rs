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
    /// $(\alpha, \beta)$ computed once for a rate $\omega^+$ that is the same
    /// in every cell ([`Trt::with_uniform_rate`]); `None` computes them per
    /// cell from the rate passed to `prepare`.
    uniform: Option<[f64; 2]>,
}

impl Default for Trt {
    fn default() -> Self {
        Trt {
            magic: 3.0 / 16.0,
            uniform: None,
        }
    }
}

impl Trt {
    /// $(\alpha, \beta)$ of the rate $\omega^+$, by the operations of `prepare`.
    fn pair_factors<N: Num>(magic: f64, omega: N) -> [N; 2] {
        let one = N::splat(1.0);
        let half = N::splat(0.5);
        // 1/omega- - 1/2 = Lambda / t with t = 1/omega+ - 1/2, so omega- = t / (Lambda + t/2)
        let t = one / omega - half;
        let omega_minus = t / (N::splat(magic) + half * t);
        let kp = one - omega;
        let km = one - omega_minus;
        [half * (kp + km), half * (kp - km)]
    }

    /// The operator for a sweep in which every cell relaxes at `omega`
    /// (no subgrid model): the two divisions of $(\alpha, \beta)$ are done
    /// once instead of per cell bundle. In f64 arithmetic the results are
    /// bitwise those of the per-cell form (the same IEEE operations).
    /// `prepare` then ignores the rate it is given, so this must not be used
    /// where the rate varies (WALE).
    pub fn with_uniform_rate(self, omega: f64) -> Trt {
        Trt {
            uniform: Some(Trt::pair_factors(self.magic, omega)),
            ..self
        }
    }
}

impl Relaxation for Trt {
    const NAME: &'static str = "trt";
    /// $(\alpha, \beta)$.
    type Cell<N: Num> = [N; 2];

    #[inline(always)]
    fn prepare<N: Num>(&self, _m: &CellMoments<N>, omega: N) -> [N; 2] {
        match self.uniform {
            Some([alpha, beta]) => [N::splat(alpha), N::splat(beta)],
            None => Trt::pair_factors(self.magic, omega),
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::CellMoments;

    #[test]
    fn uniform_rate_gives_the_per_cell_factors_bit_for_bit() {
        let m = CellMoments {
            rho: 1.0,
            u: [0.0; 3],
            a2: [0.0; 6],
        };
        for omega in [0.6, 1.0, 1.7, 1.99, 1.999_688, 1.999_999] {
            let per_cell = Trt::default().prepare(&m, omega);
            let uniform = Trt::default().with_uniform_rate(omega).prepare(&m, 0.123);
            assert_eq!(per_cell[0].to_bits(), uniform[0].to_bits(), "{omega}");
            assert_eq!(per_cell[1].to_bits(), uniform[1].to_bits(), "{omega}");
        }
    }
}
