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
    let zero = N::splat(0.0);
    let mut g2 = [[zero; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            g2[i][j] = g[i][0] * g[0][j] + g[i][1] * g[1][j] + g[i][2] * g[2][j];
        }
    }
    let third_trace = (g2[0][0] + g2[1][1] + g2[2][2]) * N::splat(1.0 / 3.0);
    let mut sdsd = zero;
    let mut ss = zero;
    let half = N::splat(0.5);
    for i in 0..3 {
        for j in 0..3 {
            let mut sd = half * (g2[i][j] + g2[j][i]);
            if i == j {
                sd = sd - third_trace;
            }
            sdsd += sd * sd;
            let s = half * (g[i][j] + g[j][i]);
            ss += s * s;
        }
    }
    let num = sdsd * sdsd.sqrt();
    let den = ss * ss * ss.sqrt() + sdsd * sdsd.sqrt().sqrt();
    N::splat(cw_delta_sq) * num / den.max(N::splat(1e-300))
}

/// Second-order central difference, first-order one-sided where a
/// neighbour is missing (solid, or across a non-periodic face).
#[inline(always)]
pub fn derivative(minus: Option<f64>, centre: f64, plus: Option<f64>) -> f64 {
    match (minus, plus) {
        (Some(m), Some(p)) => 0.5 * (p - m),
        (None, Some(p)) => p - centre,
        (Some(m), None) => centre - m,
        (None, None) => 0.0,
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
