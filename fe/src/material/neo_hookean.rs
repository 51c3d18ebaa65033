//! Neo-Hookean isochoric energy.
//!
//! $$ \Psi_{iso} = C_{10}\,(\bar I_1 - 3), \qquad \bar I_1 = \mathrm{tr}\,\bar{\mathbf C}, $$
//! $$ \bar{\mathbf S} = 2 C_{10}\,\mathbf I, \qquad \bar{\mathbb C} = 0 . $$
//!
//! With the volumetric term $\frac{1}{D_1}(J-1)^2$ this is Abaqus's compressible
//! neo-Hookean, whose Cauchy stress is
//! $\boldsymbol\sigma = \frac{2C_{10}}{J}\,\mathrm{dev}\,\bar{\mathbf B} + \frac{2}{D_1}(J-1)\,\mathbf I$.

use super::{Tangent, Voigt};

/// Neo-Hookean isochoric part; `c10` [Pa] is half the shear modulus.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NeoHookean {
    pub c10: f64,
}

impl NeoHookean {
    #[inline(always)]
    pub(crate) fn bar_response(&self, cbar: &Voigt, _tangent: bool) -> (f64, Voigt, Tangent) {
        let psi = self.c10 * (cbar[0] + cbar[1] + cbar[2] - 3.0);
        let t = 2.0 * self.c10;
        (psi, [t, t, t, 0.0, 0.0, 0.0], [[0.0; 6]; 6])
    }
}
