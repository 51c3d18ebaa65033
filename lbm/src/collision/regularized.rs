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

use super::{CellMoments, Relaxation, Sum, add_scaled, unroll};
use crate::lattice::{CF, CS2, Q, W};
use crate::real::Num;

/// Index triples of the supported third-order pairs: (p, q), each as (a, b, c).
pub(super) const PAIRS: [([usize; 3], [usize; 3]); 3] = [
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
pub(super) const fn psi(k: usize, i: usize) -> f64 {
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
pub(super) const PSI_NORM: [f64; 6] = psi_norms();

#[derive(Debug, Clone, Copy, Default)]
pub struct RecursiveRegularized;

/// Entry $ab$ of the symmetric tensor stored as (xx, yy, zz, xy, xz, yz).
#[inline(always)]
fn sym<N: Num>(t: &[N; 6], a: usize, b: usize) -> N {
    match (a.min(b), a.max(b)) {
        (0, 0) => t[0],
        (1, 1) => t[1],
        (2, 2) => t[2],
        (0, 1) => t[3],
        (0, 2) => t[4],
        _ => t[5],
    }
}

/// Recursive third-order non-equilibrium coefficient
/// $u_a a^{(2)}_{bc} + u_b a^{(2)}_{ac} + u_c a^{(2)}_{ab}$.
#[inline(always)]
fn a3_neq<N: Num>(a2: &[N; 6], u: [N; 3], t: [usize; 3]) -> N {
    let s = u[t[2]] * sym(a2, t[0], t[1]);
    u[t[0]].mul_add(sym(a2, t[1], t[2]), u[t[1]].mul_add(sym(a2, t[0], t[2]), s))
}

/// Third-order equilibrium coefficient $\rho u_a u_b u_c$.
#[inline(always)]
fn a3_eq<N: Num>(rho: N, u: [N; 3], t: [usize; 3]) -> N {
    rho * u[t[0]] * u[t[1]] * u[t[2]]
}

/// Per-cell coefficients of the regularized non-equilibrium part: with
/// $k = 1-\omega$ and $s = k/(2c_s^4)$, the even part of direction $i$ is
/// $w_i\,[\sum_a c_{ia}^2\,d_a + \sum_{a<b} c_{ia}c_{ib}\,o_{ab} + t]$, the odd part
/// $w_i \sum_k \Psi_{k,i}\,b_k$.
#[derive(Debug, Clone, Copy)]
pub struct RegularizedCell<N> {
    /// $d_a = s\,a^{(2)}_{aa}$.
    d: [N; 3],
    /// $o_{ab} = 2 s\,a^{(2)}_{ab}$ (xy, xz, yz).
    o: [N; 3],
    /// $t = -c_s^2 (d_x + d_y + d_z)$.
    t: N,
    /// Third-order coefficients divided by the norms $\langle\Psi_k,\Psi_k\rangle$.
    b3: [N; 6],
}

impl Relaxation for RecursiveRegularized {
    const NAME: &'static str = "rr";
    type Cell<N: Num> = RegularizedCell<N>;

    #[inline(always)]
    fn prepare<N: Num>(&self, m: &CellMoments<N>, omega: N) -> RegularizedCell<N> {
        let (a2, u, rho) = (m.a2, m.u, m.rho);
        let keep = N::splat(1.0) - omega;
        let mut b3 = [N::splat(0.0); 6];
        unroll!(pair in [0, 1, 2] {
            let (p, q) = PAIRS[pair];
            let (np, nq) = (a3_neq(&a2, u, p), a3_neq(&a2, u, q));
            let (ep, eq) = (a3_eq(rho, u, p), a3_eq(rho, u, q));
            b3[2 * pair] = keep.mul_add(np + nq, ep + eq) * N::splat(1.0 / PSI_NORM[2 * pair]);
            b3[2 * pair + 1] =
                keep.mul_add(np - nq, ep - eq) * N::splat(1.0 / PSI_NORM[2 * pair + 1]);
        });
        let s = N::splat(1.0 / (2.0 * CS2 * CS2)) * keep;
        let s2 = N::splat(2.0) * s;
        let d = [a2[0] * s, a2[1] * s, a2[2] * s];
        RegularizedCell {
            d,
            o: [a2[3] * s2, a2[4] * s2, a2[5] * s2],
            t: -(N::splat(CS2) * (d[0] + d[1] + d[2])),
            b3,
        }
    }

    /// $w_i\,[\mathcal H^{(2)}_i : (\dots) \pm \Psi_i\cdot b]$: the populations are not used,
    /// only the moments they were summed into.
    #[inline(always)]
    fn relax_pair<N: Num>(
        &self,
        r: &RegularizedCell<N>,
        i: usize,
        _fneq: (N, N),
        b: (N, N),
    ) -> (N, N) {
        let c = CF[i];
        let mut even = r.t;
        add_scaled(&mut even, c[0] * c[0], r.d[0]);
        add_scaled(&mut even, c[1] * c[1], r.d[1]);
        add_scaled(&mut even, c[2] * c[2], r.d[2]);
        add_scaled(&mut even, c[0] * c[1], r.o[0]);
        add_scaled(&mut even, c[0] * c[2], r.o[1]);
        add_scaled(&mut even, c[1] * c[2], r.o[2]);
        let mut odd = Sum::EMPTY;
        unroll!(k in [0, 1, 2, 3, 4, 5] {
            odd.add(psi(k, i), r.b3[k]);
        });
        let odd = odd.get();
        let w = N::splat(W[i]);
        (w.mul_add(even + odd, b.0), w.mul_add(even - odd, b.1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The third-order basis must be orthogonal on D3Q19, and the
    /// regularized part must carry exactly the second moments it was built
    /// from, with no mass and no momentum.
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
        let a2 = [1.3e-3, -0.4e-3, 0.7e-3, 2.1e-4, -3.3e-4, 0.9e-4];
        for u in [[0.0; 3], [0.03, -0.02, 0.05]] {
            // omega = 0 keeps the non-equilibrium moments as they are
            let m = CellMoments { rho: 1.02, u, a2 };
            let cell = RecursiveRegularized.prepare(&m, 0.0);
            let mut g = [0.0; Q];
            let zero = (0.0, 0.0);
            g[0] = RecursiveRegularized.relax_pair(&cell, 0, zero, zero).0;
            for i in crate::collision::PAIR_HEADS {
                (g[i], g[crate::lattice::OPP[i]]) =
                    RecursiveRegularized.relax_pair(&cell, i, zero, zero);
            }
            let mut back = [0.0; 6];
            for i in 0..Q {
                let c = CF[i];
                back[0] += g[i] * c[0] * c[0];
                back[1] += g[i] * c[1] * c[1];
                back[2] += g[i] * c[2] * c[2];
                back[3] += g[i] * c[0] * c[1];
                back[4] += g[i] * c[0] * c[2];
                back[5] += g[i] * c[1] * c[2];
            }
            for k in 0..6 {
                assert!(
                    (back[k] - a2[k]).abs() < 1e-17,
                    "u {u:?}: a2[{k}] {} vs {}",
                    back[k],
                    a2[k]
                );
            }
            let mass: f64 = g.iter().sum();
            assert!(mass.abs() < 1e-17, "mass {mass}");
            for a in 0..3 {
                let j: f64 = (0..Q).map(|i| g[i] * CF[i][a]).sum();
                assert!(j.abs() < 1e-17, "momentum {a}: {j}");
            }
        }
    }
}
