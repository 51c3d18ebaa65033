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
use rayon::prelude::*;

/// The smallest fluid share $W_k$ of a kernel for its marker to take part in
/// the forcing. A marker on a flat solid face has $W_k \approx 1/2$; below
/// 1/4 the renormalized kernel would put more than 4 times the free-space
/// force density on the few fluid nodes left.
pub const MIN_FLUID_WEIGHT: f64 = 0.25;

/// The fewest markers a parallel task over markers takes: a marker costs
/// about 0.1-1 us, a task about 1 us of scheduling.
const MARKERS_PER_TASK: usize = 512;

/// Every support slot fluid: $m = 1$ on all $4^3$ nodes.
const ALL_FLUID: u64 = u64::MAX;

/// Bit of the support slot `(a, b, c)` (x, y, z) in a fluid mask.
#[inline(always)]
fn slot_bit(a: usize, b: usize, c: usize) -> u32 {
    (a + MAX_SUPPORT * (b + MAX_SUPPORT * c)) as u32
}

/// Per-marker kernel support: node indices and 1D weights per axis, the
/// fluid restriction, and the markers and distinct nodes of each $z$
/// plane of the grid.
///
/// Everything here is computed once per marker configuration
/// ([`Stencils::update`], [`Stencils::restrict_to_fluid`]) and reused by
/// every interpolation and spreading of the forcing iterations.
///
/// **Parallel and deterministic.** Interpolation runs over markers in
/// parallel (each marker's sum is its own). Spreading runs over the $z$
/// planes of the grid in parallel: a plane's task adds the contributions of
/// the markers whose support reaches it, in increasing marker order, so
/// every node receives its terms in the order of a serial loop over the
/// markers; the result is the serial one bit for bit, whatever the number
/// of threads.
#[derive(Debug, Clone, Default)]
pub struct Stencils {
    kernel: Kernel,
    /// Wrapped node index per axis and support slot.
    nodes: Vec<[[u32; MAX_SUPPORT]; 3]>,
    /// $\phi(s_a - j)$ per axis and slot (zero past the kernel's support).
    weights: Vec<[[f64; MAX_SUPPORT]; 3]>,
    /// $1/W_k$ per marker (0: inactive); 1 until [`Stencils::restrict_to_fluid`].
    inverse_fluid_weight: Vec<f64>,
    /// $m(\mathbf x)$ of each support node of each marker, bit
    /// $a + 4(b + 4c)$ for slot $(a, b, c)$; all ones until
    /// [`Stencils::restrict_to_fluid`].
    fluid_mask: Vec<u64>,
    /// Per marker, the first support node (x, y, z) and the fluid mask
    /// read there at the last restriction, and the fluid geometry it was
    /// read from ([`Stencils::restrict_to_fluid_of`]).
    mask_cache: Vec<([u32; 3], u64)>,
    mask_geometry: Option<u64>,
    /// Nodes per $z$ plane, $n_x n_y$.
    plane_len: usize,
    /// Grid dimensions of the last plane index.
    indexed_dims: [usize; 3],
    /// Markers reaching each $z$ plane: `plane_markers[plane_start[z]..plane_start[z + 1]]`,
    /// each entry `MAX_SUPPORT * k + c` (marker `k`, its z slot `c`), in increasing `k`.
    plane_start: Vec<usize>,
    plane_markers: Vec<u32>,
    /// Distinct support nodes of plane `z` (index within the plane, in
    /// increasing order): `support[z * plane_len..][..support_count[z]]`.
    support: Vec<u32>,
    support_count: Vec<usize>,
    /// Per node: the value of `generation` when it was last listed in `support`.
    stamp: Vec<u32>,
    generation: u32,
}

impl Stencils {
    /// Room for `markers` markers.
    pub fn with_capacity(kernel: Kernel, markers: usize) -> Self {
        Stencils {
            kernel,
            nodes: vec![[[0; MAX_SUPPORT]; 3]; markers],
            weights: vec![[[0.0; MAX_SUPPORT]; 3]; markers],
            inverse_fluid_weight: vec![1.0; markers],
            fluid_mask: vec![ALL_FLUID; markers],
            ..Default::default()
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
    /// error (the lowest such marker is reported). Reuses the buffers
    /// (allocates only if the marker count or the grid grew), and the
    /// index of markers and support nodes per plane if no support moved to
    /// other nodes (sub-iterations of one step move the wall by about
    /// $10^{-3} h$).
    pub fn update(&mut self, grid: &Grid, positions_m: &[[f64; 3]]) -> Result<(), CouplingError> {
        let nm = positions_m.len();
        // the plane index below depends on the support nodes only: kept if
        // no support moved to other nodes
        let mut moved = nm != self.nodes.len()
            || self.indexed_dims != grid.dims
            || self.plane_start.len() != grid.dims[2] + 1;
        self.nodes.resize(nm, [[0; MAX_SUPPORT]; 3]);
        self.weights.resize(nm, [[0.0; MAX_SUPPORT]; 3]);
        self.inverse_fluid_weight.clear();
        self.inverse_fluid_weight.resize(nm, 1.0);
        self.fluid_mask.clear();
        self.fluid_mask.resize(nm, ALL_FLUID);
        let kernel = self.kernel;
        let support = kernel.support();
        let any_moved = std::sync::atomic::AtomicBool::new(false);
        let bad = self
            .nodes
            .par_iter_mut()
            .zip(self.weights.par_iter_mut())
            .zip(positions_m.par_iter())
            .enumerate()
            .with_min_len(MARKERS_PER_TASK)
            .find_map_first(|(k, ((nodes, weights), &x))| {
                let s = grid.grid_coordinates(x);
                for a in 0..3 {
                    if !s[a].is_finite() {
                        return Some(CouplingError::NotFinite {
                            name: "marker position",
                            index: k,
                            value: x[a],
                        });
                    }
                    let (first, w) = kernel.weights(s[a]);
                    weights[a] = w;
                    for (m, node) in nodes[a][..support].iter_mut().enumerate() {
                        match grid.wrap(a, first + m as i64) {
                            Some(i) => {
                                if *node != i as u32 {
                                    *node = i as u32;
                                    any_moved.store(true, std::sync::atomic::Ordering::Relaxed);
                                }
                            }
                            None => {
                                return Some(CouplingError::MarkerOutsideGrid {
                                    marker: k,
                                    position_m: x,
                                    axis: a,
                                });
                            }
                        }
                    }
                }
                None
            });
        if let Some(e) = bad {
            // the nodes are partly overwritten: index them next time
            self.plane_start.clear();
            return Err(e);
        }
        moved |= any_moved.into_inner();
        if moved {
            self.index_planes(grid);
        }
        Ok(())
    }

    /// The markers of each $z$ plane (a counting sort, stable in the marker
    /// index) and the distinct support nodes of each plane (in parallel
    /// over planes: a plane's stamps and list are its own).
    fn index_planes(&mut self, grid: &Grid) {
        let nz = grid.dims[2];
        let pl = grid.plane_len();
        let sup = self.kernel.support();
        self.plane_len = pl;
        self.indexed_dims = grid.dims;
        self.plane_start.clear();
        self.plane_start.resize(nz + 1, 0);
        for nd in &self.nodes {
            for &z in &nd[2][..sup] {
                self.plane_start[z as usize + 1] += 1;
            }
        }
        for z in 0..nz {
            self.plane_start[z + 1] += self.plane_start[z];
        }
        self.plane_markers.resize(self.plane_start[nz], 0);
        let mut cursor = std::mem::take(&mut self.support_count);
        cursor.clear();
        cursor.extend_from_slice(&self.plane_start[..nz]);
        for (k, nd) in self.nodes.iter().enumerate() {
            for (c, &z) in nd[2][..sup].iter().enumerate() {
                let z = z as usize;
                self.plane_markers[cursor[z]] = (MAX_SUPPORT * k + c) as u32;
                cursor[z] += 1;
            }
        }
        self.support_count = cursor;
        // distinct nodes per plane
        let n = grid.nodes();
        if self.stamp.len() != n {
            self.stamp.clear();
            self.stamp.resize(n, 0);
            self.support.clear();
            self.support.resize(n, 0);
            self.generation = 0;
        }
        self.generation = self.generation.wrapping_add(1).max(1);
        let now = self.generation;
        let (nodes, plane_start, plane_markers) =
            (&self.nodes, &self.plane_start, &self.plane_markers);
        let nx = grid.dims[0];
        self.stamp
            .par_chunks_mut(pl)
            .zip(self.support.par_chunks_mut(pl))
            .zip(self.support_count.par_iter_mut())
            .enumerate()
            .for_each(|(z, ((stamp, list), count))| {
                let entries = &plane_markers[plane_start[z]..plane_start[z + 1]];
                for &e in entries {
                    let nd = &nodes[e as usize / MAX_SUPPORT];
                    for &y in &nd[1][..sup] {
                        for &x in &nd[0][..sup] {
                            stamp[x as usize + nx * y as usize] = now;
                        }
                    }
                }
                // the stamped nodes in increasing order (reads of the
                // fluid at them then go through memory in order)
                *count = 0;
                if !entries.is_empty() {
                    for (local, &s) in stamp.iter().enumerate() {
                        list[*count] = local as u32;
                        *count += (s == now) as usize;
                    }
                }
            });
    }

    /// Restrict the kernels of the current stencils to the nodes where
    /// `is_solid` is false (see the module doc). Returns the number of
    /// inactive markers. Call after [`Stencils::update`].
    pub fn restrict_to_fluid(
        &mut self,
        grid: &Grid,
        is_solid: impl Fn(usize) -> bool + Sync,
    ) -> usize {
        self.restrict_to_fluid_of(grid, None, is_solid)
    }

    /// [`Stencils::restrict_to_fluid`] for a fluid whose solid cells are
    /// labelled by `geometry` (a counter that changes whenever a cell may
    /// have turned solid or fluid, `lbm::Fluid::geometry_generation`). A
    /// marker whose support starts at the same node as at the last
    /// restriction with the same label keeps its fluid mask without reading
    /// the fluid again; its $W_k$ is recomputed from the current weights.
    /// The result is the same bits as [`Stencils::restrict_to_fluid`].
    pub fn restrict_to_fluid_of(
        &mut self,
        grid: &Grid,
        geometry: Option<u64>,
        is_solid: impl Fn(usize) -> bool + Sync,
    ) -> usize {
        let keep = geometry.is_some()
            && geometry == self.mask_geometry
            && self.mask_cache.len() == self.len();
        if self.mask_cache.len() != self.len() {
            self.mask_cache.clear();
            self.mask_cache.resize(self.len(), ([u32::MAX; 3], 0));
        }
        self.mask_geometry = geometry;
        match self.kernel {
            Kernel::Peskin4 => self.restrict_with::<4>(grid, keep, is_solid),
            Kernel::Roma3 => self.restrict_with::<3>(grid, keep, is_solid),
        }
    }

    /// [`Stencils::restrict_to_fluid_of`] for a kernel of `SUP` nodes per
    /// axis; `keep`: the masks of supports that did not move are valid.
    fn restrict_with<const SUP: usize>(
        &mut self,
        grid: &Grid,
        keep: bool,
        is_solid: impl Fn(usize) -> bool + Sync,
    ) -> usize {
        self.nodes
            .par_iter()
            .zip(self.weights.par_iter())
            .zip(self.fluid_mask.par_iter_mut())
            .zip(self.inverse_fluid_weight.par_iter_mut())
            .zip(self.mask_cache.par_iter_mut())
            .with_min_len(MARKERS_PER_TASK)
            .map(|((((nodes, weights), mask), inverse), cache)| {
                let here = [nodes[0][0], nodes[1][0], nodes[2][0]];
                if keep && cache.0 == here {
                    *mask = cache.1;
                } else {
                    *mask = fluid_mask_at::<SUP>(grid, nodes, weights, &is_solid);
                    *cache = (here, *mask);
                }
                let fluid_weight = masked_kernel_weight::<SUP>(weights, *mask);
                if fluid_weight >= MIN_FLUID_WEIGHT {
                    *inverse = 1.0 / fluid_weight;
                    0
                } else {
                    *inverse = 0.0;
                    1
                }
            })
            .sum()
    }

    /// Whether marker `k` takes part in the forcing (see
    /// [`Stencils::restrict_to_fluid`]).
    pub fn is_active(&self, k: usize) -> bool {
        self.inverse_fluid_weight[k] > 0.0
    }

    /// The distinct support nodes of all markers in $z$ plane `z`, as
    /// indices within the plane (node $z\,n_x n_y + i$), in increasing order.
    pub fn plane_support(&self, z: usize) -> &[u32] {
        let count = self.support_count.get(z).copied().unwrap_or(0);
        &self.support[z * self.plane_len..][..count]
    }

    /// $\mathbf U_k$ from a vector field with one `[x, y, z]` per node
    /// (same units as the field), in parallel over markers. The
    /// interleaved layout puts a support row's four nodes, all three
    /// components, in two cache lines, where three blocks would need three
    /// to six.
    pub fn interpolate(&self, grid: &Grid, field: &[[f64; 3]], out: &mut [[f64; 3]]) {
        match self.kernel {
            Kernel::Peskin4 => self.interpolate_with::<4, 12>(grid, field, out),
            Kernel::Roma3 => self.interpolate_with::<3, 9>(grid, field, out),
        }
    }

    /// [`Stencils::interpolate`] for a kernel of `SUP` nodes per axis
    /// (`W` = 3 `SUP` values in a support row).
    fn interpolate_with<const SUP: usize, const W: usize>(
        &self,
        grid: &Grid,
        field: &[[f64; 3]],
        out: &mut [[f64; 3]],
    ) {
        let field = &field[..grid.nodes()];
        let len = self.len();
        out[..len]
            .par_iter_mut()
            .zip(self.nodes.par_iter())
            .zip(self.weights.par_iter())
            .zip(self.fluid_mask.par_iter())
            .zip(self.inverse_fluid_weight.par_iter())
            .with_min_len(MARKERS_PER_TASK)
            .for_each(|((((o, nodes), weights), &mask), &inv)| {
                // a kernel on fluid nodes only has m = 1 everywhere: its
                // rows of consecutive nodes take the factored sum
                if mask == fluid_mask_full::<SUP>() && rows_are_contiguous::<SUP>(nodes) {
                    *o = interpolate_rows::<SUP, W>(grid, nodes, weights, inv, field);
                    return;
                }
                let mut acc = [0.0; 3];
                let visit = |i: usize, _bit: u32, wt: f64| {
                    let u = &field[i];
                    acc[0] += wt * u[0];
                    acc[1] += wt * u[1];
                    acc[2] += wt * u[2];
                };
                for_each_weighted_node::<SUP>(grid, nodes, weights, inv, mask, visit);
                *o = acc;
            });
    }

    /// Add $\mathbf f = \sum_k \mathbf F_k \delta_h$ [N/m³] for marker forces
    /// `forces_n` [N], times `scale` (e.g. a unit conversion), into a
    /// 3-block field (the fluid's force field). In parallel over $z$
    /// planes, in the serial order per node (see [`Stencils`]).
    pub fn spread_add(&self, grid: &Grid, forces_n: &[[f64; 3]], scale: f64, field: &mut [f64]) {
        self.spread_planes(grid, forces_n, scale, grid.planes_mut(field));
    }

    /// [`Stencils::spread_add`] into a field with one `[x, y, z]` per node
    /// (e.g. $\Delta t/\rho$ times the force density, to move a velocity
    /// field read by [`Stencils::interpolate`]).
    pub fn spread_add_nodes(
        &self,
        grid: &Grid,
        forces_n: &[[f64; 3]],
        scale: f64,
        field: &mut [[f64; 3]],
    ) {
        let planes = field[..grid.nodes()].par_chunks_mut(grid.plane_len());
        self.spread_planes(grid, forces_n, scale, planes);
    }

    /// The spreading over the planes of either layout.
    fn spread_planes<P: PlaneAdd>(
        &self,
        grid: &Grid,
        forces_n: &[[f64; 3]],
        scale: f64,
        planes: impl IndexedParallelIterator<Item = P>,
    ) {
        assert_eq!(self.plane_len, grid.plane_len(), "stencils of another grid");
        assert!(forces_n.len() >= self.len(), "one force per marker");
        planes
            .enumerate()
            .for_each(|(z, mut plane)| match self.kernel {
                Kernel::Peskin4 => {
                    self.spread_plane::<4, 12, P>(grid, z, forces_n, scale, &mut plane)
                }
                Kernel::Roma3 => self.spread_plane::<3, 9, P>(grid, z, forces_n, scale, &mut plane),
            });
    }

    /// The spreading into $z$ plane `z`: the markers reaching it in
    /// increasing order, each over its support nodes in the plane.
    fn spread_plane<const SUP: usize, const W: usize, P: PlaneAdd>(
        &self,
        grid: &Grid,
        z: usize,
        forces_n: &[[f64; 3]],
        scale: f64,
        plane: &mut P,
    ) {
        let nx = grid.dims[0];
        let inv_h3 = 1.0 / grid.cell_volume_m3();
        let pl = self.plane_len;
        plane.cut(pl);
        for &e in &self.plane_markers[self.plane_start[z]..self.plane_start[z + 1]] {
            let (k, c) = (e as usize / MAX_SUPPORT, e as usize % MAX_SUPPORT);
            let (nodes, weights, mask) = (&self.nodes[k], &self.weights[k], self.fluid_mask[k]);
            let g = forces_n[k].map(|v| v * inv_h3 * self.inverse_fluid_weight[k] * scale);
            let x0 = nodes[0][0] as usize;
            let contiguous = rows_are_contiguous::<SUP>(nodes);
            let all_fluid = mask == fluid_mask_full::<SUP>();
            if all_fluid && contiguous {
                // factored: row b gains phi_y(b) phi_z(c) (phi_x(a) g)
                let mut v = [0.0; W];
                for a in 0..SUP {
                    for i in 0..3 {
                        v[3 * a + i] = weights[0][a] * g[i];
                    }
                }
                for b in 0..SUP {
                    let s = weights[1][b] * weights[2][c];
                    plane.add_scaled_row::<SUP, W>(nx * nodes[1][b] as usize + x0, s, &v);
                }
                continue;
            }
            for b in 0..SUP {
                let wyz = weights[1][b] * weights[2][c];
                let row = nx * nodes[1][b] as usize;
                // all fluid: m = 1 and w m = w exactly
                let wt: [f64; SUP] = std::array::from_fn(|a| {
                    let w = weights[0][a] * wyz;
                    if all_fluid {
                        w
                    } else {
                        w * fluid_share(mask, slot_bit(a, b, c))
                    }
                });
                if contiguous {
                    // the row's nodes are consecutive: whole-row array
                    // operations, node by node the same arithmetic
                    plane.add_row(row + x0, &wt, g);
                } else {
                    for a in 0..SUP {
                        plane.add(row + nodes[0][a] as usize, wt[a], g);
                    }
                }
            }
        }
    }
}

/// One $z$ plane of a vector field as the spreading adds to it: the
/// plane's slices of three blocks, or its run of `[x, y, z]` nodes.
trait PlaneAdd: Send {
    /// Cut to the plane's `len` nodes (so that one bound per row covers
    /// every component).
    fn cut(&mut self, len: usize);
    /// Node `i` gains `w g`.
    fn add(&mut self, i: usize, w: f64, g: [f64; 3]);
    /// The `SUP` consecutive nodes from `i` gain `w[a] g`.
    fn add_row<const SUP: usize>(&mut self, i: usize, w: &[f64; SUP], g: [f64; 3]);
    /// The `SUP` consecutive nodes from `i` gain `s v[a]`, `v` flattened
    /// node by node (`W` = 3 `SUP`).
    fn add_scaled_row<const SUP: usize, const W: usize>(&mut self, i: usize, s: f64, v: &[f64; W]);
}

impl PlaneAdd for [&mut [f64]; 3] {
    fn cut(&mut self, len: usize) {
        for b in self.iter_mut() {
            let block = std::mem::take(b);
            *b = &mut block[..len];
        }
    }

    #[inline(always)]
    fn add(&mut self, i: usize, w: f64, g: [f64; 3]) {
        for (b, g) in self.iter_mut().zip(g) {
            b[i] += w * g;
        }
    }

    #[inline(always)]
    fn add_row<const SUP: usize>(&mut self, i: usize, w: &[f64; SUP], g: [f64; 3]) {
        for (b, g) in self.iter_mut().zip(g) {
            add_row(&mut b[i..i + SUP], w, g);
        }
    }

    #[inline(always)]
    fn add_scaled_row<const SUP: usize, const W: usize>(&mut self, i: usize, s: f64, v: &[f64; W]) {
        for (k, b) in self.iter_mut().enumerate() {
            let row: &mut [f64; SUP] = (&mut b[i..i + SUP]).try_into().expect("SUP nodes");
            for a in 0..SUP {
                row[a] += s * v[3 * a + k];
            }
        }
    }
}

impl PlaneAdd for &mut [[f64; 3]] {
    fn cut(&mut self, len: usize) {
        let plane = std::mem::take(self);
        *self = &mut plane[..len];
    }

    #[inline(always)]
    fn add(&mut self, i: usize, w: f64, g: [f64; 3]) {
        let node = &mut self[i];
        for c in 0..3 {
            node[c] += w * g[c];
        }
    }

    #[inline(always)]
    fn add_row<const SUP: usize>(&mut self, i: usize, w: &[f64; SUP], g: [f64; 3]) {
        let row: &mut [[f64; 3]; SUP] = (&mut self[i..i + SUP]).try_into().expect("SUP nodes");
        for a in 0..SUP {
            for c in 0..3 {
                row[a][c] += w[a] * g[c];
            }
        }
    }
    #[inline(always)]
    fn add_scaled_row<const SUP: usize, const W: usize>(&mut self, i: usize, s: f64, v: &[f64; W]) {
        let row: &mut [f64; W] = self[i..i + SUP]
            .as_flattened_mut()
            .try_into()
            .expect("SUP nodes");
        for (r, v) in row.iter_mut().zip(v) {
            *r += s * v;
        }
    }
}

/// `row[a] += w[a] g` for the `SUP` consecutive nodes of a support row.
#[inline(always)]
fn add_row<const SUP: usize>(row: &mut [f64], w: &[f64; SUP], g: f64) {
    let row: &mut [f64; SUP] = row.try_into().expect("a row of SUP nodes");
    for a in 0..SUP {
        row[a] += w[a] * g;
    }
}

/// $m(\mathbf x) \in \{0, 1\}$ of support slot `bit` from a fluid mask.
#[inline(always)]
fn fluid_share(mask: u64, bit: u32) -> f64 {
    ((mask >> bit) & 1) as f64
}

/// Whether the `SUP` x nodes of a support are consecutive (the support
/// does not wrap around a periodic x axis), so that each support row is
/// one run of memory.
#[inline(always)]
fn rows_are_contiguous<const SUP: usize>(nodes: &[[u32; MAX_SUPPORT]; 3]) -> bool {
    let x0 = nodes[0][0];
    (1..SUP).all(|a| nodes[0][a] == x0 + a as u32)
}

/// $\mathbf U_k$ of a marker whose support is all fluid and whose rows are
/// consecutive, in factored form: with $s_{bc} = \phi_y(b)\,\phi_z(c)/W_k$,
/// $$U_k^i = \sum_a \phi_x(a) \sum_{b,c} s_{bc}\,u^i(x_0 + a, y_b, z_c).$$
/// The inner sum runs over the 16 rows, each row's `W` = 3 `SUP` values
/// (`SUP` nodes, three components) at once: one multiply-add per value
/// and no per-node weight. (An AVX-512 build of it was no faster: the
/// loads wait on the caches, not the arithmetic.)
#[inline(always)]
fn interpolate_rows<const SUP: usize, const W: usize>(
    grid: &Grid,
    nodes: &[[u32; MAX_SUPPORT]; 3],
    weights: &[[f64; MAX_SUPPORT]; 3],
    scale: f64,
    field: &[[f64; 3]],
) -> [f64; 3] {
    debug_assert_eq!(W, 3 * SUP);
    let x0 = nodes[0][0] as usize;
    let mut acc = [0.0; W];
    for c in 0..SUP {
        for b in 0..SUP {
            let s = weights[1][b] * weights[2][c] * scale;
            let row =
                x0 + grid.dims[0] * (nodes[1][b] as usize + grid.dims[1] * nodes[2][c] as usize);
            let values: &[f64; W] = field[row..row + SUP]
                .as_flattened()
                .try_into()
                .expect("a support row of SUP nodes");
            for (a, v) in acc.iter_mut().zip(values) {
                *a += s * v;
            }
        }
    }
    let mut u = [0.0; 3];
    for a in 0..SUP {
        for (i, ui) in u.iter_mut().enumerate() {
            *ui += weights[0][a] * acc[3 * a + i];
        }
    }
    u
}

/// The fluid mask of a support (bit [`slot_bit`] set where `is_solid` is
/// false).
#[inline(always)]
fn fluid_mask_at<const SUP: usize>(
    grid: &Grid,
    nodes: &[[u32; MAX_SUPPORT]; 3],
    weights: &[[f64; MAX_SUPPORT]; 3],
    is_solid: &impl Fn(usize) -> bool,
) -> u64 {
    let mut mask = 0;
    for_each_weighted_node::<SUP>(grid, nodes, weights, 1.0, ALL_FLUID, |i, bit, _| {
        if !is_solid(i) {
            mask |= 1 << bit;
        }
    });
    mask
}

/// $W_k = \sum_c \phi_z(c) \sum_b \phi_y(b) \sum_a m_{abc}\,\phi_x(a)$, the
/// kernel's weight on its fluid nodes (`mask`), in nested sums (short
/// chains of additions).
#[inline(always)]
fn masked_kernel_weight<const SUP: usize>(weights: &[[f64; MAX_SUPPORT]; 3], mask: u64) -> f64 {
    if mask == fluid_mask_full::<SUP>() {
        // every m = 1: each row's sum is the same, and 1 w = w exactly
        let wb: f64 = weights[0][..SUP].iter().sum();
        let wc: f64 = weights[1][..SUP].iter().map(|&wy| wy * wb).sum();
        return weights[2][..SUP].iter().map(|&wz| wz * wc).sum();
    }
    let mut w = 0.0;
    for c in 0..SUP {
        let mut wc = 0.0;
        for b in 0..SUP {
            let mut wb = 0.0;
            for (a, &wx) in weights[0][..SUP].iter().enumerate() {
                wb += fluid_share(mask, slot_bit(a, b, c)) * wx;
            }
            wc += weights[1][b] * wb;
        }
        w += weights[2][c] * wc;
    }
    w
}

/// The fluid mask of a marker whose `SUP`$^3$ support nodes are all fluid.
#[inline(always)]
const fn fluid_mask_full<const SUP: usize>() -> u64 {
    let mut mask = 0u64;
    let mut c = 0;
    while c < SUP {
        let mut b = 0;
        while b < SUP {
            let mut a = 0;
            while a < SUP {
                mask |= 1 << (a + MAX_SUPPORT * (b + MAX_SUPPORT * c));
                a += 1;
            }
            b += 1;
        }
        c += 1;
    }
    mask
}

/// Call `visit(i, bit, w)` for each node `i` of one marker's tensor support
/// (`nodes`, `weights` per axis, `SUP` slots each), with its slot's bit in
/// the fluid mask and its weight
/// $w = \phi(s_x - i)\,[\phi(s_y - j)\,\phi(s_z - k)\,\sigma]\,m$, $\sigma$ =
/// `scale` ($1/W_k$ for interpolation) and $m$ the node's fluid share from
/// `mask`. A support row of consecutive $x$ nodes is addressed from its
/// first node. The one loop over a support's nodes behind the general
/// interpolation and the reading of the fluid mask (spreading runs the same
/// loop a plane at a time, [`Stencils::spread_plane`]).
#[inline(always)]
fn for_each_weighted_node<const SUP: usize>(
    grid: &Grid,
    nodes: &[[u32; MAX_SUPPORT]; 3],
    weights: &[[f64; MAX_SUPPORT]; 3],
    scale: f64,
    mask: u64,
    mut visit: impl FnMut(usize, u32, f64),
) {
    let x0 = nodes[0][0] as usize;
    let contiguous = rows_are_contiguous::<SUP>(nodes);
    for c in 0..SUP {
        for b in 0..SUP {
            let wyz = weights[1][b] * weights[2][c] * scale;
            let row = grid.dims[0] * (nodes[1][b] as usize + grid.dims[1] * nodes[2][c] as usize);
            for a in 0..SUP {
                let i = if contiguous {
                    row + x0 + a
                } else {
                    row + nodes[0][a] as usize
                };
                let bit = slot_bit(a, b, c);
                visit(i, bit, weights[0][a] * wyz * fluid_share(mask, bit));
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
        let u: Vec<[f64; 3]> = (0..n).map(|_| [0, 1, 2].map(|_| lcg(seed) - 0.5)).collect();
        let mut uk = vec![[0.0; 3]; forces.len()];
        st.interpolate(g, &u, &mut uk);
        let grid_power: f64 =
            (0..3 * n).map(|j| f[j] * u[j % n][j / n]).sum::<f64>() * g.cell_volume_m3();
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
            let mut u = vec![[0.0; 3]; g.nodes()];
            for k in 0..g.dims[2] {
                for j in 0..g.dims[1] {
                    for i in 0..g.dims[0] {
                        let x = g.position_m([i, j, k]);
                        u[g.index([i, j, k])] = [1.0 + 2.0 * x[0], x[1] - 3.0 * x[2], 0.5];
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
            let u: Vec<[f64; 3]> = (0..n)
                .map(|j| [if is_solid(j) { 1e3 } else { 0.7 }; 3])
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

    /// The plane-parallel spreading and the marker-parallel interpolation
    /// give the same bits on one and on three threads (markers of
    /// neighbouring planes share nodes; a periodic axis shorter than the
    /// support visits a node twice per marker), and each plane lists every
    /// support node once.
    #[test]
    fn transfer_is_the_same_on_any_number_of_threads() {
        for (dims, periodic) in [([12, 10, 9], [false; 3]), ([5, 4, 3], [true; 3])] {
            let g = Grid::new([0.0; 3], 1e-3, dims, periodic).unwrap();
            let n = g.nodes();
            let mut seed = 11;
            let pts: Vec<[f64; 3]> = (0..400)
                .map(|_| {
                    [0, 1, 2].map(|a| {
                        let span = if periodic[a] {
                            dims[a] as f64
                        } else {
                            dims[a] as f64 - 5.0
                        };
                        1e-3 * (if periodic[a] { 0.0 } else { 2.5 } + span * lcg(&mut seed))
                    })
                })
                .collect();
            let forces = random_forces(pts.len(), &mut seed);
            let u: Vec<[f64; 3]> = (0..n)
                .map(|_| [0, 1, 2].map(|_| lcg(&mut seed) - 0.5))
                .collect();
            let run = |threads: usize| {
                crate::on_threads(threads, || {
                    let mut st = Stencils::with_capacity(Kernel::Peskin4, pts.len());
                    st.update(&g, &pts).unwrap();
                    st.restrict_to_fluid(&g, |i| i % 13 == 0);
                    let mut distinct = std::collections::BTreeSet::new();
                    for z in 0..dims[2] {
                        let support = st.plane_support(z);
                        assert!(support.windows(2).all(|w| w[0] < w[1]), "plane {z} sorted");
                        for &i in support {
                            assert!(distinct.insert(z * g.plane_len() + i as usize));
                        }
                    }
                    let mut reached = std::collections::BTreeSet::new();
                    for (nodes, weights) in st.nodes.iter().zip(&st.weights) {
                        for_each_weighted_node::<4>(
                            &g,
                            nodes,
                            weights,
                            1.0,
                            ALL_FLUID,
                            |i, _, _| {
                                reached.insert(i);
                            },
                        );
                    }
                    assert_eq!(reached, distinct);
                    let mut f = vec![0.0; 3 * n];
                    let mut v = u.clone();
                    st.spread_add(&g, &forces, 0.5, &mut f);
                    st.spread_add_nodes(&g, &forces, 2.0, &mut v);
                    let mut uk = vec![[0.0; 3]; pts.len()];
                    st.interpolate(&g, &v, &mut uk);
                    (f, v, uk)
                })
            };
            let (a, b) = (run(1), run(3));
            assert!(a.0.iter().any(|&x| x != 0.0));
            assert!(a.0 == b.0 && a.1 == b.1 && a.2 == b.2, "{dims:?}");
        }
    }

    /// Spread forces and interpolated values of stencils, for comparing
    /// two stencils bit for bit.
    fn transfer_bits(g: &Grid, st: &Stencils, forces: &[[f64; 3]]) -> (Vec<u64>, Vec<u64>) {
        let mut f = vec![0.0; 3 * g.nodes()];
        st.spread_add(g, forces, 1.0, &mut f);
        let u: Vec<[f64; 3]> = (0..g.nodes())
            .map(|i| [0, 1, 2].map(|a| ((i * 7 + a * 3) % 11) as f64 - 5.0))
            .collect();
        let mut uk = vec![[0.0; 3]; forces.len()];
        st.interpolate(g, &u, &mut uk);
        (
            f.iter().map(|v| v.to_bits()).collect(),
            uk.iter().flatten().map(|v| v.to_bits()).collect(),
        )
    }

    /// The plane index kept when no support moved, and the fluid masks kept
    /// for supports that stayed on the same nodes of the same geometry, give
    /// the same bits as stencils built afresh; a moved support or a new
    /// geometry label is read again.
    #[test]
    fn kept_plane_index_and_masks_equal_fresh_stencils() {
        for kernel in [Kernel::Peskin4, Kernel::Roma3] {
            let (g, pts, mut st) = setup(kernel, [false; 3]);
            let mut seed = 3;
            let forces = random_forces(pts.len(), &mut seed);
            let z_of = |i: usize| g.origin_m[2] + g.dx_m * (i / (g.dims[0] * g.dims[1])) as f64;
            let solid_low = |i: usize| z_of(i) < g.origin_m[2] + 3.6e-3;
            let solid_high = |i: usize| z_of(i) < g.origin_m[2] + 4.6e-3;
            st.restrict_to_fluid_of(&g, Some(1), solid_low);
            // small moves: most supports stay, some cross a node
            for (step, shift) in [0.0, 0.2e-3, 0.45e-3, 0.45e-3].into_iter().enumerate() {
                let moved: Vec<[f64; 3]> = pts
                    .iter()
                    .enumerate()
                    .map(|(k, p)| [p[0] + shift * (k % 3) as f64, p[1], p[2] + 0.5 * shift])
                    .collect();
                st.update(&g, &moved).unwrap();
                let mut fresh = Stencils::with_capacity(kernel, moved.len());
                fresh.update(&g, &moved).unwrap();
                // the geometry changes at the third step
                let (label, solid): (u64, &(dyn Fn(usize) -> bool + Sync)) = if step < 2 {
                    (1, &solid_low)
                } else {
                    (2, &solid_high)
                };
                let inactive = st.restrict_to_fluid_of(&g, Some(label), solid);
                assert_eq!(
                    inactive,
                    fresh.restrict_to_fluid(&g, solid),
                    "{kernel:?} {step}"
                );
                assert_eq!(st.fluid_mask, fresh.fluid_mask, "{kernel:?} {step}");
                assert_eq!(
                    transfer_bits(&g, &st, &forces),
                    transfer_bits(&g, &fresh, &forces),
                    "{kernel:?} step {step}"
                );
                for z in 0..g.dims[2] {
                    assert_eq!(st.plane_support(z), fresh.plane_support(z));
                }
            }
        }
    }
}
