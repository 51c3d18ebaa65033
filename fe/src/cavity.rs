//! The LV fluid cavity: volume, and the blocked (hydrostatic) mode.
//!
//! The cavity is bounded by the endocardial facets and closed by the basal
//! cap, the plane $z = z_{cap}$. With the facets oriented into the cavity,
//!
//! $$ V(\mathbf x) = -\tfrac13\sum_{f}\sum_{a}(\mathbf x_a - \mathbf o)\cdot\mathbf n_a, \qquad
//!    \mathbf n_a = \int_f N_a\,\mathbf n\,da, \quad \mathbf o = (0, 0, z_{cap}), $$
//!
//! exact for bilinear facets ([`crate::mesh::Mesh::cavity_volume`]); the flat cap contributes
//! nothing because $\mathbf o$ lies in it (if the rim leaves the plane, the cap is the
//! cone from $\mathbf o$ to the rim). Then $\partial V/\partial\mathbf x_a = -\mathbf n_a$.
//!
//! Modes:
//! - **no load**: $p = 0$; $\Delta LVV = (V_0 - V)/V_0$ (a reduction is positive);
//! - **blocked**: an enclosed fluid of bulk modulus $K$ (seed 001: 2.4 MPa),
//!   $p = -K\,(V - V_0)/V_0$, acting as a follower pressure. Its energy
//!   $\Pi = \frac{K}{2V_0}(V-V_0)^2$ adds to the residual $p\,\mathbf n_a$ and to the tangent
//!   the follower-pressure stiffness at $p$ plus the dense rank-one term
//!   $\frac{K}{V_0}\,\mathbf N\mathbf N^T$ ($\mathbf N$ = the assembled $\mathbf n_a$), which the static solver
//!   applies by the Sherman-Morrison formula with one factorization:
//!   $(\mathbf A + c\,\mathbf N\mathbf N^T)^{-1}\mathbf b = \mathbf y - c\,\mathbf z\,\frac{\mathbf N\cdot\mathbf y}{1 + c\,\mathbf N\cdot\mathbf z}$,
//!   $\mathbf A\mathbf y = \mathbf b$, $\mathbf A\mathbf z = \mathbf N$;
//! - **prescribed pressure**: a [`crate::model::Load::Pressure`] on the endocardium.

use crate::assembly::global::Pattern;
use crate::element::quad4;
use crate::error::{FeError, check_finite, check_positive};
use crate::model::Model;

/// Pascal per mmHg.
pub const PA_PER_MMHG: f64 = 133.322_387_415;

/// A blocked cavity: facets (oriented into the cavity), cap height, fluid
/// bulk modulus [Pa] and the reference (undeformed) volume [m^3].
#[derive(Debug, Clone, PartialEq)]
pub struct BlockedCavity {
    pub faces: Vec<[usize; 4]>,
    pub z_cap_m: f64,
    pub bulk_modulus_pa: f64,
    pub reference_volume_m3: f64,
}

/// Cavity volume [m^3] of facets `faces` closed at `z_cap` in configuration `x`.
pub fn volume(faces: &[[usize; 4]], x: &[[f64; 3]], z_cap: f64) -> f64 {
    let mut v = 0.0;
    for f in faces {
        let p: [[f64; 3]; 4] = std::array::from_fn(|a| {
            let q = x[f[a]];
            [q[0], q[1], q[2] - z_cap]
        });
        let na = quad4::nodal_area_vectors(&p);
        for a in 0..4 {
            v += p[a][0] * na[a][0] + p[a][1] * na[a][1] + p[a][2] * na[a][2];
        }
    }
    -v / 3.0
}

impl Model {
    /// Encloses the cavity bounded by surface set `surface` and the plane
    /// `z_cap_m` with a hydrostatic fluid of bulk modulus `bulk_modulus_pa`
    /// (blocked outlet). Build the static solver after calling this.
    pub fn set_blocked_cavity(
        &mut self,
        surface: &str,
        z_cap_m: f64,
        bulk_modulus_pa: f64,
    ) -> Result<(), FeError> {
        check_finite("z_cap_m", z_cap_m)?;
        check_positive("bulk_modulus_pa", bulk_modulus_pa)?;
        let faces = self.mesh.surface_set(surface)?.to_vec();
        let v0 = volume(&faces, &self.mesh.nodes, z_cap_m);
        if v0.is_nan() || v0 <= 0.0 {
            return Err(FeError::InvalidParameter {
                name: "cavity reference volume [m^3] (surface orientation?)",
                value: v0,
                allowed: "> 0 (facets must point into the cavity)",
            });
        }
        self.blocked_cavity = Some(BlockedCavity {
            faces,
            z_cap_m,
            bulk_modulus_pa,
            reference_volume_m3: v0,
        });
        Ok(())
    }

    /// The blocked cavity, if any.
    pub fn blocked_cavity(&self) -> Option<&BlockedCavity> {
        self.blocked_cavity.as_ref()
    }
}

impl BlockedCavity {
    /// Fluid pressure [Pa] at cavity volume `v` [m^3].
    pub fn pressure(&self, v: f64) -> f64 {
        -self.bulk_modulus_pa * (v - self.reference_volume_m3) / self.reference_volume_m3
    }
}

/// Scatter tables and scratch of the blocked cavity for one pattern.
#[derive(Debug, Clone)]
pub struct CavityWork {
    offsets: Vec<[u32; 16]>,
    /// Assembled $\mathbf N$ on free dofs (zero on constrained ones).
    pub n_vec: Vec<f64>,
    /// Scratch: $\mathbf A^{-1}\mathbf N$.
    pub z: Vec<f64>,
    /// $K/V_0$ [Pa/m^3].
    pub c: f64,
}

impl CavityWork {
    pub fn new(model: &Model, pat: &Pattern) -> Option<Self> {
        let cav = model.blocked_cavity.as_ref()?;
        let off = |a: usize, b: usize| -> u32 {
            let col = 3 * b;
            let (s, e) = (pat.col_ptr[col] as usize, pat.col_ptr[col + 1] as usize);
            let pos = pat.row_idx[s..e]
                .binary_search(&(3 * a as u32))
                .expect("facet nodes share an element");
            pos as u32
        };
        let offsets = cav
            .faces
            .iter()
            .map(|f| std::array::from_fn(|ab| off(f[ab / 4], f[ab % 4])))
            .collect();
        Some(Self {
            offsets,
            n_vec: vec![0.0; pat.n],
            z: vec![0.0; pat.n],
            c: cav.bulk_modulus_pa / cav.reference_volume_m3,
        })
    }

    /// Adds the cavity pressure forces to `residual` (free dofs only) and,
    /// when `TANGENT`, the follower-pressure stiffness to `values` and
    /// $\mathbf N$ to `self.n_vec`. Returns (volume [m^3], pressure [Pa]).
    pub fn add<const TANGENT: bool>(
        &mut self,
        model: &Model,
        pat: &Pattern,
        x: &[[f64; 3]],
        values: &mut [f64],
        residual: &mut [f64],
    ) -> (f64, f64) {
        let cav = model
            .blocked_cavity
            .as_ref()
            .expect("work built for a blocked cavity");
        let v = volume(&cav.faces, x, cav.z_cap_m);
        let p = cav.pressure(v);
        if TANGENT {
            self.n_vec.iter_mut().for_each(|a| *a = 0.0);
        }
        for (fi, face) in cav.faces.iter().enumerate() {
            let xf: [[f64; 3]; 4] = std::array::from_fn(|a| x[face[a]]);
            let mut f = [0.0; 12];
            let mut k = [[0.0; 12]; 12];
            quad4::pressure_load(&xf, p, &mut f, if TANGENT { Some(&mut k) } else { None });
            for a in 0..4 {
                for i in 0..3 {
                    let d = 3 * face[a] + i;
                    if !pat.constrained[d] {
                        residual[d] -= f[3 * a + i];
                    }
                }
            }
            if TANGENT {
                let na = quad4::nodal_area_vectors(&xf);
                for (a, nv) in na.iter().enumerate() {
                    for (i, v) in nv.iter().enumerate() {
                        let d = 3 * face[a] + i;
                        if !pat.constrained[d] {
                            self.n_vec[d] += v;
                        }
                    }
                }
                let offs = &self.offsets[fi];
                for b in 0..4 {
                    for c in 0..3 {
                        let col = 3 * face[b] + c;
                        if pat.constrained[col] {
                            continue;
                        }
                        let base = pat.col_ptr[col] as usize;
                        for a in 0..4 {
                            let pos = base + offs[4 * a + b] as usize;
                            for rr in 0..3 {
                                if !pat.constrained[3 * face[a] + rr] {
                                    values[pos + rr] -= k[3 * a + rr][3 * b + c];
                                }
                            }
                        }
                    }
                }
            }
        }
        (v, p)
    }

    /// Sherman-Morrison update: on entry `y` = $\mathbf A^{-1}\mathbf b$ and `self.z` =
    /// $\mathbf A^{-1}\mathbf N$; on exit `y` = $(\mathbf A + c\mathbf N\mathbf N^T)^{-1}\mathbf b$.
    pub fn rank_one_correct(&self, y: &mut [f64]) {
        let ny: f64 = self.n_vec.iter().zip(y.iter()).map(|(a, b)| a * b).sum();
        let nz: f64 = self.n_vec.iter().zip(&self.z).map(|(a, b)| a * b).sum();
        let w = self.c * ny / (1.0 + self.c * nz);
        for (yi, zi) in y.iter_mut().zip(&self.z) {
            *yi -= w * zi;
        }
    }
}
