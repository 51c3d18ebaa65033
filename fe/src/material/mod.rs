//! Constitutive laws, in decoupled (isochoric + volumetric) form.
//!
//! Every law is written as
//!
//! $$ \Psi(\mathbf C) = \Psi_{iso}(\bar{\mathbf C}) + U(J), \qquad
//!    \bar{\mathbf C} = J^{-2/3}\mathbf C, \qquad U(J) = \tfrac{K}{2}(J-1)^2 = \tfrac{1}{D_1}(J-1)^2 , $$
//!
//! which is Abaqus's form ($K = 2/D_1$). The element ([`crate::element::hex8`])
//! evaluates $U$ with the element's mean dilatation; this module gives the
//! isochoric second Piola-Kirchhoff stress $\mathbf S_{iso}$ and its material
//! tangent $\mathbb C_{iso} = 2\,\partial \mathbf S_{iso}/\partial \mathbf C$ at a quadrature point,
//! from the law's $\bar{\mathbf S} = 2\,\partial\Psi_{iso}/\partial\bar{\mathbf C}$ and
//! $\bar{\mathbb C} = 4\,\partial^2\Psi_{iso}/\partial\bar{\mathbf C}^2$ (Holzapfel 2000, eqs. 6.155, 6.168):
//!
//! $$ \mathbf S_{iso} = J^{-2/3}\,\mathrm{Dev}\,\bar{\mathbf S}, \qquad
//!    \mathrm{Dev}(\cdot) = (\cdot) - \tfrac13[(\cdot):\mathbf C]\,\mathbf C^{-1}, $$
//! $$ \mathbb C_{iso} = \mathbb P : J^{-4/3}\bar{\mathbb C} : \mathbb P^T
//!    + \tfrac23 (J^{-2/3}\bar{\mathbf S}:\mathbf C)\, \tilde{\mathbb P}
//!    - \tfrac23 (\mathbf C^{-1}\otimes \mathbf S_{iso} + \mathbf S_{iso}\otimes\mathbf C^{-1}), $$
//!
//! with $\mathbb P = \mathbb I - \tfrac13 \mathbf C^{-1}\otimes\mathbf C$ and
//! $\tilde{\mathbb P} = \mathbf C^{-1}\odot\mathbf C^{-1} - \tfrac13\mathbf C^{-1}\otimes\mathbf C^{-1}$.
//!
//! All tensors are in the quadrature point's local material frame
//! (fibre, sheet, normal), so anisotropic laws need no tensor rotation.
//! Voigt order: 11, 22, 33, 12, 23, 13; stresses carry tensor shear
//! components, strains engineering shear (twice the tensor component).
//!
//! Active stress along the fibres ([`crate::model::Load::ActiveTension`]) adds
//! $T_a\,\mathbf f_0\otimes\mathbf f_0$ to $\mathbf S$ (Land et al. 2015, eq. 3); it has no material
//! tangent. Active strain ($\mathbf F = \mathbf F_e\mathbf F_a$) is the next issue's: the law
//! evaluation takes $\mathbf C$ in the local frame, so evaluating it at
//! $\mathbf C_e = \mathbf F_a^{-T}\mathbf C\mathbf F_a^{-1}$ and pulling back is the extension point
//! ([`IsoLaw::isochoric_response`] is the single entry).

pub mod guccione;
pub mod neo_hookean;

use crate::error::{FeError, check_poisson_ratio, check_positive, check_range};

pub use guccione::Guccione;
pub use neo_hookean::NeoHookean;

/// Symmetric tensor in Voigt form.
pub type Voigt = [f64; 6];
/// Fourth-order tensor with minor and major symmetries in Voigt form.
pub type Tangent = [[f64; 6]; 6];

/// Voigt index pairs.
pub const VOIGT: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (0, 2)];

/// The isochoric part of a law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IsoLaw {
    NeoHookean(NeoHookean),
    Guccione(Guccione),
}

/// A validated material: isochoric law, bulk modulus and density.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    pub law: IsoLaw,
    /// Bulk modulus K [Pa] of $U(J) = \tfrac K2 (J-1)^2$.
    pub bulk_modulus: f64,
    /// Reference mass density [kg/m^3].
    pub density: f64,
}

/// Material parameters as given by a user (SI units). [`MaterialSpec::validate`]
/// turns them into a [`Material`] or names the offending parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MaterialSpec {
    /// Abaqus compressible neo-Hookean:
    /// $\Psi = C_{10}(\bar I_1 - 3) + \frac{1}{D_1}(J-1)^2$.
    NeoHookeanAbaqus {
        /// $C_{10}$ [Pa] (= mu/2), > 0.
        c10_pa: f64,
        /// $D_1$ [1/Pa] (= 2/K), > 0.
        d1_per_pa: f64,
        density_kg_m3: f64,
    },
    /// Neo-Hookean from the small-strain constants, used for the
    /// "linear elastic" actuators and restraints: $\mu = E/(2(1+\nu))$,
    /// $K = E/(3(1-2\nu))$. Chosen over St Venant-Kirchhoff because it stays
    /// stable in compression (SVK softens and loses ellipticity at about
    /// 42 % compressive strain) and coincides with Hooke's law at small strain.
    NeoHookeanFromYoungs {
        youngs_modulus_pa: f64,
        /// Poisson's ratio, in (-1, 0.5).
        poisson_ratio: f64,
        density_kg_m3: f64,
    },
    /// Transversely isotropic Guccione law, nearly incompressible through a
    /// penalty bulk modulus (see [`Guccione`]).
    Guccione {
        c_pa: f64,
        b_f: f64,
        b_t: f64,
        b_fs: f64,
        /// Penalty bulk modulus [Pa]; Land 2015 is incompressible: use
        /// K >= 1000 C (the validation reports the sensitivity).
        bulk_modulus_pa: f64,
        density_kg_m3: f64,
    },
}

impl MaterialSpec {
    /// Checks every parameter and returns the material.
    pub fn validate(&self) -> Result<Material, FeError> {
        match *self {
            MaterialSpec::NeoHookeanAbaqus {
                c10_pa,
                d1_per_pa,
                density_kg_m3,
            } => {
                check_positive("c10_pa", c10_pa)?;
                check_positive("d1_per_pa", d1_per_pa)?;
                check_positive("density_kg_m3", density_kg_m3)?;
                Ok(Material {
                    law: IsoLaw::NeoHookean(NeoHookean { c10: c10_pa }),
                    bulk_modulus: 2.0 / d1_per_pa,
                    density: density_kg_m3,
                })
            }
            MaterialSpec::NeoHookeanFromYoungs {
                youngs_modulus_pa,
                poisson_ratio,
                density_kg_m3,
            } => {
                check_positive("youngs_modulus_pa", youngs_modulus_pa)?;
                check_poisson_ratio("poisson_ratio", poisson_ratio)?;
                check_positive("density_kg_m3", density_kg_m3)?;
                let mu = youngs_modulus_pa / (2.0 * (1.0 + poisson_ratio));
                let k = youngs_modulus_pa / (3.0 * (1.0 - 2.0 * poisson_ratio));
                Ok(Material {
                    law: IsoLaw::NeoHookean(NeoHookean { c10: 0.5 * mu }),
                    bulk_modulus: k,
                    density: density_kg_m3,
                })
            }
            MaterialSpec::Guccione {
                c_pa,
                b_f,
                b_t,
                b_fs,
                bulk_modulus_pa,
                density_kg_m3,
            } => {
                check_positive("c_pa", c_pa)?;
                check_range("b_f", b_f, 0.0, 1e4, true, true, "in [0, 1e4]")?;
                check_range("b_t", b_t, 0.0, 1e4, true, true, "in [0, 1e4]")?;
                check_range("b_fs", b_fs, 0.0, 1e4, true, true, "in [0, 1e4]")?;
                check_positive("bulk_modulus_pa", bulk_modulus_pa)?;
                check_positive("density_kg_m3", density_kg_m3)?;
                Ok(Material {
                    law: IsoLaw::Guccione(Guccione {
                        c: c_pa,
                        b_f,
                        b_t,
                        b_fs,
                    }),
                    bulk_modulus: bulk_modulus_pa,
                    density: density_kg_m3,
                })
            }
        }
    }
}

impl Material {
    /// Small-strain shear modulus [Pa] (for wave speeds and stable time steps).
    pub fn shear_modulus(&self) -> f64 {
        match self.law {
            IsoLaw::NeoHookean(m) => 2.0 * m.c10,
            // Guccione at E = 0: S = C diag(b) E, shear modulus in the
            // stiffest direction is C * max(b_f, b_t, b_fs)
            IsoLaw::Guccione(m) => m.c * m.b_f.max(m.b_t).max(m.b_fs),
        }
    }
}

/// Isochoric response at a point: energy, stress, tangent (all local frame).
#[derive(Debug, Clone, Copy)]
pub struct IsoResponse {
    /// $\Psi_{iso}$ [J/m^3]
    pub energy: f64,
    /// $\mathbf S_{iso}$ [Pa]
    pub stress: Voigt,
    /// $\mathbb C_{iso}$ [Pa]
    pub tangent: Tangent,
}

impl IsoLaw {
    /// $\Psi_{iso}$, $\bar{\mathbf S}$ and (if `tangent`) $\bar{\mathbb C}$ at $\bar{\mathbf C}$.
    #[inline(always)]
    fn bar_response(&self, cbar: &Voigt, tangent: bool) -> (f64, Voigt, Tangent) {
        match self {
            IsoLaw::NeoHookean(m) => m.bar_response(cbar, tangent),
            IsoLaw::Guccione(m) => m.bar_response(cbar, tangent),
        }
    }

    /// $\Psi_{iso}$, $\mathbf S_{iso}$, $\mathbb C_{iso}$ at the right Cauchy-Green tensor `c`
    /// (Voigt, tensor components) with $J = \det\mathbf F$ = `j` > 0.
    // always inlined: with a constant `tangent` = false the 6 x 6 tangent
    // is never built or copied (it was a tenth of an explicit FE step)
    #[inline(always)]
    pub fn isochoric_response(&self, c: &Voigt, j: f64, tangent: bool) -> IsoResponse {
        let j23 = isochoric_factor(j);
        let cbar: Voigt = std::array::from_fn(|i| j23 * c[i]);
        let (energy, sbar, dbar) = self.bar_response(&cbar, tangent);
        let ci = sym_inverse(c);
        // S:C with tensor components (shear twice)
        let ddot = |a: &Voigt, b: &Voigt| {
            a[0] * b[0]
                + a[1] * b[1]
                + a[2] * b[2]
                + 2.0 * (a[3] * b[3] + a[4] * b[4] + a[5] * b[5])
        };
        let tr = j23 * ddot(&sbar, c);
        let mut s = [0.0; 6];
        for i in 0..6 {
            s[i] = j23 * sbar[i] - tr / 3.0 * ci[i];
        }
        let mut d = [[0.0; 6]; 6];
        if tangent {
            let j43 = j23 * j23;
            // strain-like C (engineering shear) for contraction with a tangent
            let cs = [c[0], c[1], c[2], 2.0 * c[3], 2.0 * c[4], 2.0 * c[5]];
            let mut g = [0.0; 6];
            for i in 0..6 {
                for k in 0..6 {
                    g[i] += j43 * dbar[i][k] * cs[k];
                }
            }
            let cgc: f64 = (0..6).map(|k| cs[k] * g[k]).sum();
            for a in 0..6 {
                let (i, jj) = VOIGT[a];
                for b in 0..6 {
                    let (k, l) = VOIGT[b];
                    let odot = 0.5
                        * (cinv(&ci, i, k) * cinv(&ci, jj, l) + cinv(&ci, i, l) * cinv(&ci, jj, k));
                    d[a][b] = j43 * dbar[a][b] - (ci[a] * g[b] + g[a] * ci[b]) / 3.0
                        + cgc / 9.0 * ci[a] * ci[b]
                        + 2.0 / 3.0 * tr * (odot - ci[a] * ci[b] / 3.0)
                        - 2.0 / 3.0 * (ci[a] * s[b] + s[a] * ci[b]);
                }
            }
        }
        IsoResponse {
            energy,
            stress: s,
            tangent: d,
        }
    }
}

/// $J^{-2/3}$, the factor of $\bar{\mathbf C} = J^{-2/3}\mathbf C$.
///
/// Near $J = 1$ (the matrix is nearly incompressible: $|J - 1| \le 0.1$)
/// $y = J^{-1/3}$ starts from its series
/// $1 - e/3 + 2e^2/9 - 14e^3/81$ ($e = J - 1$, error $\le 35e^4/243
/// \approx 1.4\times10^{-5}$) and takes two Newton steps on
/// $y^{-3} = J$, $y \leftarrow y\,(4 - J y^3)/3$, which square the
/// relative error (times 2): $4\times10^{-10}$, then below the round-off.
/// The result is $y^2$, within 1e-15 of `powf` (a few ulp), at a third of
/// its cost; the explicit FE step evaluates it at every Gauss point.
/// Elsewhere it is `powf`.
#[inline(always)]
pub fn isochoric_factor(j: f64) -> f64 {
    let e = j - 1.0;
    if e.abs() <= 0.1 {
        let mut y = 1.0 + e * (-1.0 / 3.0 + e * (2.0 / 9.0 - e * (14.0 / 81.0)));
        for _ in 0..2 {
            y = y * (4.0 - j * (y * y * y)) * (1.0 / 3.0);
        }
        y * y
    } else {
        j.powf(-2.0 / 3.0)
    }
}

#[inline]
fn cinv(ci: &Voigt, i: usize, j: usize) -> f64 {
    match (i.min(j), i.max(j)) {
        (0, 0) => ci[0],
        (1, 1) => ci[1],
        (2, 2) => ci[2],
        (0, 1) => ci[3],
        (1, 2) => ci[4],
        _ => ci[5],
    }
}

/// Inverse of a symmetric 3x3 tensor in Voigt form.
#[inline]
pub fn sym_inverse(c: &Voigt) -> Voigt {
    let (a, b, cc, d, e, f) = (c[0], c[1], c[2], c[3], c[4], c[5]);
    // [[a d f],[d b e],[f e cc]]
    let det = a * (b * cc - e * e) - d * (d * cc - e * f) + f * (d * e - b * f);
    let id = 1.0 / det;
    [
        (b * cc - e * e) * id,
        (a * cc - f * f) * id,
        (a * b - d * d) * id,
        (e * f - d * cc) * id,
        (d * f - a * e) * id,
        (d * e - b * f) * id,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The factor against `powf` across the near-one branch and its edges,
    /// and exactly `powf` outside it.
    #[test]
    fn isochoric_factor_is_j_to_the_minus_two_thirds() {
        let mut worst: f64 = 0.0;
        for k in 0..=200_000 {
            let j = 0.89 + 0.22 * k as f64 / 200_000.0;
            let (a, b) = (isochoric_factor(j), j.powf(-2.0 / 3.0));
            worst = worst.max((a / b - 1.0).abs());
            if (j - 1.0).abs() > 0.1 {
                assert_eq!(a.to_bits(), b.to_bits(), "J = {j}");
            }
        }
        assert!(worst < 2e-15, "largest relative difference {worst:e}");
        assert_eq!(isochoric_factor(1.0), 1.0);
        for j in [1e-3, 0.5, 2.0, 8.0] {
            assert_eq!(isochoric_factor(j), j.powf(-2.0 / 3.0));
        }
    }

    /// S = 2 dPsi/dC and C = 2 dS/dC checked against central differences,
    /// for each law at a general (non-symmetric-looking) deformation.
    fn check_law(law: IsoLaw) {
        let f = [[1.1, 0.2, -0.05], [0.03, 0.95, 0.1], [0.07, -0.12, 1.05]];
        let c_of = |f: &[[f64; 3]; 3]| -> Voigt {
            std::array::from_fn(|a| {
                let (i, j) = VOIGT[a];
                (0..3).map(|k| f[k][i] * f[k][j]).sum()
            })
        };
        let c = c_of(&f);
        let det = |c: &Voigt| {
            let (a, b, cc, d, e, ff) = (c[0], c[1], c[2], c[3], c[4], c[5]);
            a * (b * cc - e * e) - d * (d * cc - e * ff) + ff * (d * e - b * ff)
        };
        let r = law.isochoric_response(&c, det(&c).sqrt(), true);
        let h = 1e-6;
        for a in 0..6 {
            // perturb tensor component (i,j) and (j,i) together by h/2 each for shear
            let mut cp = c;
            let mut cm = c;
            let step = if a < 3 { h } else { 0.5 * h };
            cp[a] += step;
            cm[a] -= step;
            let rp = law.isochoric_response(&cp, det(&cp).sqrt(), false);
            let rm = law.isochoric_response(&cm, det(&cm).sqrt(), false);
            // dPsi along that perturbation = S:dC = S_a * h (both shear terms)
            let dpsi = (rp.energy - rm.energy) / 2.0;
            assert!(
                (dpsi - 0.5 * r.stress[a] * h).abs() < 1e-6 * (1.0 + r.stress[a].abs()) * h,
                "stress {a}"
            );
            // dS = C : dE with dE = dC/2 ; engineering shear dE_a = h/2 for a>=3 too
            for b in 0..6 {
                let ds = (rp.stress[b] - rm.stress[b]) / 2.0;
                let pred = r.tangent[b][a] * 0.5 * h;
                assert!(
                    (ds - pred).abs() < 1e-5 * (1.0 + r.tangent[b][a].abs()) * h,
                    "tangent [{b}][{a}]: fd {} vs {}",
                    ds / (0.5 * h),
                    r.tangent[b][a]
                );
            }
        }
        for a in 0..6 {
            for b in 0..6 {
                assert!(
                    (r.tangent[a][b] - r.tangent[b][a]).abs()
                        < 1e-9 * (1.0 + r.tangent[a][b].abs())
                );
            }
        }
    }

    #[test]
    fn neo_hookean_stress_and_tangent_match_finite_differences() {
        check_law(IsoLaw::NeoHookean(NeoHookean { c10: 1.3 }));
    }

    #[test]
    fn guccione_stress_and_tangent_match_finite_differences() {
        check_law(IsoLaw::Guccione(Guccione {
            c: 2.0,
            b_f: 8.0,
            b_t: 2.0,
            b_fs: 4.0,
        }));
    }

    #[test]
    fn validation_names_parameter() {
        let e = MaterialSpec::NeoHookeanFromYoungs {
            youngs_modulus_pa: 1e5,
            poisson_ratio: 0.5,
            density_kg_m3: 1000.0,
        }
        .validate()
        .unwrap_err();
        assert!(matches!(
            e,
            FeError::InvalidParameter {
                name: "poisson_ratio",
                ..
            }
        ));
        let e = MaterialSpec::NeoHookeanAbaqus {
            c10_pa: 11333.3,
            d1_per_pa: -1.0,
            density_kg_m3: 1070.0,
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("d1_per_pa"), "{e}");
        let e = MaterialSpec::NeoHookeanAbaqus {
            c10_pa: f64::NAN,
            d1_per_pa: 1.0,
            density_kg_m3: 1070.0,
        }
        .validate()
        .unwrap_err();
        assert!(matches!(
            e,
            FeError::InvalidParameter { name: "c10_pa", .. }
        ));
    }
}
