//! Collision: one kernel, several relaxation operators.
//!
//! Every operator shares the same frame (all in lattice units, shifted
//! populations $\tilde f_i = f_i - w_i$):
//!
//! 1. moments $\rho = 1 + \sum_i \tilde f_i$, $\rho\mathbf u = \sum_i \mathbf c_i \tilde f_i + \mathbf F/2$
//!    (Guo et al. 2002, Phys. Rev. E 65, 046308: the velocity carries half the force);
//! 2. second-order equilibrium
//!    $f^{eq}_i = w_i\rho\,[1 + 3\,\mathbf c_i\!\cdot\!\mathbf u + \tfrac92(\mathbf c_i\!\cdot\!\mathbf u)^2 - \tfrac32 u^2]$;
//! 3. Guo's source $G_i = w_i\,[3(\mathbf c_i-\mathbf u) + 9(\mathbf c_i\!\cdot\!\mathbf u)\,\mathbf c_i]\cdot\mathbf F$;
//! 4. the forcing-corrected non-equilibrium part $f^{neq}_i = f_i - f^{eq}_i + \tfrac12 G_i$,
//!    relaxed by the operator ([`Relaxation::relax_pair`]);
//! 5. $f^*_i = f^{eq}_i + \mathcal R(f^{neq})_i + \tfrac12 G_i$.
//!
//! [`collide`] evaluates this without arrays of $f^{eq}$ and $G$: it sums the
//! moments over opposite pairs, then builds each pair's outputs from the even
//! and odd parts of $f^{eq}$ and $G$ (which share $\mathbf c_i\cdot\mathbf u$ and
//! $\mathbf c_i\cdot\mathbf F$). Every loop over directions is unrolled at compile time,
//! so each lattice coefficient is a constant and zero terms vanish. An
//! operator that needs only moments (the regularized one) ignores the
//! populations it is handed, and the compiler drops their non-equilibrium
//! parts.
//!
//! For BGK, step 5 is exactly $f - \omega(f-f^{eq}) + (1-\omega/2)G$, Guo's scheme.
//! The deviatoric viscous stress follows from the same corrected part,
//! $\sigma_{\alpha\beta} = -(1-\omega/2)\,\big(\Pi^{neq}_{\alpha\beta} - \tfrac13\Pi^{neq}_{\gamma\gamma}\delta_{\alpha\beta}\big)$,
//! $\Pi^{neq} = \sum_i \mathbf c_i\mathbf c_i f^{neq}_i$ (Krüger et al., *The Lattice Boltzmann Method*, 2017, sec. 6.5).
//!
//! The relaxation rate is $\omega = 1/\tau$, $\tau = 3(\nu + \nu_t) + \tfrac12$.

pub mod bgk;
pub mod regularized;
pub mod trt;

#[cfg(test)]
mod reference;

pub use bgk::Bgk;
pub use regularized::RecursiveRegularized;
pub use trt::Trt;

use crate::lattice::{CF, CS2, OPP, Q, W};
use crate::real::Num;

/// Expand `$body` once per listed direction, with `$i` bound to it, so that
/// every lookup in the lattice tables is a compile-time constant (LLVM does
/// not unroll the 19- and 9-trip loops of bundled arithmetic by itself).
macro_rules! unroll {
    ($i:ident in [$($n:literal),*] $body:block) => {
        $( { let $i: usize = $n; $body } )*
    };
}
pub(crate) use unroll;

/// One direction of each opposite pair (the other is `OPP[i] = i + 1`).
pub const PAIR_HEADS: [usize; 9] = [1, 3, 5, 7, 9, 11, 13, 15, 17];

/// Moments of a cell (or of a bundle of cells) that an operator relaxes
/// from, all in lattice units.
#[derive(Debug, Clone, Copy)]
pub struct CellMoments<N> {
    pub rho: N,
    /// Half-force-corrected velocity $\mathbf u = (\sum_i \mathbf c_i f_i + \mathbf F/2)/\rho$.
    pub u: [N; 3],
    /// Forcing-corrected non-equilibrium second moment
    /// $a^{(2)}_{neq} = \sum_i \mathbf c_i\mathbf c_i f^{neq}_i$
    /// (xx, yy, zz, xy, xz, yz), see [`nonequilibrium_from_moments`].
    pub a2: [N; 6],
}

/// How an operator relaxes the non-equilibrium part, one opposite pair at a
/// time.
///
/// The kernel ([`collide`]) forms $f^{neq}_i$ and $b_i = f^{eq}_i + G_i/2$ and calls
/// [`Relaxation::relax_pair`] for the rest direction and for each pair
/// $(i, \bar i)$ of [`PAIR_HEADS`]; the operator returns the post-collision
/// values $f^*_i = b_i + \mathcal R(f^{neq})_i$ of both, $\mathcal R$ including any
/// equilibrium part beyond second order it adds. Per-cell quantities
/// (relaxation factors, projected moments) are computed once in
/// [`Relaxation::prepare`].
pub trait Relaxation: Copy + Send + Sync + 'static {
    const NAME: &'static str;
    /// What [`Relaxation::prepare`] derives for one cell.
    type Cell<N: Num>: Copy;
    fn prepare<N: Num>(&self, m: &CellMoments<N>, omega: N) -> Self::Cell<N>;
    /// $(b_i + \mathcal R(f^{neq})_i,\ b_{\bar i} + \mathcal R(f^{neq})_{\bar i})$ for direction `i`
    /// and its opposite, from `fneq = (f^neq_i, f^neq_opp)` and `b = (b_i, b_opp)`.
    /// The rest direction `i = 0` is its own opposite: both entries of each
    /// pair are its own and the second output is ignored. `i` is a
    /// compile-time constant at every call site.
    fn relax_pair<N: Num>(&self, cell: &Self::Cell<N>, i: usize, fneq: (N, N), b: (N, N))
    -> (N, N);
}

/// The collision operators a case can select.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Operator {
    /// Single relaxation time (reference; unstable as tau -> 1/2).
    Bgk,
    /// Two relaxation times with magic parameter 3/16 (reference).
    Trt,
    /// Recursive regularized BGK (the stable operator).
    RecursiveRegularized,
}

impl Operator {
    pub const ALL: [Operator; 3] = [Operator::Bgk, Operator::Trt, Operator::RecursiveRegularized];

    pub fn name(self) -> &'static str {
        match self {
            Operator::Bgk => Bgk::NAME,
            Operator::Trt => Trt::NAME,
            Operator::RecursiveRegularized => RecursiveRegularized::NAME,
        }
    }

    /// Parse a case-file name (`bgk`, `trt`, `rr`).
    pub fn from_name(name: &str) -> Option<Operator> {
        Operator::ALL.into_iter().find(|o| o.name() == name)
    }

    /// Smallest $\tau - 1/2$ a case may use with this operator
    /// (`units::check_case`). BGK and TRT: 5e-3, a conservative default
    /// chosen before the stability study (`examples/stability_study.rs`)
    /// was run to completion; the regularized operator only needs a
    /// positive viscosity (it ran the 64^3 Taylor-Green vortex at Re 1e4,
    /// tau - 1/2 = 1.5e-4, with WALE for 10 turnovers).
    pub fn min_tau_minus_half(self) -> f64 {
        match self {
            Operator::Bgk | Operator::Trt => 5e-3,
            Operator::RecursiveRegularized => 1e-7,
        }
    }
}

/// Second-order equilibrium (shifted by $w_i$) in place.
#[inline(always)]
pub fn equilibrium<N: Num>(rho: N, u: [N; 3], feq: &mut [N; Q]) {
    let usq = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    let drho = rho - N::splat(1.0);
    let base = N::splat(1.0) - N::splat(1.5) * usq;
    for i in 0..Q {
        let c = CF[i];
        let cu = N::splat(c[0]) * u[0] + N::splat(c[1]) * u[1] + N::splat(c[2]) * u[2];
        let w = N::splat(W[i]);
        // w (rho - 1) + w rho (3 cu + 4.5 cu^2 - 1.5 u^2)
        feq[i] = w * drho
            + w * rho * (N::splat(3.0) * cu + N::splat(4.5) * cu * cu + base - N::splat(1.0));
    }
}

/// Guo's source term $G_i$ (without the relaxation factor).
#[inline(always)]
pub fn guo_source<N: Num>(u: [N; 3], force: [N; 3], g: &mut [N; Q]) {
    let uf = u[0] * force[0] + u[1] * force[1] + u[2] * force[2];
    for i in 0..Q {
        let c = CF[i];
        let cu = N::splat(c[0]) * u[0] + N::splat(c[1]) * u[1] + N::splat(c[2]) * u[2];
        let cf = N::splat(c[0]) * force[0] + N::splat(c[1]) * force[1] + N::splat(c[2]) * force[2];
        g[i] = N::splat(W[i]) * (N::splat(3.0) * (cf - uf) + N::splat(9.0) * cu * cf);
    }
}

/// Density and half-force-corrected velocity from shifted populations.
#[inline(always)]
pub fn moments<N: Num>(f: &[N; Q], force: [N; 3]) -> (N, [N; 3]) {
    let mut rho = N::splat(1.0);
    let mut j = [N::splat(0.0); 3];
    for i in 0..Q {
        rho += f[i];
        for a in 0..3 {
            if CF[i][a] != 0.0 {
                j[a] += N::splat(CF[i][a]) * f[i];
            }
        }
    }
    let inv = N::splat(1.0) / rho;
    let half = N::splat(0.5);
    (
        rho,
        [
            (j[0] + half * force[0]) * inv,
            (j[1] + half * force[1]) * inv,
            (j[2] + half * force[2]) * inv,
        ],
    )
}

/// Add `coef * v` to `acc` for a lattice coefficient known at compile time
/// (0 and +-1 cost nothing or one add).
#[inline(always)]
pub(crate) fn add_scaled<N: Num>(acc: &mut N, coef: f64, v: N) {
    if coef == 1.0 {
        *acc += v;
    } else if coef == -1.0 {
        *acc = *acc - v;
    } else if coef != 0.0 {
        *acc += N::splat(coef) * v;
    }
}

/// A sum of terms with lattice coefficients known at compile time that
/// starts empty: IEEE arithmetic cannot drop a `0.0 + x` (it turns -0 into
/// +0), so a sum started at zero would cost one add more.
#[derive(Clone, Copy)]
pub(crate) struct Sum<N>(Option<N>);

impl<N: Num> Sum<N> {
    pub(crate) const EMPTY: Sum<N> = Sum(None);

    #[inline(always)]
    pub(crate) fn add(&mut self, coef: f64, v: N) {
        if coef == 0.0 {
            return;
        }
        self.0 = Some(match self.0 {
            None if coef == 1.0 => v,
            None if coef == -1.0 => -v,
            None => N::splat(coef) * v,
            Some(mut a) => {
                add_scaled(&mut a, coef, v);
                a
            }
        });
    }

    #[inline(always)]
    pub(crate) fn get(self) -> N {
        self.0.unwrap_or(N::splat(0.0))
    }
}

/// $\sum_i \tilde f_i$, $\sum_i \mathbf c_i \tilde f_i$ and $\sum_i \mathbf c_i\mathbf c_i \tilde f_i$
/// (xx, yy, zz, xy, xz, yz) of shifted populations, summed over opposite pairs.
#[inline(always)]
pub fn raw_moments<N: Num>(f: &[N; Q]) -> (N, [N; 3], [N; 6]) {
    let mut m0 = f[0];
    let mut m1 = [Sum::EMPTY; 3];
    let mut m2 = [Sum::EMPTY; 6];
    unroll!(i in [1, 3, 5, 7, 9, 11, 13, 15, 17] {
        let (s, d) = (f[i] + f[OPP[i]], f[i] - f[OPP[i]]);
        let c = CF[i];
        m0 += s;
        m1[0].add(c[0], d);
        m1[1].add(c[1], d);
        m1[2].add(c[2], d);
        m2[0].add(c[0] * c[0], s);
        m2[1].add(c[1] * c[1], s);
        m2[2].add(c[2] * c[2], s);
        m2[3].add(c[0] * c[1], s);
        m2[4].add(c[0] * c[2], s);
        m2[5].add(c[1] * c[2], s);
    });
    (m0, m1.map(Sum::get), m2.map(Sum::get))
}

/// Forcing-corrected non-equilibrium second moment from the raw second
/// moment `m2` of shifted populations:
/// $a^{(2)}_{neq} = \sum_i\mathbf c_i\mathbf c_i\tilde f_i - (\rho-1)c_s^2\mathbf I - \rho\mathbf u\mathbf u
/// \,+\, \tfrac12(\mathbf u\mathbf F + \mathbf F\mathbf u)$,
/// since $\sum_i \mathbf c_i\mathbf c_i \tilde f^{eq}_i = (\rho-1)c_s^2\mathbf I + \rho\mathbf u\mathbf u$ and
/// $\sum_i \mathbf c_i\mathbf c_i G_i = \mathbf u\mathbf F + \mathbf F\mathbf u$ on D3Q19.
#[inline(always)]
pub fn nonequilibrium_from_moments<N: Num>(rho: N, u: [N; 3], m2: [N; 6], force: [N; 3]) -> [N; 6] {
    nonequilibrium_second_moment(rho, u, m2, Some(force))
}

/// [`nonequilibrium_from_moments`], without the force terms for `None`.
#[inline(always)]
fn nonequilibrium_second_moment<N: Num>(
    rho: N,
    u: [N; 3],
    m2: [N; 6],
    force: Option<[N; 3]>,
) -> [N; 6] {
    let iso = N::splat(CS2) * (rho - N::splat(1.0));
    [
        nonequilibrium_entry(rho, u, force, 0, 0, m2[0]) - iso,
        nonequilibrium_entry(rho, u, force, 1, 1, m2[1]) - iso,
        nonequilibrium_entry(rho, u, force, 2, 2, m2[2]) - iso,
        nonequilibrium_entry(rho, u, force, 0, 1, m2[3]),
        nonequilibrium_entry(rho, u, force, 0, 2, m2[4]),
        nonequilibrium_entry(rho, u, force, 1, 2, m2[5]),
    ]
}

/// $m_{ab} - \rho u_a u_b + \tfrac12(u_a F_b + u_b F_a)$.
#[inline(always)]
fn nonequilibrium_entry<N: Num>(
    rho: N,
    u: [N; 3],
    force: Option<[N; 3]>,
    a: usize,
    b: usize,
    m: N,
) -> N {
    let e = m - rho * u[a] * u[b];
    match force {
        Some(f) => e + N::splat(0.5) * (u[a] * f[b] + u[b] * f[a]),
        None => e,
    }
}

/// One collision in place on the shifted populations of a cell (or of a
/// [`crate::lanes::Bundle`] of cells), with body force `force` (`None`: no
/// force, and no forcing terms computed). Returns $(\rho, \mathbf u)$.
///
/// Per opposite pair $(i, \bar i)$, with $q = (\rho - 1) - \tfrac32\rho u^2 + \tfrac92\rho(\mathbf c_i\cdot\mathbf u)^2$
/// and $g = \tfrac92(\mathbf c_i\cdot\mathbf u)(\mathbf c_i\cdot\mathbf F) - \tfrac32\,\mathbf u\cdot\mathbf F$ (the even parts
/// of $f^{eq}/w$ and $G/(2w)$) and $r = 3\rho\,\mathbf c_i\cdot\mathbf u$, $h = \tfrac32\,\mathbf c_i\cdot\mathbf F$ (the odd
/// parts): $f^{eq} \mp G/2 = w\,[(q \mp g) \pm_{i/\bar i} (r \mp h)]$. The operator gets
/// $f^{neq} = f - (f^{eq} - G/2)$ and adds its result to $f^{eq} + G/2$. The
/// weight is folded into per-cell factors of each of the two weight classes.
#[inline(always)]
pub fn collide<N: Num, R: Relaxation>(
    op: &R,
    f: &mut [N; Q],
    force: Option<[N; 3]>,
    omega: N,
) -> (N, [N; 3]) {
    let one = N::splat(1.0);
    let half = N::splat(0.5);
    let (m0, m1, m2) = raw_moments(f);
    let rho = one + m0;
    let inv = one / rho;
    let u = match force {
        Some(fo) => [
            (m1[0] + half * fo[0]) * inv,
            (m1[1] + half * fo[1]) * inv,
            (m1[2] + half * fo[2]) * inv,
        ],
        None => [m1[0] * inv, m1[1] * inv, m1[2] * inv],
    };
    let a2 = nonequilibrium_second_moment(rho, u, m2, force);
    let cell = op.prepare(&CellMoments { rho, u, a2 }, omega);
    let usq = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    let base = (rho - one) - N::splat(1.5) * rho * usq;
    // 3/2 u.F, the even part of G/(2w) at c = 0. (No closures on this path:
    // they are not reliably inlined into the AVX functions of the sweep.)
    #[allow(clippy::manual_map)]
    let g0 = match force {
        Some(fo) => Some(N::splat(1.5) * (u[0] * fo[0] + u[1] * fo[1] + u[2] * fo[2])),
        None => None,
    };
    // w q = w base + (w 9/2 rho) (c.u)^2 and w r = (w 3 rho) c.u, per weight
    let (wa, wd) = (W[1], W[7]);
    let (wbase_axis, wr45_axis, wr3_axis) = (
        N::splat(wa) * base,
        N::splat(4.5 * wa) * rho,
        N::splat(3.0 * wa) * rho,
    );
    let (wbase_diag, wr45_diag, wr3_diag) = (
        N::splat(wd) * base,
        N::splat(4.5 * wd) * rho,
        N::splat(3.0 * wd) * rho,
    );
    {
        let w = N::splat(W[0]);
        let (a, b) = match g0 {
            Some(g0) => (w * (base + g0), w * (base - g0)),
            None => (w * base, w * base),
        };
        let fneq0 = f[0] - a;
        f[0] = op.relax_pair(&cell, 0, (fneq0, fneq0), (b, b)).0;
    }
    unroll!(i in [1, 3, 5, 7, 9, 11, 13, 15, 17] {
        let o = OPP[i];
        let c = CF[i];
        let axis = W[i] == W[1];
        let (wbase, wr45, wr3) = if axis {
            (wbase_axis, wr45_axis, wr3_axis)
        } else {
            (wbase_diag, wr45_diag, wr3_diag)
        };
        let mut cu = Sum::EMPTY;
        cu.add(c[0], u[0]);
        cu.add(c[1], u[1]);
        cu.add(c[2], u[2]);
        let cu = cu.get();
        let wq = (wr45 * cu).mul_add(cu, wbase);
        let wr = wr3 * cu;
        // f^eq - G/2 (a) and f^eq + G/2 (b) of i and of OPP[i]
        let (a, b) = match (force, g0) {
            (Some(fo), Some(g0)) => {
                let mut cf = Sum::EMPTY;
                cf.add(c[0], fo[0]);
                cf.add(c[1], fo[1]);
                cf.add(c[2], fo[2]);
                let cf = cf.get();
                let w = N::splat(W[i]);
                // w g = w (9/2 (c.u)(c.F) - 3/2 u.F), w h = w 3/2 c.F
                let wg = (N::splat(4.5 * W[i]) * cu).mul_add(cf, -(w * g0));
                let wh = N::splat(1.5 * W[i]) * cf;
                let (ea, eb, oa, ob) = (wq - wg, wq + wg, wr - wh, wr + wh);
                ((ea + oa, ea - oa), (eb + ob, eb - ob))
            }
            _ => {
                let ab = (wq + wr, wq - wr);
                (ab, ab)
            }
        };
        (f[i], f[o]) = op.relax_pair(&cell, i, (f[i] - a.0, f[o] - a.1), b);
    });
    (rho, u)
}

/// Forcing-corrected non-equilibrium second moment $\Pi^{neq}$
/// (xx, yy, zz, xy, xz, yz) of shifted populations.
pub fn nonequilibrium_stress(f: &[f64; Q], force: [f64; 3]) -> (f64, [f64; 3], [f64; 6]) {
    let (rho, u) = moments(f, force);
    let mut feq = [0.0; Q];
    let mut g = [0.0; Q];
    equilibrium(rho, u, &mut feq);
    guo_source(u, force, &mut g);
    let mut p = [0.0; 6];
    for i in 0..Q {
        let n = f[i] - feq[i] + 0.5 * g[i];
        let c = CF[i];
        p[0] += n * c[0] * c[0];
        p[1] += n * c[1] * c[1];
        p[2] += n * c[2] * c[2];
        p[3] += n * c[0] * c[1];
        p[4] += n * c[0] * c[2];
        p[5] += n * c[1] * c[2];
    }
    (rho, u, p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pair_heads_and_opposites_cover_every_moving_direction_once() {
        let mut seen = [0; Q];
        for i in PAIR_HEADS {
            seen[i] += 1;
            seen[OPP[i]] += 1;
        }
        assert_eq!(seen[0], 0);
        assert!(seen[1..].iter().all(|&s| s == 1), "{seen:?}");
    }

    /// A reproducible pseudo-random state: density, velocity and a
    /// non-equilibrium part of realistic size on top of the equilibrium.
    fn state(seed: u64) -> ([f64; Q], [f64; 3], f64) {
        let mut x = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let mut next = || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let rho = 1.0 + 0.1 * next();
        let u = [0.2 * next(), 0.2 * next(), 0.2 * next()];
        let mut f = [0.0; Q];
        equilibrium(rho, u, &mut f);
        for v in f.iter_mut() {
            *v += 2e-3 * next();
        }
        let force = [1e-3 * next(), 1e-3 * next(), 1e-3 * next()];
        let omega = 1.0 + 0.99 * 2.0 * next();
        (f, force, omega)
    }

    fn collide_op(op: Operator, f: &mut [f64; Q], force: [f64; 3], omega: f64) -> (f64, [f64; 3]) {
        match op {
            Operator::Bgk => collide(&Bgk, f, Some(force), omega),
            Operator::Trt => collide(&Trt::default(), f, Some(force), omega),
            Operator::RecursiveRegularized => collide(&RecursiveRegularized, f, Some(force), omega),
        }
    }

    #[test]
    fn pairwise_kernel_matches_the_array_form() {
        for op in Operator::ALL {
            let mut worst = 0.0f64;
            for seed in 0..200 {
                let (f0, force, omega) = state(seed);
                let (mut a, mut b) = (f0, f0);
                let (ra, ua) = collide_op(op, &mut a, force, omega);
                let (rb, ub) = reference::collide(op, &mut b, force, omega);
                assert!((ra - rb).abs() < 1e-15);
                for k in 0..3 {
                    assert!((ua[k] - ub[k]).abs() < 1e-15);
                }
                for i in 0..Q {
                    worst = worst.max((a[i] - b[i]).abs());
                }
            }
            // populations are O(0.1); 19-term sums in a different order
            assert!(worst < 1e-15, "{op:?}: worst difference {worst:.2e}");
            // no force: the forcing terms are left out, not computed as zero
            for seed in 0..50 {
                let (f0, _, omega) = state(seed);
                let (mut a, mut b) = (f0, f0);
                match op {
                    Operator::Bgk => collide(&Bgk, &mut a, None, omega),
                    Operator::Trt => collide(&Trt::default(), &mut a, None, omega),
                    Operator::RecursiveRegularized => {
                        collide(&RecursiveRegularized, &mut a, None, omega)
                    }
                };
                reference::collide(op, &mut b, [0.0; 3], omega);
                for i in 0..Q {
                    assert!((a[i] - b[i]).abs() < 1e-15, "{op:?} without force, {i}");
                }
            }
        }
    }

    #[test]
    fn moment_formula_matches_the_summed_nonequilibrium_stress() {
        for seed in 0..50 {
            let (f, force, _) = state(seed);
            let (rho, u, want) = nonequilibrium_stress(&f, force);
            let (_, _, m2) = raw_moments(&f);
            let got = nonequilibrium_from_moments(rho, u, m2, force);
            for k in 0..6 {
                assert!((got[k] - want[k]).abs() < 1e-16, "{k}: {got:?} vs {want:?}");
            }
        }
    }

    /// The SIMD bundles run the very same arithmetic as a single cell.
    fn bundle_equals_single_cells<V: crate::lanes::Bundle>() {
        for op in Operator::ALL {
            let mut f_all = vec![[0.0; Q]; V::LANES];
            let mut fo_all = vec![[0.0; 3]; V::LANES];
            let mut om_all = vec![0.0; V::LANES];
            let mut single = Vec::new();
            for l in 0..V::LANES {
                let (f, fo, om) = state(1000 + l as u64);
                (f_all[l], fo_all[l], om_all[l]) = (f, fo, om);
                let mut g = f;
                collide_op(op, &mut g, fo, om);
                single.push(g);
            }
            // transpose into lanes, collide, transpose back
            let gather = |get: &dyn Fn(usize) -> f64| {
                let v: Vec<f64> = (0..V::LANES).map(get).collect();
                unsafe { V::load(v.as_ptr()) }
            };
            let mut f: [V; Q] = std::array::from_fn(|i| gather(&|l| f_all[l][i]));
            let force: [V; 3] = std::array::from_fn(|a| gather(&|l| fo_all[l][a]));
            let omega = gather(&|l| om_all[l]);
            match op {
                Operator::Bgk => collide(&Bgk, &mut f, Some(force), omega),
                Operator::Trt => collide(&Trt::default(), &mut f, Some(force), omega),
                Operator::RecursiveRegularized => {
                    collide(&RecursiveRegularized, &mut f, Some(force), omega)
                }
            };
            for i in 0..Q {
                let mut out = vec![0.0f64; V::LANES];
                unsafe { f[i].store(out.as_mut_ptr()) };
                for l in 0..V::LANES {
                    assert_eq!(out[l].to_bits(), single[l][i].to_bits(), "{op:?} lane {l}");
                }
            }
        }
    }

    #[test]
    fn simd_bundles_equal_single_cells_bitwise() {
        use crate::kernel::Simd;
        let simd = Simd::detect();
        #[cfg(target_arch = "x86_64")]
        {
            if simd == Simd::Avx512 {
                bundle_equals_single_cells::<crate::lanes::F64x8>();
            }
            if simd != Simd::Portable {
                bundle_equals_single_cells::<crate::lanes::F64x4>();
                return;
            }
        }
        eprintln!("no SIMD bundle on this CPU ({simd:?}): nothing to compare");
    }
}
