//! Recursive regularized BGK (Malaspinas 2015, arXiv:1505.06900; Coreixas,
//! Wissocq, Puigt, Boussuge and Sagaut 2017, Phys. Rev. E 96, 033306).
//!
//! Before relaxation the non-equilibrium part is replaced by its projection
//! on the Hermite polynomials the D3Q19 lattice supports:
//!
//! $$\mathcal R(f^{neq})_i = w_i\Big[\frac{(1-\omega)}{2c_s^4}\,\mathcal H^{(2)}_i : a^{(2)}_{neq}
//!   + \sum_{k=1}^{6} \frac{\Psi_{k,i}}{\langle\Psi_k,\Psi_k\rangle}\big((1-\omega)A^{neq}_k + A^{eq}_k\big)\Big]$$
//!
//! with $a^{(2)}_{neq} = \sum_i \mathbf c_i\mathbf c_i f^{neq}_i$, the third-order
//! non-equilibrium coefficients rebuilt recursively from it,
//! $a^{(3)}_{neq,\alpha\beta\gamma} = u_\alpha a^{(2)}_{neq,\beta\gamma} + u_\beta a^{(2)}_{neq,\alpha\gamma} + u_\gamma a^{(2)}_{neq,\alpha\beta}$,
//! the third-order equilibrium $a^{(3)}_{eq,\alpha\beta\gamma} = \rho u_\alpha u_\beta u_\gamma$, and the six
//! D3Q19-supported third-order combinations $\Psi_k = \mathcal H_{p} \pm \mathcal H_{q}$ over the pairs
//! $(xxy, yzz)$, $(xzz, xyy)$, $(yyz, xxz)$; $A_k = a_p \pm a_q$. The norms
//! $\langle\Psi_k,\Psi_k\rangle = \sum_i w_i \Psi_{k,i}^2$ are computed from the velocity table.
//! Filtering out the non-hydrodynamic (ghost) content is what keeps the
//! operator stable as $\tau \to 1/2$.

use super::Relaxation;
use crate::lattice::{CF, CS2, Q, W};
use crate::real::Num;

/// Index triples of the supported third-order pairs: (p, q), each as (a, b, c).
const PAIRS: [([usize; 3], [usize; 3]); 3] = [
    ([0, 0, 1], [1, 2, 2]), // xxy, yzz
    ([0, 2, 2], [0, 1, 1]), // xzz, xyy
    ([1, 1, 2], [0, 0, 2]), // yyz, xxz
];

/// Third-order Hermite polynomial $\mathcal H_{abc}(\mathbf c_i)$ for a
/// triple with exactly two equal indices (the only kind used here).
#[inline(always)]
const fn hermite3(i: usize, t: [usize; 3]) -> f64 {
    let c = CF[i];
    let mut h = c[t[0]] * c[t[1]] * c[t[2]];
    // subtract cs^2 (c_a d_bc + c_b d_ac + c_c d_ab)
    if t[1] == t[2] {
        h -= CS2 * c[t[0]];
    }
    if t[0] == t[2] {
        h -= CS2 * c[t[1]];
    }
    if t[0] == t[1] {
        h -= CS2 * c[t[2]];
    }
    h
}

/// $\Psi_{k,i}$ for k in 0..6: (pair, sign) = (k / 2, +/-).
#[inline(always)]
const fn psi(k: usize, i: usize) -> f64 {
    let (p, q) = PAIRS[k / 2];
    if k.is_multiple_of(2) {
        hermite3(i, p) + hermite3(i, q)
    } else {
        hermite3(i, p) - hermite3(i, q)
    }
}

const fn psi_norms() -> [f64; 6] {
    let mut n = [0.0; 6];
    let mut k = 0;
    while k < 6 {
        let mut i = 0;
        while i < Q {
            n[k] += W[i] * psi(k, i) * psi(k, i);
            i += 1;
        }
        k += 1;
    }
    n
}

/// $\langle\Psi_k,\Psi_k\rangle$ from the table.
const PSI_NORM: [f64; 6] = psi_norms();

#[derive(Debug, Clone, Copy, Default)]
pub struct RecursiveRegularized;

impl Relaxation for RecursiveRegularized {
    const NAME: &'static str = "rr";

    #[inline(always)]
    fn relax<N: Num>(&self, fneq: &mut [N; Q], rho: N, u: [N; 3], omega: N) {
        let zero = N::splat(0.0);
        // a2 = sum c c fneq : xx yy zz xy xz yz
        let mut a2 = [zero; 6];
        for i in 0..Q {
            let c = CF[i];
            let v = fneq[i];
            if c[0] != 0.0 {
                a2[0] += v;
            }
            if c[1] != 0.0 {
                a2[1] += v;
            }
            if c[2] != 0.0 {
                a2[2] += v;
            }
            if c[0] * c[1] != 0.0 {
                a2[3] += N::splat(c[0] * c[1]) * v;
            }
            if c[0] * c[2] != 0.0 {
                a2[4] += N::splat(c[0] * c[2]) * v;
            }
            if c[1] * c[2] != 0.0 {
                a2[5] += N::splat(c[1] * c[2]) * v;
            }
        }
        let a2m = |a: usize, b: usize| -> N {
            match (a.min(b), a.max(b)) {
                (0, 0) => a2[0],
                (1, 1) => a2[1],
                (2, 2) => a2[2],
                (0, 1) => a2[3],
                (0, 2) => a2[4],
                _ => a2[5],
            }
        };
        let a3neq = |t: [usize; 3]| -> N {
            u[t[0]] * a2m(t[1], t[2]) + u[t[1]] * a2m(t[0], t[2]) + u[t[2]] * a2m(t[0], t[1])
        };
        let a3eq = |t: [usize; 3]| -> N { rho * u[t[0]] * u[t[1]] * u[t[2]] };
        let keep = N::splat(1.0) - omega;
        // coefficients of the third-order basis, already divided by the norms
        let mut b3 = [zero; 6];
        for (pair, &(p, q)) in PAIRS.iter().enumerate() {
            let (np, nq) = (a3neq(p), a3neq(q));
            let (ep, eq) = (a3eq(p), a3eq(q));
            b3[2 * pair] = (keep * (np + nq) + ep + eq) * N::splat(1.0 / PSI_NORM[2 * pair]);
            b3[2 * pair + 1] =
                (keep * (np - nq) + ep - eq) * N::splat(1.0 / PSI_NORM[2 * pair + 1]);
        }
        let s2 = N::splat(1.0 / (2.0 * CS2 * CS2)) * keep;
        let d = [a2[0] * s2, a2[1] * s2, a2[2] * s2];
        let o = [a2[3] * s2, a2[4] * s2, a2[5] * s2];
        for i in 0..Q {
            let c = CF[i];
            // H2 : a2 = sum_ab H_ab a_ab, off-diagonals twice
            let mut h = N::splat(c[0] * c[0] - CS2) * d[0]
                + N::splat(c[1] * c[1] - CS2) * d[1]
                + N::splat(c[2] * c[2] - CS2) * d[2];
            if c[0] * c[1] != 0.0 {
                h += N::splat(2.0 * c[0] * c[1]) * o[0];
            }
            if c[0] * c[2] != 0.0 {
                h += N::splat(2.0 * c[0] * c[2]) * o[1];
            }
            if c[1] * c[2] != 0.0 {
                h += N::splat(2.0 * c[1] * c[2]) * o[2];
            }
            for (k, &bk) in b3.iter().enumerate() {
                let p = psi(k, i);
                if p != 0.0 {
                    h += N::splat(p) * bk;
                }
            }
            fneq[i] = N::splat(W[i]) * h;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The regularized part must carry exactly the second moments it was
    /// built from, and the third-order basis must be orthogonal on D3Q19.
    #[test]
    fn projection_keeps_second_moments_and_basis_is_orthogonal() {
        for k in 0..6 {
            for l in 0..6 {
                let s: f64 = (0..Q).map(|i| W[i] * psi(k, i) * psi(l, i)).sum();
                if k != l {
                    assert!(s.abs() < 1e-15, "psi {k} psi {l} = {s}");
                } else {
                    assert!(s > 0.0);
                }
            }
        }
        let mut f = [0.0; Q];
        for (i, v) in f.iter_mut().enumerate() {
            *v = 1e-3 * ((i * 7 % 5) as f64 - 2.0);
        }
        let before = super::super::nonequilibrium_stress(&f, [0.0; 3]);
        // use a neutral relaxation (omega = 0) and zero velocity: R(f) keeps a2
        let mut g = f;
        RecursiveRegularized.relax(&mut g, 1.0, [0.0; 3], 0.0);
        let mut a2 = [0.0; 6];
        for i in 0..Q {
            let c = CF[i];
            a2[0] += g[i] * c[0] * c[0];
            a2[1] += g[i] * c[1] * c[1];
            a2[2] += g[i] * c[2] * c[2];
            a2[3] += g[i] * c[0] * c[1];
            a2[4] += g[i] * c[0] * c[2];
            a2[5] += g[i] * c[1] * c[2];
        }
        let mut raw = [0.0; 6];
        for i in 0..Q {
            let c = CF[i];
            raw[0] += f[i] * c[0] * c[0];
            raw[1] += f[i] * c[1] * c[1];
            raw[2] += f[i] * c[2] * c[2];
            raw[3] += f[i] * c[0] * c[1];
            raw[4] += f[i] * c[0] * c[2];
            raw[5] += f[i] * c[1] * c[2];
        }
        for k in 0..6 {
            assert!(
                (a2[k] - raw[k]).abs() < 1e-15,
                "a2[{k}]: {} vs {}",
                a2[k],
                raw[k]
            );
        }
        let _ = before;
        // no mass and no momentum in the regularized part
        let m: f64 = g.iter().sum();
        assert!(m.abs() < 1e-15);
        for a in 0..3 {
            let j: f64 = (0..Q).map(|i| g[i] * CF[i][a]).sum();
            assert!(j.abs() < 1e-15);
        }
    }
}
