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
//!
//! **Next to solid cells.** A solid node is not fluid: it takes no force and
//! its populations are not a fluid state. [`Stencils::restrict_to_fluid`]
//! gives each node a weight $m(\mathbf x) \in \{0, 1\}$ and renormalizes
//! each marker's kernel over its fluid nodes,
//! $W_k = \sum_{\mathbf x} m\,\delta_h(\mathbf x - \mathbf X_k)\,h^3$:
//! $$\mathbf U_k = \frac{1}{W_k}\sum_{\mathbf x} m\,\mathbf u\,\delta_h h^3,\qquad
//!   \mathbf f(\mathbf x) = m(\mathbf x)\sum_k \frac{\mathbf F_k}{W_k}\,\delta_h.$$
//! Both identities above still hold, so the whole marker force reaches the
//! fluid. A marker with $W_k$ below [`MIN_FLUID_WEIGHT`] (its kernel almost
//! all inside a solid, where the wall is held by the solid anyway) is
//! inactive: it neither reads the fluid nor forces it.

use crate::delta::{Kernel, MAX_SUPPORT};
use crate::error::CouplingError;
use crate::grid::Grid;

/// The smallest fluid share $W_k$ of a kernel for its marker to take part in
/// the forcing. A marker on a flat solid face has $W_k \approx 1/2$; below
/// 1/4 the renormalized kernel would put more than 4 times the free-space
/// force density on the few fluid nodes left.
pub const MIN_FLUID_WEIGHT: f64 = 0.25;

/// Per-marker kernel support: node indices and 1D weights per axis.
#[derive(Debug, Clone, Default)]
pub struct Stencils {
    kernel: Kernel,
    /// Wrapped node index per axis and support slot.
    nodes: Vec<[[usize; MAX_SUPPORT]; 3]>,
    /// $\phi(s_a - j)$ per axis and slot (zero past the kernel's support).
    weights: Vec<[[f64; MAX_SUPPORT]; 3]>,
    /// $1/W_k$ per marker (0: inactive); 1 until [`Stencils::restrict_to_fluid`].
    inverse_fluid_weight: Vec<f64>,
    /// $m(\mathbf x)$ per grid node, valid at the current stencils' nodes
    /// when `restricted` (allocated once per grid size, never refilled:
    /// only stencil nodes are written and read).
    node_weight: Vec<f64>,
    /// Whether [`Stencils::restrict_to_fluid`] ran since the last update.
    restricted: bool,
}

impl Stencils {
    /// Room for `markers` markers.
    pub fn with_capacity(kernel: Kernel, markers: usize) -> Self {
        Stencils {
            kernel,
            nodes: vec![[[0; MAX_SUPPORT]; 3]; markers],
            weights: vec![[[0.0; MAX_SUPPORT]; 3]; markers],
            inverse_fluid_weight: vec![1.0; markers],
            node_weight: Vec::new(),
            restricted: false,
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
        self.inverse_fluid_weight.clear();
        self.inverse_fluid_weight.resize(positions_m.len(), 1.0);
        self.restricted = false;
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

    /// Restrict the kernels of the current stencils to the nodes where
    /// `is_solid` is false (see the module doc). Returns the number of
    /// inactive markers. Call after [`Stencils::update`]; reuses its
    /// buffers (allocates the node weights once per grid size).
    pub fn restrict_to_fluid(&mut self, grid: &Grid, is_solid: impl Fn(usize) -> bool) -> usize {
        let n = grid.nodes();
        if self.node_weight.len() != n {
            self.node_weight.clear();
            self.node_weight.resize(n, 1.0);
        }
        self.restricted = true;
        let sup = self.kernel.support();
        let mut inactive = 0;
        for k in 0..self.len() {
            let mut fluid_weight = 0.0;
            let node_weight = &mut self.node_weight;
            for_each_support_node(grid, sup, &self.nodes[k], &self.weights[k], |i, wx, wyz| {
                let m = if is_solid(i) { 0.0 } else { 1.0 };
                node_weight[i] = m;
                fluid_weight += m * wx * wyz;
            });
            self.inverse_fluid_weight[k] = if fluid_weight >= MIN_FLUID_WEIGHT {
                1.0 / fluid_weight
            } else {
                inactive += 1;
                0.0
            };
        }
        inactive
    }

    /// Whether marker `k` takes part in the forcing (see
    /// [`Stencils::restrict_to_fluid`]).
    pub fn is_active(&self, k: usize) -> bool {
        self.inverse_fluid_weight[k] > 0.0
    }

    /// $m(\mathbf x)$ of node `i` (1 unless restricted).
    #[inline]
    fn node_weight(&self, i: usize) -> f64 {
        if !self.restricted {
            1.0
        } else {
            self.node_weight[i]
        }
    }

    /// Call `visit` with the linear index of every node of every marker's
    /// support (a node shared by several markers is visited once per
    /// marker).
    pub fn for_each_node(&self, grid: &Grid, mut visit: impl FnMut(usize)) {
        let sup = self.kernel.support();
        for (nd, w) in self.nodes.iter().zip(&self.weights) {
            for_each_support_node(grid, sup, nd, w, |i, _, _| visit(i));
        }
    }

    /// $\mathbf U_k$ from a 3-block field (same units as the field).
    pub fn interpolate(&self, grid: &Grid, field: &[f64], out: &mut [[f64; 3]]) {
        let n = grid.nodes();
        let sup = self.kernel.support();
        for (k, o) in out.iter_mut().enumerate().take(self.len()) {
            let inv = self.inverse_fluid_weight[k];
            let mut acc = [0.0; 3];
            for_each_support_node(grid, sup, &self.nodes[k], &self.weights[k], |i, wx, wyz| {
                let wt = wx * (wyz * inv) * self.node_weight(i);
                acc[0] += wt * field[i];
                acc[1] += wt * field[n + i];
                acc[2] += wt * field[2 * n + i];
            });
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
            let fk = f.map(|v| v * inv_h3 * self.inverse_fluid_weight[k]);
            let f1 = fk.map(|v| v * scales[0]);
            let f2 = fk.map(|v| v * scales[1]);
            for_each_support_node(grid, sup, &self.nodes[k], &self.weights[k], |i, wx, wyz| {
                let wt = wx * wyz * self.node_weight(i);
                for d in 0..3 {
                    first[d * n + i] += wt * f1[d];
                }
                if both {
                    for d in 0..3 {
                        second[d * n + i] += wt * f2[d];
                    }
                }
            });
        }
    }
}

/// Call `visit(i, w_x, w_yz)` for each node `i` of one marker's tensor
/// support (`nodes`, `weights` per axis, `sup` slots each), with its kernel
/// weight $w_x\,w_{yz} = \phi(s_x - i)\,[\phi(s_y - j)\,\phi(s_z - k)]$:
/// the one loop behind interpolation, spreading and the fluid restriction.
#[inline(always)]
fn for_each_support_node(
    grid: &Grid,
    sup: usize,
    nodes: &[[usize; MAX_SUPPORT]; 3],
    weights: &[[f64; MAX_SUPPORT]; 3],
    mut visit: impl FnMut(usize, f64, f64),
) {
    for c in 0..sup {
        for b in 0..sup {
            let wyz = weights[1][b] * weights[2][c];
            let row = grid.dims[0] * (nodes[1][b] + grid.dims[1] * nodes[2][c]);
            for a in 0..sup {
                visit(row + nodes[0][a], weights[0][a], wyz);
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

    /// A random force per marker [N], each component in [-1/2, 1/2).
    fn random_forces(markers: usize, seed: &mut u64) -> Vec<[f64; 3]> {
        (0..markers)
            .map(|_| [0, 1, 2].map(|_| lcg(seed) - 0.5))
            .collect()
    }

    /// Spreading `forces` into `f` and interpolating a random field are
    /// transposes: the grid power equals the marker power.
    fn assert_transpose(g: &Grid, st: &Stencils, forces: &[[f64; 3]], f: &[f64], seed: &mut u64) {
        let n = g.nodes();
        let u: Vec<f64> = (0..3 * n).map(|_| lcg(seed) - 0.5).collect();
        let mut uk = vec![[0.0; 3]; forces.len()];
        st.interpolate(g, &u, &mut uk);
        let grid_power: f64 =
            f.iter().zip(&u).map(|(a, b)| a * b).sum::<f64>() * g.cell_volume_m3();
        let marker_power: f64 = forces
            .iter()
            .zip(&uk)
            .map(|(a, b)| a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
            .sum();
        assert!(
            (grid_power - marker_power).abs() < 1e-12,
            "{:?}",
            st.kernel()
        );
    }

    #[test]
    fn spread_conserves_force_and_is_the_transpose_of_interpolation() {
        for kernel in [Kernel::Peskin4, Kernel::Roma3] {
            let (g, pts, st) = setup(kernel, [false; 3]);
            let n = g.nodes();
            let mut seed = 99;
            let forces = random_forces(pts.len(), &mut seed);
            let mut f = vec![0.0; 3 * n];
            st.spread_add(&g, &forces, 1.0, &mut f);
            let h3 = g.cell_volume_m3();
            for a in 0..3 {
                let grid_sum: f64 = f[a * n..(a + 1) * n].iter().sum::<f64>() * h3;
                let marker_sum: f64 = forces.iter().map(|v| v[a]).sum();
                assert!((grid_sum - marker_sum).abs() < 1e-12, "{kernel:?} axis {a}");
            }
            assert_transpose(&g, &st, &forces, &f, &mut seed);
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

    /// Next to a solid half-space the restricted kernels still conserve the
    /// force and stay transposes, put nothing on solid nodes, and read a
    /// uniform fluid velocity exactly; deep inside the solid a marker is
    /// inactive.
    #[test]
    fn restricted_kernels_conserve_force_and_skip_solid_nodes() {
        for kernel in [Kernel::Peskin4, Kernel::Roma3] {
            let (g, pts, mut st) = setup(kernel, [false; 3]);
            let n = g.nodes();
            let solid_below = g.origin_m[2] + 4.3e-3;
            let z_of = |i: usize| g.origin_m[2] + g.dx_m * (i / (g.dims[0] * g.dims[1])) as f64;
            let is_solid = |i: usize| z_of(i) < solid_below;
            let inactive = st.restrict_to_fluid(&g, is_solid);
            let deep = pts.iter().filter(|p| p[2] < solid_below - 2.0e-3).count();
            assert!(
                inactive >= deep && inactive < pts.len(),
                "{kernel:?}: {inactive}"
            );
            let mut seed = 5;
            let forces = random_forces(pts.len(), &mut seed);
            let mut f = vec![0.0; 3 * n];
            st.spread_add(&g, &forces, 1.0, &mut f);
            let h3 = g.cell_volume_m3();
            for a in 0..3 {
                let grid_sum: f64 = f[a * n..(a + 1) * n].iter().sum::<f64>() * h3;
                let active_sum: f64 = (0..pts.len())
                    .filter(|&k| st.is_active(k))
                    .map(|k| forces[k][a])
                    .sum();
                assert!((grid_sum - active_sum).abs() < 1e-12, "{kernel:?} axis {a}");
                for i in (0..n).filter(|&i| is_solid(i)) {
                    assert_eq!(f[a * n + i], 0.0);
                }
            }
            assert_transpose(&g, &st, &forces, &f, &mut seed);
            // uniform velocity in the fluid, garbage in the solid
            let mut uk = vec![[0.0; 3]; pts.len()];
            let u: Vec<f64> = (0..3 * n)
                .map(|j| if is_solid(j % n) { 1e3 } else { 0.7 })
                .collect();
            st.interpolate(&g, &u, &mut uk);
            for (k, v) in uk.iter().enumerate().filter(|(k, _)| st.is_active(*k)) {
                for x in v {
                    assert!((x - 0.7).abs() < 1e-12, "{kernel:?} marker {k}: {v:?}");
                }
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
