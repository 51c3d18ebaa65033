//! Element kernel: internal force, tangent stiffness and energy of one
//! Q1/P0 hexahedron (see [`crate::element::hex8`]).
//!
//! With local-frame reference gradients $\mathbf G_a = \mathbf R^T \nabla_X N_a$
//! ($\mathbf R$ = columns fibre, sheet, normal at the Gauss point) and
//! $\mathbf F = \sum_a \mathbf x_a \otimes \mathbf G_a$:
//!
//! $$ \mathbf f_a = \sum_{qp} \mathbf F\,\mathbf S\,\mathbf G_a\, w\,dV +
//!   p\, \frac{\partial v_e}{\partial \mathbf x_a}, \qquad
//!    \frac{\partial v_e}{\partial \mathbf x_a} = \sum_{qp} J\,\mathbf g_a\, w\,dV, \quad
//!    p = U'(\bar J_e) = K(\bar J_e - 1), $$
//!
//! with $\mathbf g_a = \mathbf F^{-T}\mathbf G_a$ the spatial gradient and
//! $\mathbf S = \mathbf S_{iso} + T_a\,\mathbf f_0\otimes\mathbf f_0$. The tangent is
//!
//! $$ \mathbf K_{ab} = \sum_{qp}\left[\mathbf B_a^T \mathbb C_{iso}\mathbf B_b + (\mathbf G_a\cdot\mathbf S\mathbf G_b)\mathbf I\right] w\,dV +
//!   \frac{K}{V_e}\,\frac{\partial v_e}{\partial\mathbf x_a}\otimes\frac{\partial v_e}{\partial\mathbf x_b} +
//!   p\sum_{qp} J\left(\mathbf g_a\otimes\mathbf g_b - \mathbf g_b\otimes\mathbf g_a\right) w\,dV , $$
//!
//! the exact Hessian of $\sum_{qp}\Psi_{iso}\,w\,dV + V_e\,U(\bar J_e)$ (for $T_a = 0$).

use crate::element::hex8::{self, NQP, QP_XI};
use crate::material::{Material, VOIGT};

/// Per-element inputs that do not change during a solve.
#[derive(Debug, Clone, Copy)]
pub struct ElementInput<'a> {
    /// Reference node coordinates [m].
    pub reference: &'a [[f64; 3]; 8],
    /// Current node coordinates [m].
    pub current: &'a [[f64; 3]; 8],
    /// Local material frame per Gauss point: `frames[q][c]` is column c
    /// (fibre, sheet, normal) as a unit vector in reference coordinates.
    pub frames: &'a [[[f64; 3]; 3]; NQP],
    pub material: &'a Material,
    /// Active fibre tension $T_a$ [Pa] (second Piola-Kirchhoff).
    pub active_tension: f64,
    /// Augmented-Lagrangian pressure multiplier $\hat p_e$ [Pa]: the volumetric
    /// energy becomes $V_e[\hat p_e(\bar J_e - 1) + U(\bar J_e)]$ (0 = pure penalty).
    pub pressure_multiplier: f64,
    /// Explicit dynamics only: nodal velocities [m/s] and the bulk viscosity
    /// coefficients $(b_1, b_2)$. The element pressure gains
    /// $q = b_1\rho c_d L\,\dot\varepsilon_v - \rho\,(b_2 L\,\dot\varepsilon_v)^2\,[\dot\varepsilon_v<0]$
    /// with $\dot\varepsilon_v = \dot{\bar J}_e/\bar J_e$, $L = v_e^{1/3}$ and
    /// $c_d = \sqrt{(K + \tfrac43\mu)/\rho}$ (as Abaqus/Explicit; tension positive).
    /// Not differentiated: no tangent.
    pub velocity: Option<(&'a [[f64; 3]; 8], [f64; 2])>,
    /// Active (free) deformation $\mathbf F_a$ per Gauss point, in the local
    /// frame (row-major); `None` = identity. The law is evaluated on the
    /// elastic part $\mathbf F_e = \mathbf F\mathbf F_a^{-1}$ (see [`active_strain_map`]).
    pub active_strain: Option<&'a [[[f64; 3]; 3]; NQP]>,
    /// Embedded actuator per Gauss point (active strain), if any.
    pub active: Option<&'a [ActivePoint; NQP]>,
    /// The element's [`ReferencePoint`]s computed once for the mesh
    /// ([`reference_points`]); `None` computes them from `reference` and
    /// `frames` (the same bits).
    pub reference_points: Option<&'a [ReferencePoint; NQP]>,
}

/// What a Gauss point needs of the reference configuration, fixed for a
/// mesh: the local-frame gradients $\mathbf G_a = \mathbf R^T\nabla_X N_a$
/// [1/m] and the volume $w\,dV$ [m³] (Gauss weight 1).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ReferencePoint {
    pub local_gradients: [[f64; 3]; 8],
    pub volume_m3: f64,
}

/// The [`ReferencePoint`]s of one element with `reference` node
/// coordinates [m] and local `frames` (see [`ElementInput::frames`]): the
/// arithmetic [`evaluate`] does without them, so caching them changes no
/// result. An explicit solver evaluates every element every step; this
/// saves it the reference Jacobian and the rotation per Gauss point.
pub fn reference_points(
    reference: &[[f64; 3]; 8],
    frames: &[[[f64; 3]; 3]; NQP],
) -> [ReferencePoint; NQP] {
    std::array::from_fn(|q| reference_point(reference, &frames[q], QP_XI[q]).1)
}

/// The global reference gradients $\nabla_X N_a$ and the
/// [`ReferencePoint`] at natural coordinates `xi` with local frame `r`.
#[inline]
fn reference_point(
    reference: &[[f64; 3]; 8],
    r: &[[f64; 3]; 3],
    xi: [f64; 3],
) -> ([[f64; 3]; 8], ReferencePoint) {
    let (g0, det0) = hex8::gradients(reference, xi);
    let mut gl = [[0.0f64; 3]; 8];
    for a in 0..8 {
        for c in 0..3 {
            gl[a][c] = r[c][0] * g0[a][0] + r[c][1] * g0[a][1] + r[c][2] * g0[a][2];
        }
    }
    let point = ReferencePoint {
        local_gradients: gl,
        volume_m3: det0,
    };
    (g0, point)
}

/// Pull-back of the elastic response through an active deformation
/// $\mathbf F = \mathbf F_e\mathbf F_a$ with $\mathbf A = \mathbf F_a^{-1}$, $J_a = \det\mathbf F_a$:
///
/// $$ \mathbf C_e = \mathbf A^T\mathbf C\mathbf A, \quad \delta\boldsymbol\varepsilon_e = \mathbf Q\,\delta\boldsymbol\varepsilon,\quad
///    \mathbf S = J_a\,\mathbf A\mathbf S_e\mathbf A^T = J_a\mathbf Q^T\mathbf S_e,\quad \mathbb C = J_a\,\mathbf Q^T\mathbb C_e\mathbf Q , $$
///
/// in Voigt form (engineering strains); the energy per reference volume is
/// $J_a\Psi(\mathbf C_e)$. Returns $(\mathbf Q, J_a)$.
#[inline]
pub fn active_strain_map(fa: &[[f64; 3]; 3]) -> ([[f64; 6]; 6], f64) {
    let ja = hex8::det3(fa);
    let a = hex8::inv3(fa, ja);
    let mut q = [[0.0; 6]; 6];
    for (ia, &(i, j)) in VOIGT.iter().enumerate() {
        let fac = if i == j { 1.0 } else { 2.0 };
        for (ib, &(k, l)) in VOIGT.iter().enumerate() {
            q[ia][ib] = fac
                * if k == l {
                    a[k][i] * a[k][j]
                } else {
                    0.5 * (a[k][i] * a[l][j] + a[l][i] * a[k][j])
                };
        }
    }
    (q, ja)
}

/// Actuator content of one Gauss point: volume fraction $\phi\in[0,1]$,
/// actuator material, and the free stretches $\lambda_i = 1 + \varepsilon_i$ of
/// $\mathbf F_a$ along the point's local frame columns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActivePoint {
    pub fraction: f64,
    pub stretch: [f64; 3],
    pub material: Material,
}

/// Scalar results of one element evaluation.
#[derive(Debug, Clone, Copy, Default)]
pub struct ElementOutput {
    /// Strain energy [J] (isochoric + volumetric; excludes active work).
    pub energy: f64,
    /// Smallest Gauss-point J.
    pub min_j: f64,
    /// Mean dilatation $\bar J_e$.
    pub mean_dilatation: f64,
    /// Reference volume [m^3].
    pub reference_volume: f64,
}

/// Per-Gauss-point stress state, for post-processing.
#[derive(Debug, Clone, Copy, Default)]
pub struct PointState {
    /// Deformation gradient in global axes, row-major.
    pub f: [[f64; 3]; 3],
    /// Cauchy stress (Voigt, global axes) [Pa], including the element pressure.
    pub cauchy: [f64; 6],
}

/// Evaluates the element. Writes the internal force into `force` (24, node-major)
/// and, when `TANGENT`, the stiffness into `stiffness` (24x24, row = force dof).
/// Returns `None` in `min_j` terms if any J <= 0: the caller checks
/// `output.min_j > 0` before using the force.
#[inline]
pub fn evaluate<const TANGENT: bool>(
    inp: &ElementInput<'_>,
    force: &mut [f64; 24],
    stiffness: &mut [[f64; 24]; 24],
    points: Option<&mut [PointState; NQP]>,
) -> ElementOutput {
    *force = [0.0; 24];
    if TANGENT {
        for r in stiffness.iter_mut() {
            *r = [0.0; 24];
        }
    }
    let mut out = ElementOutput {
        min_j: f64::INFINITY,
        ..Default::default()
    };
    // spatial gradients and J w dV per qp, kept for the volumetric terms
    let mut gsp = [[[0.0f64; 3]; 8]; NQP];
    let mut jw = [0.0f64; NQP];
    let mut vol_ref = 0.0;
    // intermediate (actively deformed, stress-free) volume
    let mut vol_act = 0.0;
    let mut vol_cur = 0.0;
    // volumetric energy U = (J^2 k1 - 2 J k0 + ke) / 2 in the mean dilatation J
    let (mut vol_k0, mut vol_k1, mut vol_ke) = (0.0f64, 0.0f64, 0.0f64);
    let mut dv = [[0.0f64; 3]; 8];
    let mut pts = points;
    for q in 0..NQP {
        // local gradients G_a = R^T g0_a and w dV
        let (rp, g0) = match inp.reference_points {
            Some(all) => (all[q], None),
            None => {
                let (g0, rp) = reference_point(inp.reference, &inp.frames[q], QP_XI[q]);
                (rp, Some(g0))
            }
        };
        let (gl, wdv) = (rp.local_gradients, rp.volume_m3);
        // F (spatial x local)
        let mut f = [[0.0f64; 3]; 3];
        for a in 0..8 {
            let x = inp.current[a];
            for i in 0..3 {
                for c in 0..3 {
                    f[i][c] += x[i] * gl[a][c];
                }
            }
        }
        // global F, for the point states only
        let mut fg = [[0.0f64; 3]; 3];
        if pts.is_some() {
            let g0 = g0.unwrap_or_else(|| hex8::gradients(inp.reference, QP_XI[q]).0);
            for a in 0..8 {
                let x = inp.current[a];
                for i in 0..3 {
                    for c in 0..3 {
                        fg[i][c] += x[i] * g0[a][c];
                    }
                }
            }
        }
        let j = hex8::det3(&f);
        out.min_j = out.min_j.min(j);
        if j <= 0.0 || !j.is_finite() {
            out.min_j = out.min_j.min(0.0);
            continue;
        }
        let finv = hex8::inv3(&f, j);
        // spatial gradients g_a = F^{-T} G_a
        for a in 0..8 {
            for i in 0..3 {
                gsp[q][a][i] =
                    finv[0][i] * gl[a][0] + finv[1][i] * gl[a][1] + finv[2][i] * gl[a][2];
            }
        }
        jw[q] = j * wdv;
        vol_ref += wdv;
        vol_cur += j * wdv;
        for a in 0..8 {
            for i in 0..3 {
                dv[a][i] += j * wdv * gsp[q][a][i];
            }
        }
        // C = F^T F (local)
        let c: [f64; 6] = std::array::from_fn(|k| {
            let (p, s) = VOIGT[k];
            f[0][p] * f[0][s] + f[1][p] * f[1][s] + f[2][p] * f[2][s]
        });
        let (mut resp, ja_m) = if let Some(fa) = inp.active_strain {
            let (qm, ja) = active_strain_map(&fa[q]);
            // C_e = A^T C A with A = F_a^{-1}
            let am = hex8::inv3(&fa[q], ja);
            let cm = [[c[0], c[3], c[5]], [c[3], c[1], c[4]], [c[5], c[4], c[2]]];
            let ce: [f64; 6] = std::array::from_fn(|r| {
                let (i, jj) = VOIGT[r];
                let mut acc = 0.0;
                for k2 in 0..3 {
                    for l2 in 0..3 {
                        acc += am[k2][i] * cm[k2][l2] * am[l2][jj];
                    }
                }
                acc
            });
            let re = inp.material.law.isochoric_response(&ce, j / ja, TANGENT);
            let mut st = [0.0; 6];
            let mut dd = [[0.0; 6]; 6];
            for m in 0..6 {
                for r in 0..6 {
                    st[m] += ja * qm[r][m] * re.stress[r];
                }
            }
            if TANGENT {
                let mut dq = [[0.0; 6]; 6];
                for r in 0..6 {
                    for m in 0..6 {
                        for t in 0..6 {
                            dq[r][m] += re.tangent[r][t] * qm[t][m];
                        }
                    }
                }
                for m in 0..6 {
                    for n in 0..6 {
                        for r in 0..6 {
                            dd[m][n] += ja * qm[r][m] * dq[r][n];
                        }
                    }
                }
            }
            (
                crate::material::IsoResponse {
                    energy: ja * re.energy,
                    stress: st,
                    tangent: dd,
                },
                ja,
            )
        } else {
            (inp.material.law.isochoric_response(&c, j, TANGENT), 1.0)
        };
        vol_act += ja_m * wdv;
        let km = inp.material.bulk_modulus;
        // volumetric energy per phase: w ja K/2 (J/ja - 1)^2 with J = v/V_ref
        match inp.active.map(|a| &a[q]).filter(|a| a.fraction > 0.0) {
            Some(ap) => {
                let ja = mix_active_point(ap, &c, j, TANGENT, &mut resp);
                let (phi, ka) = (ap.fraction, ap.material.bulk_modulus);
                vol_k0 += wdv * ((1.0 - phi) * km + phi * ka);
                vol_k1 += wdv * ((1.0 - phi) * km / ja_m + phi * ka / ja);
                vol_ke += wdv * ((1.0 - phi) * km * ja_m + phi * ka * ja);
            }
            None => {
                vol_k0 += wdv * km;
                vol_k1 += wdv * km / ja_m;
                vol_ke += wdv * km * ja_m;
            }
        }
        out.energy += resp.energy * wdv;
        let mut s = resp.stress;
        s[0] += inp.active_tension;
        let sm = [[s[0], s[3], s[5]], [s[3], s[1], s[4]], [s[5], s[4], s[2]]];
        // FS (spatial x local)
        let mut fs = [[0.0f64; 3]; 3];
        for i in 0..3 {
            for k in 0..3 {
                fs[i][k] = f[i][0] * sm[0][k] + f[i][1] * sm[1][k] + f[i][2] * sm[2][k];
            }
        }
        for a in 0..8 {
            for i in 0..3 {
                force[3 * a + i] +=
                    (fs[i][0] * gl[a][0] + fs[i][1] * gl[a][1] + fs[i][2] * gl[a][2]) * wdv;
            }
        }
        if let Some(p) = pts.as_deref_mut() {
            // sigma_iso = F S F^T / J (the element pressure is added below)
            let mut sig = [0.0; 6];
            for (k, &(i, l)) in VOIGT.iter().enumerate() {
                sig[k] = (fs[i][0] * f[l][0] + fs[i][1] * f[l][1] + fs[i][2] * f[l][2]) / j;
            }
            p[q] = PointState { f: fg, cauchy: sig };
        }
        if TANGENT {
            // B_a (6x3): row k of dE (engineering) per unit dx_a,i
            let mut b = [[[0.0f64; 3]; 6]; 8];
            for a in 0..8 {
                let g = gl[a];
                for i in 0..3 {
                    b[a][0][i] = f[i][0] * g[0];
                    b[a][1][i] = f[i][1] * g[1];
                    b[a][2][i] = f[i][2] * g[2];
                    b[a][3][i] = f[i][0] * g[1] + f[i][1] * g[0];
                    b[a][4][i] = f[i][1] * g[2] + f[i][2] * g[1];
                    b[a][5][i] = f[i][0] * g[2] + f[i][2] * g[0];
                }
            }
            let d = &resp.tangent;
            // the element tangent is symmetric: blocks a <= b only, mirrored below
            for bb in 0..8 {
                // DB_b = D B_b (6x3)
                let mut db = [[0.0f64; 3]; 6];
                for k in 0..6 {
                    for j2 in 0..3 {
                        let mut acc = 0.0;
                        for m in 0..6 {
                            acc += d[k][m] * b[bb][m][j2];
                        }
                        db[k][j2] = acc * wdv;
                    }
                }
                let sg: [f64; 3] = std::array::from_fn(|k| {
                    sm[k][0] * gl[bb][0] + sm[k][1] * gl[bb][1] + sm[k][2] * gl[bb][2]
                });
                for a in 0..=bb {
                    let geo = (gl[a][0] * sg[0] + gl[a][1] * sg[1] + gl[a][2] * sg[2]) * wdv;
                    for i in 0..3 {
                        let row = &mut stiffness[3 * a + i];
                        for j2 in 0..3 {
                            let mut acc = 0.0;
                            for k in 0..6 {
                                acc += b[a][k][i] * db[k][j2];
                            }
                            row[3 * bb + j2] += acc;
                        }
                        row[3 * bb + i] += geo;
                    }
                }
            }
        }
    }
    out.reference_volume = vol_ref;
    if out.min_j <= 0.0 {
        out.mean_dilatation = 0.0;
        return out;
    }
    let jbar = vol_cur / vol_ref;
    // reported: the elastic volume ratio v / V_act of the matrix's active state
    out.mean_dilatation = vol_cur / vol_act;
    // U'(J) / V_e; without actuators U = V_e K (J - 1)^2 / 2 and this is K (J - 1);
    // k = U''(J) / V_e is the element's effective bulk modulus
    let k = vol_k1 / vol_ref;
    let mut p = inp.pressure_multiplier + (jbar * vol_k1 - vol_k0) / vol_ref;
    if let Some((vel, [b1, b2])) = inp.velocity {
        let mut dvdt = 0.0;
        for a in 0..8 {
            dvdt += dv[a][0] * vel[a][0] + dv[a][1] * vel[a][1] + dv[a][2] * vel[a][2];
        }
        let rate = dvdt / vol_cur;
        let rho = inp.material.density;
        let len = vol_cur.cbrt();
        let cd = ((k + 4.0 / 3.0 * inp.material.shear_modulus()) / rho).sqrt();
        p += b1 * rho * cd * len * rate;
        if rate < 0.0 {
            p -= rho * (b2 * len * rate).powi(2);
        }
    }
    // multiplier energy p_hat (v - V_act): its gradient is p_hat dv
    out.energy += inp.pressure_multiplier * (vol_cur - vol_act)
        + 0.5 * (jbar * jbar * vol_k1 - 2.0 * jbar * vol_k0 + vol_ke);
    for a in 0..8 {
        for i in 0..3 {
            force[3 * a + i] += p * dv[a][i];
        }
    }
    if let Some(pp) = pts {
        for st in pp.iter_mut() {
            st.cauchy[0] += p;
            st.cauchy[1] += p;
            st.cauchy[2] += p;
        }
    }
    if TANGENT {
        let kv = vol_k1 / (vol_ref * vol_ref);
        for bb in 0..8 {
            for a in 0..=bb {
                // sum_qp J w (g_a (x) g_b - g_b (x) g_a): antisymmetric in (i, j)
                let mut m = [0.0f64; 3];
                for (k, &(i, j2)) in [(0usize, 1usize), (0, 2), (1, 2)].iter().enumerate() {
                    for q in 0..NQP {
                        m[k] +=
                            jw[q] * (gsp[q][a][i] * gsp[q][bb][j2] - gsp[q][a][j2] * gsp[q][bb][i]);
                    }
                }
                let geo = [[0.0, m[0], m[1]], [-m[0], 0.0, m[2]], [-m[1], -m[2], 0.0]];
                for i in 0..3 {
                    let row = &mut stiffness[3 * a + i];
                    for j2 in 0..3 {
                        row[3 * bb + j2] += kv * dv[a][i] * dv[bb][j2] + p * geo[i][j2];
                    }
                }
            }
        }
        // mirror the blocks a < b into b > a
        for r in 0..24 {
            for c in 0..r {
                if r / 3 != c / 3 {
                    stiffness[r][c] = stiffness[c][r];
                }
            }
        }
    }
    out
}

/// Mixes the actuator phase of Gauss point `ap` into the matrix response
/// `resp` (see the module docs) and returns $J_a$.
#[inline(always)]
fn mix_active_point(
    ap: &ActivePoint,
    c: &[f64; 6],
    j: f64,
    tangent: bool,
    resp: &mut crate::material::IsoResponse,
) -> f64 {
    let l = ap.stretch;
    let ja = l[0] * l[1] * l[2];
    // 1 / (lambda_I lambda_J) per Voigt component
    let w: [f64; 6] = std::array::from_fn(|k| {
        let (p, q) = VOIGT[k];
        1.0 / (l[p] * l[q])
    });
    let ce: [f64; 6] = std::array::from_fn(|k| c[k] * w[k]);
    let ra = ap.material.law.isochoric_response(&ce, j / ja, tangent);
    let phi = ap.fraction;
    resp.energy = (1.0 - phi) * resp.energy + phi * ja * ra.energy;
    for k in 0..6 {
        resp.stress[k] = (1.0 - phi) * resp.stress[k] + phi * ja * ra.stress[k] * w[k];
    }
    if tangent {
        for a in 0..6 {
            for b in 0..6 {
                resp.tangent[a][b] =
                    (1.0 - phi) * resp.tangent[a][b] + phi * ja * ra.tangent[a][b] * w[a] * w[b];
            }
        }
    }
    ja
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::MaterialSpec;

    fn element() -> ([[f64; 3]; 8], [[f64; 3]; 8]) {
        let x0: [[f64; 3]; 8] = std::array::from_fn(|a| {
            let p = hex8::NODE_XI[a];
            [
                0.5 * p[0] + 0.05 * p[1] * p[2],
                0.4 * p[1] + 0.03 * p[0],
                0.6 * p[2] + 0.02 * p[0] * p[1],
            ]
        });
        let x: [[f64; 3]; 8] = std::array::from_fn(|a| {
            let p = x0[a];
            [
                1.1 * p[0] + 0.1 * p[1] + 0.02 * p[2] * p[2],
                0.9 * p[1] + 0.05 * p[2],
                1.05 * p[2] - 0.04 * p[0] + 0.03 * p[1] * p[0],
            ]
        });
        (x0, x)
    }

    fn frames() -> [[[f64; 3]; 3]; NQP] {
        let t: f64 = 0.4;
        let f = [t.cos(), t.sin(), 0.0];
        let s = [-t.sin(), t.cos(), 0.0];
        [[f, s, [0.0, 0.0, 1.0]]; NQP]
    }

    fn check(spec: MaterialSpec, ta: f64) {
        check_with(spec, ta, None);
    }

    fn check_with(spec: MaterialSpec, ta: f64, fa: Option<&[[[f64; 3]; 3]; NQP]>) {
        let m = spec.validate().unwrap();
        let (x0, x) = element();
        let fr = frames();
        let inp = ElementInput {
            active_strain: fa,
            reference: &x0,
            current: &x,
            frames: &fr,
            material: &m,
            active_tension: ta,
            pressure_multiplier: 0.0,
            velocity: None,
            active: None,
            reference_points: None,
        };
        let mut f = [0.0; 24];
        let mut k = [[0.0; 24]; 24];
        let mut states = [PointState::default(); NQP];
        let out = evaluate::<true>(&inp, &mut f, &mut k, Some(&mut states));
        assert!(out.min_j > 0.0);
        // the reference data cached per mesh give the same bits
        let cached = reference_points(&x0, &fr);
        let (mut fc, mut kc) = ([0.0; 24], [[0.0; 24]; 24]);
        let mut states_c = [PointState::default(); NQP];
        let with_cache = ElementInput {
            reference_points: Some(&cached),
            ..inp
        };
        let out_c = evaluate::<true>(&with_cache, &mut fc, &mut kc, Some(&mut states_c));
        assert_eq!((f, k, out.energy), (fc, kc, out_c.energy));
        for (a, b) in states.iter().zip(&states_c) {
            assert_eq!((a.f, a.cauchy), (b.f, b.cauchy));
        }
        let h = 1e-7;
        let mut kscale = 0.0f64;
        for r in &k {
            for v in r {
                kscale = kscale.max(v.abs());
            }
        }
        for b in 0..8 {
            for j in 0..3 {
                let mut xp = x;
                xp[b][j] += h;
                let mut xm = x;
                xm[b][j] -= h;
                let (mut fp, mut fm) = ([0.0; 24], [0.0; 24]);
                let mut kd = [[0.0; 24]; 24];
                let op = evaluate::<false>(
                    &ElementInput {
                        current: &xp,
                        ..inp
                    },
                    &mut fp,
                    &mut kd,
                    None,
                );
                let om = evaluate::<false>(
                    &ElementInput {
                        current: &xm,
                        ..inp
                    },
                    &mut fm,
                    &mut kd,
                    None,
                );
                if ta == 0.0 {
                    // force = dEnergy/dx
                    let fd = (op.energy - om.energy) / (2.0 * h);
                    assert!(
                        (fd - f[3 * b + j]).abs() < 1e-6 * kscale,
                        "force {b},{j}: {fd} vs {}",
                        f[3 * b + j]
                    );
                }
                for r in 0..24 {
                    let fd = (fp[r] - fm[r]) / (2.0 * h);
                    assert!(
                        (fd - k[r][3 * b + j]).abs() < 1e-6 * kscale,
                        "K[{r}][{}]: {fd} vs {}",
                        3 * b + j,
                        k[r][3 * b + j]
                    );
                }
            }
        }
    }

    #[test]
    fn neo_hookean_element_tangent_is_derivative_of_force() {
        check(
            MaterialSpec::NeoHookeanAbaqus {
                c10_pa: 11333.3,
                d1_per_pa: 1.96e-6,
                density_kg_m3: 1070.0,
            },
            0.0,
        );
    }

    #[test]
    fn guccione_element_with_active_tension_tangent_is_derivative_of_force() {
        let g = MaterialSpec::Guccione {
            c_pa: 2000.0,
            b_f: 8.0,
            b_t: 2.0,
            b_fs: 4.0,
            bulk_modulus_pa: 2e6,
            density_kg_m3: 1000.0,
        };
        check(g, 0.0);
        check(g, 6.0e4);
    }

    #[test]
    fn active_strain_element_tangent_is_derivative_of_force() {
        // a general (non-symmetric) active deformation, varying per Gauss point
        let fa: [[[f64; 3]; 3]; NQP] = std::array::from_fn(|q| {
            let t = 0.01 * q as f64;
            [
                [0.85 + t, 0.05, 0.0],
                [-0.02, 1.08, 0.03],
                [0.01, 0.0, 1.1 - t],
            ]
        });
        check_with(
            MaterialSpec::NeoHookeanAbaqus {
                c10_pa: 11333.3,
                d1_per_pa: 1.96e-6,
                density_kg_m3: 1070.0,
            },
            0.0,
            Some(&fa),
        );
        let g = MaterialSpec::Guccione {
            c_pa: 2000.0,
            b_f: 8.0,
            b_t: 2.0,
            b_fs: 4.0,
            bulk_modulus_pa: 2e5,
            density_kg_m3: 1000.0,
        };
        check_with(g, 0.0, Some(&fa));
    }

    #[test]
    fn active_strain_map_is_identity_for_identity() {
        let (q, ja) = active_strain_map(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        assert_eq!(ja, 1.0);
        for i in 0..6 {
            for j in 0..6 {
                assert!((q[i][j] - if i == j { 1.0 } else { 0.0 }).abs() < 1e-15);
            }
        }
    }
}
