//! Epicardial restraint as a frictionless, outward-only contact with an
//! elastic spheroidal shell that fits the undeformed epicardium.
//!
//! Seed 1's TPU sheet (0.3 mm, 18.8 MPa) and rigid shell (2 mm, 2.5 GPa)
//! "limit volume expansion" and mitigate "the LV elongation and outward radial
//! expansion": they push back on outward motion only. A thin layer bonded to
//! the epicardium would also resist its circumferential shortening, which a
//! sheet cannot do (it wrinkles) and a shell the wall slides inside does not do.
//! Here the shell is the surface $\rho(\mathbf x) = 1$ with
//! $\rho = \sqrt{(x^2 + y^2)/a^2 + z^2/c^2}$ (short radius $a$, long radius $c$,
//! centre at the base plane). A surface node with reference position $\mathbf X$
//! has the gap $g = L\,(\rho(\mathbf x) - 1)$, $L = 1/|\nabla\rho(\mathbf X)|$ (the normal
//! distance to first order), and the energy
//!
//! $$ \Pi = \tfrac12\,k\,\langle g\rangle_+^2 , \qquad k = k_n A, $$
//!
//! with $A$ the node's tributary area [m^2] and $k_n$ [Pa/m] the normal
//! stiffness of the shell's membrane: an outward normal displacement $u$ of a
//! shell of principal curvatures $\kappa_1, \kappa_2$ strains it by
//! $\varepsilon_i = \kappa_i u$, so the membrane forces $N_i$ carry the pressure
//! $p = N_1\kappa_1 + N_2\kappa_2$:
//!
//! $$ k_n = \frac{E\,t}{1 - \nu^2}\left(\kappa_1^2 + 2\nu\,\kappa_1\kappa_2 + \kappa_2^2\right). $$
//!
//! Tangential motion is free (frictionless) and the shell's bending stiffness
//! is neglected. With $\nabla\rho = \mathbf D\mathbf x/\rho$, $\mathbf D = \mathrm{diag}(a^{-2}, a^{-2}, c^{-2})$, the
//! nodal force and its exact tangent (for $g > 0$) are
//!
//! $$ \mathbf f = k L^2(\rho - 1)\nabla\rho, \qquad
//!    \mathbf K = k L^2\left[\nabla\rho\otimes\nabla\rho + (\rho - 1)
//!    \left(\frac{\mathbf D}{\rho} - \frac{\mathbf D\mathbf x\otimes\mathbf D\mathbf x}{\rho^3}\right)\right]. $$

use crate::assembly::global::Pattern;
use crate::element::quad4;
use crate::error::{FeError, check_poisson_ratio, check_positive};
use crate::model::Model;

/// The shell's size and membrane properties.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShellSpec {
    /// Short (equatorial) and long (base-to-apex) radius of the undeformed
    /// epicardium the shell fits [m].
    pub short_radius_m: f64,
    pub long_radius_m: f64,
    pub thickness_m: f64,
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
}

/// The contact of a model's surface nodes with the shell.
#[derive(Debug, Clone, PartialEq)]
pub struct ShellContact {
    /// $a^{-2}$ and $c^{-2}$ [1/m^2].
    d: [f64; 2],
    /// Node and its $k L^2$ [N/m].
    nodes: Vec<(usize, f64)>,
}

impl ShellSpec {
    /// Normal stiffness $k_n$ [Pa/m] at the point of the spheroid nearest `x`.
    pub fn normal_stiffness(&self, x: [f64; 3]) -> f64 {
        let (a, c) = (self.short_radius_m, self.long_radius_m);
        // the point (a sin t, c cos t) of the meridian through x
        let r = (x[0] * x[0] + x[1] * x[1]).sqrt();
        let t = (r / a).atan2(-x[2] / c);
        let q = (a * a * t.cos().powi(2) + c * c * t.sin().powi(2)).sqrt();
        let (k_meridian, k_parallel) = (a * c / q.powi(3), c / (a * q));
        let nu = self.poisson_ratio;
        self.youngs_modulus_pa * self.thickness_m / (1.0 - nu * nu)
            * (k_meridian * k_meridian
                + 2.0 * nu * k_meridian * k_parallel
                + k_parallel * k_parallel)
    }

    fn validate(&self) -> Result<(), FeError> {
        check_positive("restraint short_radius_m", self.short_radius_m)?;
        check_positive("restraint long_radius_m", self.long_radius_m)?;
        check_positive("restraint thickness_m", self.thickness_m)?;
        check_positive("restraint youngs_modulus_pa", self.youngs_modulus_pa)?;
        check_poisson_ratio("restraint poisson_ratio", self.poisson_ratio)?;
        Ok(())
    }
}

impl Model {
    /// Puts the nodes of surface set `surface` in frictionless, outward-only
    /// contact with the shell `spec` (see [`crate::restraint`]).
    pub fn set_shell_contact(&mut self, surface: &str, spec: &ShellSpec) -> Result<(), FeError> {
        spec.validate()?;
        let faces = self.mesh.surface_set(surface)?;
        let mut area = vec![0.0f64; self.mesh.nodes.len()];
        for f in faces {
            let xf: [[f64; 3]; 4] = std::array::from_fn(|a| self.mesh.nodes[f[a]]);
            let na = quad4::nodal_area_vectors(&xf);
            for a in 0..4 {
                area[f[a]] += (na[a][0].powi(2) + na[a][1].powi(2) + na[a][2].powi(2)).sqrt();
            }
        }
        let d = [spec.short_radius_m.powi(-2), spec.long_radius_m.powi(-2)];
        let nodes = area
            .iter()
            .enumerate()
            .filter(|(_, a)| **a > 0.0)
            .map(|(n, &a)| {
                let x = self.mesh.nodes[n];
                let (rho, grad) = level(d, x);
                let l2 = 1.0 / (grad[0] * grad[0] + grad[1] * grad[1] + grad[2] * grad[2]);
                debug_assert!(rho.is_finite());
                (n, spec.normal_stiffness(x) * a * l2)
            })
            .collect();
        self.shell_contact = Some(ShellContact { d, nodes });
        Ok(())
    }
}

/// $\rho(\mathbf x)$ and $\nabla\rho$.
#[inline]
fn level(d: [f64; 2], x: [f64; 3]) -> (f64, [f64; 3]) {
    let dx = [d[0] * x[0], d[0] * x[1], d[1] * x[2]];
    let rho = (dx[0] * x[0] + dx[1] * x[1] + dx[2] * x[2]).sqrt();
    (rho, [dx[0] / rho, dx[1] / rho, dx[2] / rho])
}

impl ShellContact {
    /// Adds the contact forces to `residual` (internal-force sign) and, with
    /// `tangent`, their stiffness to the matrix values (node-diagonal 3x3
    /// blocks of the pattern); returns the contact energy [J].
    pub(crate) fn add(
        &self,
        x: &[[f64; 3]],
        residual: &mut [f64],
        mut tangent: Option<(&Pattern, &mut [f64])>,
    ) -> f64 {
        let mut energy = 0.0;
        for &(n, k) in &self.nodes {
            let xn = x[n];
            let (rho, g) = level(self.d, xn);
            let open = rho - 1.0;
            if open <= 0.0 {
                continue;
            }
            energy += 0.5 * k * open * open;
            for i in 0..3 {
                residual[3 * n + i] += k * open * g[i];
            }
            if let Some((pat, values)) = tangent.as_mut() {
                let dd = [self.d[0], self.d[0], self.d[1]];
                for j in 0..3 {
                    // rows 3n..3n+3 of column 3n+j are contiguous, the diagonal at j
                    let top = pat.diag[3 * n + j] as usize - j;
                    for i in 0..3 {
                        let hess = if i == j { dd[i] / rho } else { 0.0 } - g[i] * g[j] / rho;
                        values[top + i] += k * (g[i] * g[j] + open * hess);
                    }
                }
            }
        }
        energy
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn membrane_stiffness_of_a_sphere_is_2_e_t_over_1_minus_nu_r2() {
        let s = ShellSpec {
            short_radius_m: 0.04,
            long_radius_m: 0.04,
            thickness_m: 1e-3,
            youngs_modulus_pa: 1e6,
            poisson_ratio: 0.3,
        };
        let k = s.normal_stiffness([0.01, 0.02, -(0.04f64.powi(2) - 5e-4).sqrt()]);
        let exact = 2.0 * 1e6 * 1e-3 / (0.7 * 0.04 * 0.04);
        assert!((k - exact).abs() < 1e-12 * exact, "{k} vs {exact}");
    }

    #[test]
    fn contact_force_and_tangent_are_derivatives_of_the_energy() {
        let c = ShellContact {
            d: [0.04f64.powi(-2), 0.07f64.powi(-2)],
            nodes: vec![(0, 3.0e3)],
        };
        let pat = crate::assembly::global::Pattern::from_csc_for_tests(
            3,
            vec![0, 3, 6, 9],
            vec![0, 1, 2, 0, 1, 2, 0, 1, 2],
        );
        // outside the shell (open) and inside (no force)
        for (x, touching) in [([0.03, 0.02, -0.04], true), ([0.01, 0.01, -0.02], false)] {
            let mut r = [0.0; 3];
            let mut k = [0.0; 9];
            let e = c.add(&[x], &mut r, Some((&pat, &mut k)));
            assert_eq!(e > 0.0, touching);
            let h = 1e-7;
            for j in 0..3 {
                let (mut xp, mut xm) = (x, x);
                xp[j] += h;
                xm[j] -= h;
                let (mut rp, mut rm) = ([0.0; 3], [0.0; 3]);
                let ep = c.add(&[xp], &mut rp, None);
                let em = c.add(&[xm], &mut rm, None);
                let fd_force = (ep - em) / (2.0 * h);
                assert!(
                    (fd_force - r[j]).abs() <= 1e-6 * r[j].abs().max(1e-3),
                    "force {j}"
                );
                for i in 0..3 {
                    let fd = (rp[i] - rm[i]) / (2.0 * h);
                    let kij = k[3 * j + i];
                    assert!(
                        (fd - kij).abs() <= 1e-6 * kij.abs().max(1.0),
                        "K[{i}][{j}] {fd} vs {kij}"
                    );
                }
            }
        }
    }
}
