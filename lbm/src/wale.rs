//! WALE subgrid model (Nicoud and Ducros 1999, Flow Turbul. Combust. 62, 183).
//!
//! With the resolved velocity gradient $g_{ij} = \partial u_i/\partial x_j$,
//! $S_{ij} = \tfrac12(g_{ij}+g_{ji})$, $g^2_{ij} = g_{ik}g_{kj}$ and
//! $S^d_{ij} = \tfrac12(g^2_{ij} + g^2_{ji}) - \tfrac13\delta_{ij}\,g^2_{kk}$
//! (note $g^2_{kk} = g_{ik}g_{ki}$, not $g_{ik}g_{ik}$):
//!
//! $$\nu_t = (C_w\Delta)^2\,\frac{(S^d_{ij}S^d_{ij})^{3/2}}{(S_{ij}S_{ij})^{5/2} + (S^d_{ij}S^d_{ij})^{5/4}}$$
//!
//! where both squared norms sum over all nine entries. $\Delta$ is the grid
//! spacing. Everything here is in lattice units ($\Delta = 1$, gradients per
//! time step), so $\nu_t$ comes out in lattice viscosity units.
//!
//! $\nu_t$ vanishes in pure shear ($g^2 = 0$). It does **not** vanish in
//! solid-body rotation: there $S = 0$ and $S^d:S^d = \tfrac16(\Omega_{ij}\Omega_{ij})^2$,
//! so $\nu_t = (C_w\Delta)^2 (S^d:S^d)^{1/4}$ (put $S = 0$ in the formula above;
//! the test `solid_body_rotation_gives_the_closed_form` checks it).
//!
//! Default constant: $C_w = 0.325$, the value of OpenFOAM's `WALE` model
//! (`Cw 0.325`, `src/TurbulenceModels/turbulenceModels/LES/WALE/WALE.C`);
//! code_saturne uses 0.25 and Nicoud and Ducros suggested 0.55-0.60 from
//! decaying isotropic turbulence.

use crate::real::Num;

/// OpenFOAM's default WALE constant.
pub const DEFAULT_CW: f64 = 0.325;

/// WALE eddy viscosity from a velocity-gradient tensor `g[i][j]` =
/// $\partial u_i/\partial x_j$, with `cw_delta_sq` = $(C_w\Delta)^2$.
#[inline(always)]
pub fn eddy_viscosity<N: Num>(g: &[[N; 3]; 3], cw_delta_sq: f64) -> N {
    let (num, den) = eddy_viscosity_ratio(g, cw_delta_sq);
    num / den
}

/// [`eddy_viscosity`] as numerator and denominator,
/// $\big((C_w\Delta)^2 (S^d{:}S^d)^{3/2},\ \max((S{:}S)^{5/2} + (S^d{:}S^d)^{5/4}, T)\big)$,
/// so that the sweep can fold the division into the one of $\omega$.
///
/// The floor $T$ is [`Num::TINY`] ($10^{-300}$ in `f64`, $10^{-36}$ in `f32`,
/// where $10^{-300}$ would be 0): a zero or tiny gradient (a fluid at rest)
/// underflows both powers to 0 or subnormals, and the floor turns 0/0 into
/// $\nu_t = 0$. Where it acts, $S^d{:}S^d < T^{4/5}$, so the $\nu_t$ it
/// returns is below $(C_w\Delta)^2\,T^{1/5}$: $6.3\times10^{-8}(C_w\Delta)^2$
/// in `f32` (the test `f32_gives_zero_not_nan_for_a_fluid_at_rest`).
///
/// Both tensors are symmetric, so their squared norms are summed over the
/// diagonal and the upper triangle: with $p_{ij} = g^2_{ij} + g^2_{ji}$,
/// $S^d{:}S^d = \sum_i (g^2_{ii} - \tfrac13 g^2_{kk})^2 + \tfrac12\sum_{i<j} p_{ij}^2$ and
/// $S{:}S = \sum_i g_{ii}^2 + \tfrac12\sum_{i<j}(g_{ij} + g_{ji})^2$.
#[inline(always)]
pub fn eddy_viscosity_ratio<N: Num>(g: &[[N; 3]; 3], cw_delta_sq: f64) -> (N, N) {
    let d = [
        square_diagonal(g, 0),
        square_diagonal(g, 1),
        square_diagonal(g, 2),
    ];
    let third_trace = (d[0] + d[1] + d[2]) * N::splat(1.0 / 3.0);
    let (d0, d1, d2) = (d[0] - third_trace, d[1] - third_trace, d[2] - third_trace);
    let (p01, p02, p12) = (
        square_sym(g, 0, 1),
        square_sym(g, 0, 2),
        square_sym(g, 1, 2),
    );
    let off = p01.mul_add(p01, p02.mul_add(p02, p12 * p12));
    let sdsd = N::splat(0.5).mul_add(off, d0.mul_add(d0, d1.mul_add(d1, d2 * d2)));
    let (s01, s02, s12) = (g[0][1] + g[1][0], g[0][2] + g[2][0], g[1][2] + g[2][1]);
    let off = s01.mul_add(s01, s02.mul_add(s02, s12 * s12));
    let diag = g[0][0].mul_add(g[0][0], g[1][1].mul_add(g[1][1], g[2][2] * g[2][2]));
    let ss = N::splat(0.5).mul_add(off, diag);
    let root = sdsd.sqrt();
    let num = N::splat(cw_delta_sq) * sdsd * root;
    let den = (ss * ss).mul_add(ss.sqrt(), sdsd * root.sqrt());
    (num, den.max(N::splat(N::TINY)))
}

/// Relaxation rate without a subgrid model, $\omega = 1/(3\nu + \tfrac12)$
/// (lattice units).
#[inline(always)]
pub fn relaxation_rate<N: Num>(nu: f64) -> N {
    N::splat(1.0 / (3.0 * nu + 0.5))
}

/// Relaxation rate with the WALE $\nu_t = n/d$ of the gradient `g`
/// ([`eddy_viscosity_ratio`]) in one division:
/// $\omega = 1/(3(\nu + \nu_t) + \tfrac12) = d / ((3\nu + \tfrac12)\,d + 3n)$.
#[inline(always)]
pub fn relaxation_rate_wale<N: Num>(g: &[[N; 3]; 3], nu: f64, cw_delta_sq: f64) -> N {
    let (num, den) = eddy_viscosity_ratio(g, cw_delta_sq);
    den / den.mul_add(N::splat(3.0 * nu + 0.5), N::splat(3.0) * num)
}

/// $g^2_{ii} = g_{ik}g_{ki}$.
#[inline(always)]
fn square_diagonal<N: Num>(g: &[[N; 3]; 3], i: usize) -> N {
    g[i][2].mul_add(g[2][i], g[i][1].mul_add(g[1][i], g[i][0] * g[0][i]))
}

/// $g^2_{ij} + g^2_{ji} = g_{ik}g_{kj} + g_{jk}g_{ki}$.
#[inline(always)]
fn square_sym<N: Num>(g: &[[N; 3]; 3], i: usize, j: usize) -> N {
    let s = g[i][0].mul_add(g[0][j], g[j][0] * g[0][i]);
    let s = g[i][1].mul_add(g[1][j], g[j][1].mul_add(g[1][i], s));
    g[i][2].mul_add(g[2][j], g[j][2].mul_add(g[2][i], s))
}

/// Second-order central difference, first-order one-sided where a
/// neighbour is missing (solid, or across a non-periodic face).
#[inline(always)]
pub fn derivative<N: Num>(minus: Option<N>, centre: N, plus: Option<N>) -> N {
    match (minus, plus) {
        (Some(m), Some(p)) => N::splat(0.5) * (p - m),
        (None, Some(p)) => p - centre,
        (Some(m), None) => centre - m,
        (None, None) => N::splat(0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_in_pure_shear() {
        for gamma in [1e-6, 0.01, 3.0] {
            let g = [[0.0, gamma, 0.0], [0.0; 3], [0.0; 3]];
            assert_eq!(eddy_viscosity(&g, 0.1), 0.0);
            let g = [[0.0; 3], [0.0; 3], [gamma, 0.0, 0.0]];
            assert_eq!(eddy_viscosity(&g, 0.1), 0.0);
        }
    }

    /// In `f32` the powers 5/2 and 5/4 of a tiny gradient underflow
    /// (1e-8: (S:S)^(5/2) ~ 1e-40, subnormal; 1e-12: 0): no NaN, and a
    /// relaxation rate that is the molecular one.
    #[test]
    fn f32_gives_zero_not_nan_for_a_fluid_at_rest() {
        let cw2 = DEFAULT_CW * DEFAULT_CW;
        let nu = 1.56e-4;
        let molecular: f32 = relaxation_rate(nu);
        for scale in [0.0f32, 1e-30, 1e-20, 1e-12, 1e-10, 1e-8, 1e-6, 1e-4] {
            for g in [
                [[0.3, -0.7, 0.2], [0.5, 0.1, -0.4], [-0.2, 0.6, -0.4]],
                [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0; 3]],
                [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0; 3]],
            ] {
                let g32 = g.map(|r| r.map(|v: f32| v * scale));
                let (num, den) = eddy_viscosity_ratio(&g32, cw2);
                assert!(num.is_finite() && num >= 0.0, "{scale:e}: num {num}");
                assert!(den.is_finite() && den > 0.0, "{scale:e}: den {den}");
                let nu_t = eddy_viscosity(&g32, cw2);
                assert!(nu_t.is_finite() && nu_t >= 0.0, "{scale:e}: nu_t {nu_t}");
                // the f64 value of the same gradient, ~ Cw^2 |g|
                let g64 = g32.map(|r| r.map(|v| v as f64));
                let want = eddy_viscosity(&g64, cw2);
                assert!(
                    (nu_t as f64 - want).abs() <= 1e-4 * want + 1e-8 * cw2,
                    "{scale:e}: f32 {nu_t:e} vs f64 {want:e}"
                );
                let omega: f32 = relaxation_rate_wale(&g32, nu, cw2);
                assert!(omega.is_finite(), "{scale:e}: omega {omega}");
                if scale <= 1e-10 {
                    assert!(
                        ((omega - molecular) / molecular).abs() < 1e-6,
                        "{scale:e}: omega {omega} vs molecular {molecular}"
                    );
                }
            }
        }
    }

    #[test]
    fn solid_body_rotation_gives_the_closed_form() {
        // u = Omega x r about z: g_xy = -w, g_yx = w. S = 0, Sd:Sd = 2 w^4 / 3.
        let w = 0.02;
        let g = [[0.0, -w, 0.0], [w, 0.0, 0.0], [0.0; 3]];
        let cw2 = DEFAULT_CW * DEFAULT_CW;
        let want = cw2 * (2.0f64 / 3.0).powf(0.25) * w;
        let got = eddy_viscosity(&g, cw2);
        assert!(((got - want) / want).abs() < 1e-14, "{got} vs {want}");
    }

    #[test]
    fn general_gradient_matches_a_direct_evaluation() {
        // independent evaluation with explicit tensor algebra and powf
        let g = [
            [0.013, -0.02, 0.007],
            [0.031, -0.004, 0.011],
            [-0.009, 0.025, -0.009],
        ];
        let mut g2 = [[0.0f64; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..3 {
                    g2[i][j] += g[i][k] * g[k][j];
                }
            }
        }
        let tr: f64 = (0..3).map(|i| g2[i][i]).sum();
        let (mut a, mut b) = (0.0f64, 0.0f64);
        for i in 0..3 {
            for j in 0..3 {
                let d = if i == j { 1.0 } else { 0.0 };
                let sd = 0.5 * (g2[i][j] + g2[j][i]) - tr / 3.0 * d;
                let s = 0.5 * (g[i][j] + g[j][i]);
                a += sd * sd;
                b += s * s;
            }
        }
        let want = 0.25 * a.powf(1.5) / (b.powf(2.5) + a.powf(1.25));
        let got = eddy_viscosity(&g, 0.25);
        assert!(((got - want) / want).abs() < 1e-13, "{got} vs {want}");
    }
}
