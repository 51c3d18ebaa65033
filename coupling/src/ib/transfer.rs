//! Interpolation of grid fields to markers and spreading of marker forces
//! to the grid: an adjoint pair built on one precomputed stencil.
//!
//! With $\delta_h$ the discrete delta ([`crate::delta`]), marker positions
//! $\mathbf X_k$ and grid nodes $\mathbf x$ of spacing $h$:
//! - interpolation, $\mathbf U_k = \sum_{\mathbf x} \mathbf u(\mathbf x)\,\delta_h(\mathbf x - \mathbf X_k)\,h^3$;
//! - spreading of marker forces $\mathbf F_k$ [N] to a force density [N/m³],
//!   $\mathbf f(\mathbf x) = \sum_k \mathbf F_k\,\delta_h(\mathbf x - \mathbf X_k)$.
//!
//! Hence $\sum_{\mathbf x} \mathbf f\,h^3 = \sum_k \mathbf F_k$ (partition of
//! unity) and $\sum_{\mathbf x} \mathbf f\cdot\mathbf u\,h^3 = \sum_k \mathbf F_k\cdot\mathbf U_k$
//! (the two are transposes: the power the markers put in is the power the
//! fluid receives). Both use the same [`Stencils`], so the identity holds to
//! round-off whatever the kernel.

use crate::delta::{Kernel, MAX_SUPPORT};
use crate::error::CouplingError;
use crate::grid::Grid;

/// Per-marker kernel support: node indices and 1D weights per axis.
#[derive(Debug, Clone, Default)]
pub struct Stencils {
    kernel: Kernel,
    /// Wrapped node index per axis and support slot.
    nodes: Vec<[[usize; MAX_SUPPORT]; 3]>,
    /// $\phi(s_a - j)$ per axis and slot (zero past the kernel's support).
    weights: Vec<[[f64; MAX_SUPPORT]; 3]>,
}

impl Stencils {
    /// Room for `markers` markers.
    pub fn with_capacity(kernel: Kernel, markers: usize) -> Self {
        Stencils {
            kernel,
            nodes: vec![[[0; MAX_SUPPORT]; 3]; markers],
            weights: vec![[[0.0; MAX_SUPPORT]; 3]; markers],
        }
    }

    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Recompute the stencils for marker positions [m]. A marker whose
    /// support leaves a non-periodic axis, or a non-finite position, is an
    /// error. Reuses the buffers (allocates only if the count grew).
    pub fn update(&mut self, grid: &Grid, positions_m: &[[f64; 3]]) -> Result<(), CouplingError> {
        self.nodes.resize(positions_m.len(), [[0; MAX_SUPPORT]; 3]);
        self.weights
            .resize(positions_m.len(), [[0.0; MAX_SUPPORT]; 3]);
        let support = self.kernel.support();
        for (k, &x) in positions_m.iter().enumerate() {
            let s = grid.grid_coordinates(x);
            for a in 0..3 {
                if !s[a].is_finite() {
                    return Err(CouplingError::NotFinite {
                        name: "marker position",
                        index: k,
                        value: x[a],
                    });
                }
                let (first, w) = self.kernel.weights(s[a]);
                self.weights[k][a] = w;
                for m in 0..support {
                    self.nodes[k][a][m] =
                        grid.wrap(a, first + m as i64)
                            .ok_or(CouplingError::MarkerOutsideGrid {
                                marker: k,
                                position_m: x,
                                axis: a,
                            })?;
                }
            }
        }
        Ok(())
    }

    /// Call `visit` with the linear index of every node of every marker's
    /// support (a node shared by several markers is visited once per
    /// marker).
    pub fn for_each_node(&self, grid: &Grid, mut visit: impl FnMut(usize)) {
        let sup = self.kernel.support();
        for nd in &self.nodes {
            for c in 0..sup {
                for b in 0..sup {
                    let row = grid.dims[0] * (nd[1][b] + grid.dims[1] * nd[2][c]);
                    for &i in &nd[0][..sup] {
                        visit(row + i);
                    }
                }
            }
        }
    }

    /// $\mathbf U_k$ from a 3-block field (same units as the field).
    pub fn interpolate(&self, grid: &Grid, field: &[f64], out: &mut [[f64; 3]]) {
        let n = grid.nodes();
        let sup = self.kernel.support();
        for (k, o) in out.iter_mut().enumerate().take(self.len()) {
            let (nd, w) = (&self.nodes[k], &self.weights[k]);
            let mut acc = [0.0; 3];
            for c in 0..sup {
                for b in 0..sup {
                    let wbc = w[1][b] * w[2][c];
                    let row = grid.dims[0] * (nd[1][b] + grid.dims[1] * nd[2][c]);
                    for a in 0..sup {
                        let wt = w[0][a] * wbc;
                        let i = row + nd[0][a];
                        acc[0] += wt * field[i];
                        acc[1] += wt * field[n + i];
                        acc[2] += wt * field[2 * n + i];
                    }
                }
            }
            *o = acc;
        }
    }

    /// Add $\mathbf f = \sum_k \mathbf F_k \delta_h$ [N/m³] for marker forces
    /// `forces_n` [N] into a 3-block field, scaled by `scale` (e.g. a unit
    /// conversion, or $\Delta t/\rho$ to move a velocity field).
    pub fn spread_add(&self, grid: &Grid, forces_n: &[[f64; 3]], scale: f64, field: &mut [f64]) {
        self.spread_add_pair(grid, forces_n, [scale, 0.0], field, &mut []);
    }

    /// [`Stencils::spread_add`] into two fields in one pass over the
    /// stencils: `first` scaled by `scales[0]`, `second` (if not empty) by
    /// `scales[1]` (the direct forcing moves the force field and the
    /// velocity estimate together).
    pub fn spread_add_pair(
        &self,
        grid: &Grid,
        forces_n: &[[f64; 3]],
        scales: [f64; 2],
        first: &mut [f64],
        second: &mut [f64],
    ) {
        let n = grid.nodes();
        let sup = self.kernel.support();
        let both = !second.is_empty();
        let inv_h3 = 1.0 / grid.cell_volume_m3();
        for (k, f) in forces_n.iter().enumerate().take(self.len()) {
            let (nd, w) = (&self.nodes[k], &self.weights[k]);
            let fk = f.map(|v| v * inv_h3);
            let f1 = fk.map(|v| v * scales[0]);
            let f2 = fk.map(|v| v * scales[1]);
            for c in 0..sup {
                for b in 0..sup {
                    let wbc = w[1][b] * w[2][c];
                    let row = grid.dims[0] * (nd[1][b] + grid.dims[1] * nd[2][c]);
                    for a in 0..sup {
                        let wt = w[0][a] * wbc;
                        let i = row + nd[0][a];
                        for d in 0..3 {
                            first[d * n + i] += wt * f1[d];
                        }
                        if both {
                            for d in 0..3 {
                                second[d * n + i] += wt * f2[d];
                            }
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    fn setup(kernel: Kernel, periodic: [bool; 3]) -> (Grid, Vec<[f64; 3]>, Stencils) {
        let g = Grid::new([0.01, -0.02, 0.0], 1e-3, [12, 10, 9], periodic).unwrap();
        let mut seed = 7;
        let pts: Vec<[f64; 3]> = (0..50)
            .map(|_| {
                [0, 1, 2].map(|a| {
                    g.origin_m[a] + 1e-3 * (2.5 + (g.dims[a] as f64 - 6.0) * lcg(&mut seed))
                })
            })
            .collect();
        let mut st = Stencils::with_capacity(kernel, pts.len());
        st.update(&g, &pts).unwrap();
        (g, pts, st)
    }

    #[test]
    fn spread_conserves_force_and_is_the_transpose_of_interpolation() {
        for kernel in [Kernel::Peskin4, Kernel::Roma3] {
            let (g, pts, st) = setup(kernel, [false; 3]);
            let n = g.nodes();
            let mut seed = 99;
            let forces: Vec<[f64; 3]> = pts
                .iter()
                .map(|_| [0, 1, 2].map(|_| lcg(&mut seed) - 0.5))
                .collect();
            let u: Vec<f64> = (0..3 * n).map(|_| lcg(&mut seed) - 0.5).collect();
            let mut f = vec![0.0; 3 * n];
            st.spread_add(&g, &forces, 1.0, &mut f);
            let h3 = g.cell_volume_m3();
            for a in 0..3 {
                let grid_sum: f64 = f[a * n..(a + 1) * n].iter().sum::<f64>() * h3;
                let marker_sum: f64 = forces.iter().map(|v| v[a]).sum();
                assert!((grid_sum - marker_sum).abs() < 1e-12, "{kernel:?} axis {a}");
            }
            let mut uk = vec![[0.0; 3]; pts.len()];
            st.interpolate(&g, &u, &mut uk);
            let grid_power: f64 = f.iter().zip(&u).map(|(a, b)| a * b).sum::<f64>() * h3;
            let marker_power: f64 = forces
                .iter()
                .zip(&uk)
                .map(|(a, b)| a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
                .sum();
            assert!((grid_power - marker_power).abs() < 1e-12, "{kernel:?}");
        }
    }

    #[test]
    fn interpolation_is_exact_for_linear_fields() {
        for kernel in [Kernel::Peskin4, Kernel::Roma3] {
            let (g, pts, st) = setup(kernel, [false; 3]);
            let n = g.nodes();
            let mut u = vec![0.0; 3 * n];
            for k in 0..g.dims[2] {
                for j in 0..g.dims[1] {
                    for i in 0..g.dims[0] {
                        let x = g.position_m([i, j, k]);
                        let c = g.index([i, j, k]);
                        u[c] = 1.0 + 2.0 * x[0];
                        u[n + c] = x[1] - 3.0 * x[2];
                        u[2 * n + c] = 0.5;
                    }
                }
            }
            let mut uk = vec![[0.0; 3]; pts.len()];
            st.interpolate(&g, &u, &mut uk);
            for (p, v) in pts.iter().zip(&uk) {
                assert!((v[0] - (1.0 + 2.0 * p[0])).abs() < 1e-12);
                assert!((v[1] - (p[1] - 3.0 * p[2])).abs() < 1e-12);
                assert!((v[2] - 0.5).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn periodic_wrap_and_outside_marker() {
        let g = Grid::new([0.0; 3], 1.0, [6, 6, 6], [true, true, false]).unwrap();
        let mut st = Stencils::with_capacity(Kernel::Peskin4, 1);
        // across the periodic x face: fine
        st.update(&g, &[[0.2, 5.7, 2.5]]).unwrap();
        let mut f = vec![0.0; 3 * g.nodes()];
        st.spread_add(&g, &[[1.0, 0.0, 0.0]], 1.0, &mut f);
        assert!((f[..g.nodes()].iter().sum::<f64>() - 1.0).abs() < 1e-12);
        // too close to the non-periodic z face
        let e = st.update(&g, &[[2.0, 2.0, 0.5]]).unwrap_err();
        assert!(matches!(
            e,
            CouplingError::MarkerOutsideGrid { axis: 2, .. }
        ));
        let e = st.update(&g, &[[f64::NAN, 2.0, 2.5]]).unwrap_err();
        assert!(matches!(e, CouplingError::NotFinite { .. }));
    }
}
