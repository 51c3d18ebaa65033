//! Transversely isotropic Guccione law (Guccione, McCulloch and Waldman 1991),
//! as used by the Land et al. 2015 benchmark, evaluated on the isochoric
//! Green strain $\bar{\mathbf E} = \tfrac12(\bar{\mathbf C} - \mathbf I)$ in the local (fibre f,
//! sheet s, normal n) frame:
//!
//! $$ \Psi_{iso} = \frac C2\left(e^Q - 1\right), \quad
//!    Q = b_f \bar E_{ff}^2 + b_t\left(\bar E_{ss}^2 + \bar E_{nn}^2 + 2\bar E_{sn}^2\right)
//!      + b_{fs}\left(2\bar E_{fs}^2 + 2\bar E_{fn}^2\right). $$
//!
//! With $b_{ij}$ the weight of component $ij$ ($b_{ff}=b_f$; $b_{ss}=b_{nn}=b_{sn}=b_t$;
//! $b_{fs}=b_{fn}=b_{fs}$):
//!
//! $$ \bar S_{ij} = C\, e^Q\, b_{ij}\, \bar E_{ij}, \qquad
//!    \bar{\mathbb C}_{IJ} = \bar S_I\,\frac{\partial Q}{\partial \bar\varepsilon_J} + C e^Q\, b_I\, \delta_{IJ}\,\omega_J, $$
//!
//! in Voigt form with engineering shear strains $\bar\varepsilon$, where
//! $\partial Q/\partial\bar\varepsilon_J = 2 b_J \bar E_J$ and $\omega_J = 1$ (normal) or $\tfrac12$ (shear).
//! Incompressibility is imposed by the penalty $U(J)$ of the element's
//! mean dilatation (see [`crate::material`]); at $J = 1$ the law is the
//! original Guccione law.

use super::{Tangent, Voigt};

/// Guccione parameters: `c` [Pa], `b_f`, `b_t`, `b_fs` dimensionless.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Guccione {
    pub c: f64,
    pub b_f: f64,
    pub b_t: f64,
    pub b_fs: f64,
}

impl Guccione {
    #[inline(always)]
    pub(crate) fn bar_response(&self, cbar: &Voigt, tangent: bool) -> (f64, Voigt, Tangent) {
        // Voigt order 11(ff) 22(ss) 33(nn) 12(fs) 23(sn) 13(fn)
        let b = [self.b_f, self.b_t, self.b_t, self.b_fs, self.b_t, self.b_fs];
        let e = [
            0.5 * (cbar[0] - 1.0),
            0.5 * (cbar[1] - 1.0),
            0.5 * (cbar[2] - 1.0),
            0.5 * cbar[3],
            0.5 * cbar[4],
            0.5 * cbar[5],
        ];
        let q = b[0] * e[0] * e[0]
            + b[1] * e[1] * e[1]
            + b[2] * e[2] * e[2]
            + 2.0 * (b[3] * e[3] * e[3] + b[4] * e[4] * e[4] + b[5] * e[5] * e[5]);
        let eq = q.exp();
        let psi = 0.5 * self.c * (eq - 1.0);
        let ce = self.c * eq;
        let s: Voigt = std::array::from_fn(|i| ce * b[i] * e[i]);
        let mut d = [[0.0; 6]; 6];
        if tangent {
            for i in 0..6 {
                for j in 0..6 {
                    d[i][j] = s[i] * 2.0 * b[j] * e[j];
                }
                d[i][i] += ce * b[i] * if i < 3 { 1.0 } else { 0.5 };
            }
        }
        (psi, s, d)
    }
}
