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
//!    relaxed by the operator ([`Relaxation::relax`]);
//! 5. $f^*_i = f^{eq}_i + \mathcal R(f^{neq})_i + \tfrac12 G_i$.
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

pub use bgk::Bgk;
pub use regularized::RecursiveRegularized;
pub use trt::Trt;

use crate::lattice::{CF, OPP, Q, W};
use crate::real::Num;

/// How an operator relaxes the non-equilibrium part.
pub trait Relaxation: Copy + Send + Sync + 'static {
    const NAME: &'static str;
    /// Replace `fneq` (forcing-corrected, see the module docs) by its
    /// post-collision value, plus any equilibrium part beyond second order
    /// that the operator adds.
    fn relax<N: Num>(&self, fneq: &mut [N; Q], rho: N, u: [N; 3], omega: N);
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

/// One collision in place on the shifted populations of a cell (or of
/// [`crate::real::LANES`] cells). Returns $(\rho, \mathbf u)$.
#[inline(always)]
pub fn collide<N: Num, R: Relaxation>(
    op: &R,
    f: &mut [N; Q],
    force: [N; 3],
    omega: N,
) -> (N, [N; 3]) {
    let (rho, u) = moments(f, force);
    let mut feq = [N::splat(0.0); Q];
    let mut g = [N::splat(0.0); Q];
    equilibrium(rho, u, &mut feq);
    guo_source(u, force, &mut g);
    let half = N::splat(0.5);
    for i in 0..Q {
        f[i] = f[i] - feq[i] + half * g[i];
    }
    op.relax(f, rho, u, omega);
    for i in 0..Q {
        f[i] = feq[i] + f[i] + half * g[i];
    }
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

/// Split into symmetric and antisymmetric parts over opposite pairs.
#[inline(always)]
pub(crate) fn opposite<N: Num>(f: &[N; Q], i: usize) -> N {
    f[OPP[i]]
}
