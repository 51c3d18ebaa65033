//! Global assembly into a fixed compressed-sparse-column pattern.
//!
//! The pattern holds every node-to-node 3x3 block that shares an element,
//! over all $3N$ degrees of freedom (constrained ones included: their rows
//! and columns are replaced by the identity after assembly, which keeps the
//! matrix symmetric). Element contributions are scattered through per-element
//! offset tables built once. Elements are colored so that no two elements of
//! a color share a node; each color is assembled in parallel with rayon
//! without locks or atomics, and the result is bitwise independent of the
//! thread count.

use rayon::prelude::*;

use crate::assembly::local::{self, ElementInput, ReferencePoint};
use crate::element::hex8::{self, QP_XI};
use crate::element::quad4;
use crate::error::StepFailure;
use crate::model::Model;

/// Fixed sparsity pattern, scatter tables and element coloring of a model.
#[derive(Debug, Clone)]
pub struct Pattern {
    pub n: usize,
    pub col_ptr: Vec<u32>,
    pub row_idx: Vec<u32>,
    /// Position of each diagonal entry in `row_idx`.
    pub diag: Vec<u32>,
    /// Per element, per (a, b) node pair: offset of node a's rows within
    /// node b's columns (add `col_ptr[3 n_b + c] + r`).
    elem_offsets: Vec<[u32; 64]>,
    face_offsets: Vec<[u32; 16]>,
    /// Element ids per color.
    pub colors: Vec<Vec<u32>>,
    /// Per node, its (element, local node) pairs in color order: the order
    /// in which the colored scatter adds the elements' forces to it
    /// (`incidence[incidence_ptr[n]..incidence_ptr[n + 1]]`).
    incidence_ptr: Vec<u32>,
    incidence: Vec<(u32, u8)>,
    /// Constrained flag per dof.
    pub constrained: Vec<bool>,
    /// Body-force nodal loads at lambda = 1 [N].
    body_load: Vec<f64>,
}

struct SyncPtr(*mut f64);
unsafe impl Sync for SyncPtr {}
unsafe impl Send for SyncPtr {}

impl Pattern {
    pub fn new(model: &Model) -> Self {
        Self::with_links(model, &[])
    }

    /// The pattern of [`Pattern::new`] with the node pairs `links` coupled
    /// as well (a contact between nodes that share no element).
    pub fn with_links(model: &Model, links: &[(usize, usize)]) -> Self {
        let mesh = &model.mesh;
        let nn = mesh.nodes.len();
        let n = 3 * nn;
        // node adjacency (sorted, unique)
        let mut adj: Vec<Vec<u32>> = vec![Vec::new(); nn];
        for el in &mesh.elements {
            for &a in el {
                for &b in el {
                    adj[a].push(b as u32);
                }
            }
        }
        for &(a, b) in links {
            adj[a].push(b as u32);
            adj[b].push(a as u32);
        }
        for (i, l) in adj.iter_mut().enumerate() {
            l.push(i as u32);
            l.sort_unstable();
            l.dedup();
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        col_ptr.push(0u32);
        let mut row_idx = Vec::new();
        let mut diag = vec![0u32; n];
        for (b, l) in adj.iter().enumerate() {
            for c in 0..3 {
                for &a in l {
                    for r in 0..3 {
                        if a as usize == b && r == c {
                            diag[3 * b + c] = row_idx.len() as u32;
                        }
                        row_idx.push(3 * a + r as u32);
                    }
                }
                col_ptr.push(row_idx.len() as u32);
            }
        }
        let off = |a: usize, b: usize| -> u32 {
            3 * adj[b].binary_search(&(a as u32)).expect("adjacent") as u32
        };
        let elem_offsets = mesh
            .elements
            .iter()
            .map(|el| std::array::from_fn(|ab| off(el[ab / 8], el[ab % 8])))
            .collect();
        let face_offsets = model
            .pressure_faces
            .iter()
            .map(|(f, _)| std::array::from_fn(|ab| off(f[ab / 4], f[ab % 4])))
            .collect();
        // greedy coloring
        let mut node_elems: Vec<Vec<u32>> = vec![Vec::new(); nn];
        for (e, el) in mesh.elements.iter().enumerate() {
            for &a in el {
                if node_elems[a].last() != Some(&(e as u32)) {
                    node_elems[a].push(e as u32);
                }
            }
        }
        let mut color = vec![u32::MAX; mesh.elements.len()];
        let mut used: Vec<bool> = Vec::new();
        let mut colors: Vec<Vec<u32>> = Vec::new();
        for (e, el) in mesh.elements.iter().enumerate() {
            used.iter_mut().for_each(|u| *u = false);
            for &a in el {
                for &o in &node_elems[a] {
                    let c = color[o as usize];
                    if c != u32::MAX {
                        used[c as usize] = true;
                    }
                }
            }
            let c = used.iter().position(|u| !u).unwrap_or(used.len());
            if c == used.len() {
                used.push(false);
                colors.push(Vec::new());
            }
            color[e] = c as u32;
            colors[c].push(e as u32);
        }
        let mut per_node: Vec<Vec<(u32, u8)>> = vec![Vec::new(); nn];
        for c in &colors {
            for &e in c {
                for (a, &node) in mesh.elements[e as usize].iter().enumerate() {
                    per_node[node].push((e, a as u8));
                }
            }
        }
        let mut incidence_ptr = Vec::with_capacity(nn + 1);
        incidence_ptr.push(0u32);
        let mut incidence = Vec::with_capacity(8 * mesh.elements.len());
        for l in &per_node {
            incidence.extend_from_slice(l);
            incidence_ptr.push(incidence.len() as u32);
        }
        let mut constrained = vec![false; n];
        for &(d, _) in &model.prescribed {
            constrained[d] = true;
        }
        let mut body_load = vec![0.0; n];
        for (e, el) in mesh.elements.iter().enumerate() {
            let b = model.body_force[e];
            if b == [0.0; 3] {
                continue;
            }
            let x = mesh.element_coords(e, &mesh.nodes);
            for &xi in &QP_XI {
                let (_, det) = hex8::gradients(&x, xi);
                let nsh = hex8::shape(xi);
                for a in 0..8 {
                    for i in 0..3 {
                        body_load[3 * el[a] + i] += nsh[a] * b[i] * det;
                    }
                }
            }
        }
        Self {
            n,
            col_ptr,
            row_idx,
            diag,
            elem_offsets,
            face_offsets,
            colors,
            incidence_ptr,
            incidence,
            constrained,
            body_load,
        }
    }

    /// A bare pattern (no elements) for unit tests of the linear solvers.
    #[cfg(test)]
    pub(crate) fn from_csc_for_tests(n: usize, col_ptr: Vec<u32>, row_idx: Vec<u32>) -> Self {
        let diag = (0..n)
            .map(|c| {
                let (s, e) = (col_ptr[c] as usize, col_ptr[c + 1] as usize);
                (s + row_idx[s..e]
                    .iter()
                    .position(|&r| r as usize == c)
                    .expect("diagonal")) as u32
            })
            .collect();
        Self {
            n,
            col_ptr,
            row_idx,
            diag,
            elem_offsets: Vec::new(),
            face_offsets: Vec::new(),
            colors: Vec::new(),
            incidence_ptr: vec![0; n / 3 + 1],
            incidence: Vec::new(),
            constrained: vec![false; n],
            body_load: vec![0.0; n],
        }
    }

    /// A pattern of `nodes` nodes with the node pairs `links` and the
    /// diagonal blocks only, for unit tests of the contact terms.
    #[cfg(test)]
    pub(crate) fn dense_for_tests(nodes: usize, links: &[(usize, usize)]) -> Self {
        let mut adj: Vec<Vec<u32>> = (0..nodes as u32).map(|a| vec![a]).collect();
        for &(a, b) in links {
            adj[a].push(b as u32);
            adj[b].push(a as u32);
        }
        let mut col_ptr = vec![0u32];
        let mut row_idx = Vec::new();
        for l in adj.iter_mut() {
            l.sort_unstable();
            l.dedup();
        }
        for l in &adj {
            for _ in 0..3 {
                for &a in l {
                    row_idx.extend((0..3).map(|r| 3 * a + r));
                }
                col_ptr.push(row_idx.len() as u32);
            }
        }
        Self::from_csc_for_tests(3 * nodes, col_ptr, row_idx)
    }

    /// Position in `row_idx` (and the values) of row `row` of column `col`,
    /// if the pattern holds it. A node's three rows are contiguous, so for
    /// `row = 3 a` the rows `3 a + i` sit at the returned position + `i`.
    #[inline]
    pub fn position(&self, row: usize, col: usize) -> Option<usize> {
        let (s, e) = (self.col_ptr[col] as usize, self.col_ptr[col + 1] as usize);
        self.row_idx[s..e]
            .binary_search(&(row as u32))
            .ok()
            .map(|p| s + p)
    }

    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }
}

/// Mean dilatation $\bar J_e = v_e/V_e$ of every element at positions `x`
/// (0 for an element with a non-positive Gauss-point J).
pub fn mean_dilatations(model: &Model, x: &[[f64; 3]], out: &mut [f64]) {
    let mesh = &model.mesh;
    out.par_iter_mut().enumerate().for_each(|(e, o)| {
        let x0 = mesh.element_coords(e, &mesh.nodes);
        let xc = mesh.element_coords(e, x);
        let (mut v0, mut v) = (0.0, 0.0);
        let mut ok = true;
        for &xi in &QP_XI {
            let d0 = hex8::gradients(&x0, xi).1;
            let d = hex8::gradients(&xc, xi).1;
            ok &= d > 0.0;
            v0 += d0;
            v += d;
        }
        *o = if ok { v / v0 } else { 0.0 };
    });
}

/// Totals of one assembly.
#[derive(Debug, Clone, Copy, Default)]
pub struct AssemblyTotals {
    /// Strain energy [J] (elements + springs).
    pub strain_energy: f64,
    /// Norm of the external load vector on free dofs [N] (scale for tolerances).
    pub external_norm: f64,
}

/// Assembles the residual $\mathbf R = \mathbf f_{int}(\mathbf x) - \lambda\,\mathbf f_{ext}(\mathbf x)$
/// (zero on constrained dofs) and, when `TANGENT`, $\partial\mathbf R/\partial\mathbf x$
/// into `values` (identity rows/columns on constrained dofs).
/// Fails with the first inverted element (lowest id) if any J <= 0.
pub fn assemble<const TANGENT: bool>(
    model: &Model,
    pat: &Pattern,
    x: &[[f64; 3]],
    lambda: f64,
    values: &mut [f64],
    residual: &mut [f64],
) -> Result<AssemblyTotals, StepFailure> {
    assemble_with::<TANGENT>(
        model,
        pat,
        &Extras {
            x,
            lambda,
            multipliers: None,
            velocity: None,
            lift: None,
            reference_points: None,
        },
        values,
        residual,
        None,
        None,
    )
}

/// Optional inputs of [`assemble_with`].
#[derive(Clone, Copy)]
pub struct Extras<'a> {
    /// Current positions [m].
    pub x: &'a [[f64; 3]],
    /// Load factor.
    pub lambda: f64,
    /// Augmented-Lagrangian pressure multiplier per element [Pa].
    pub multipliers: Option<&'a [f64]>,
    /// Nodal velocities [m/s] and bulk viscosity (b1, b2), explicit only.
    pub velocity: Option<(&'a [[f64; 3]], [f64; 2])>,
    /// Pending motion $\Delta\mathbf u_c$ of the constrained dofs [m] (one entry per
    /// dof, read on constrained dofs only), tangent assemblies only: the free
    /// rows of the residual gain $\mathbf K_{fc}\,\Delta\mathbf u_c$ (element, pressure and
    /// spring terms; not the blocked cavity's) before the constrained columns
    /// are eliminated. Solving $\mathbf K_{ff}\Delta\mathbf x_f = -(\mathbf R_f + \mathbf K_{fc}\Delta\mathbf u_c)$ is then
    /// the Newton step that moves the prescribed nodes by $\Delta\mathbf u_c$ and
    /// the free ones consistently with the tangent at the current state.
    pub lift: Option<&'a [f64]>,
    /// The elements' reference Gauss-point data ([`local::reference_points`],
    /// one entry per element), if the caller keeps them (the explicit
    /// solver); `None` computes them per evaluation.
    pub reference_points: Option<&'a [[ReferencePoint; hex8::NQP]]>,
}

/// [`assemble`] with multipliers, velocities, and the external force
/// (pressure + body force, before constraints) written to `external` if given.
/// With `element_forces` (scratch, one entry per element; residual only) the
/// elements are evaluated in one parallel pass and gathered per node, with
/// the same bits as the colored scatter.
pub fn assemble_with<const TANGENT: bool>(
    model: &Model,
    pat: &Pattern,
    ex: &Extras<'_>,
    values: &mut [f64],
    residual: &mut [f64],
    mut external: Option<&mut [f64]>,
    element_forces: Option<&mut Vec<[f64; 24]>>,
) -> Result<AssemblyTotals, StepFailure> {
    let (x, lambda) = (ex.x, ex.lambda);
    debug_assert!(ex.lift.is_none_or(|l| l.len() == pat.n));
    let mesh = &model.mesh;
    residual.iter_mut().for_each(|r| *r = 0.0);
    if let Some(ext) = external.as_deref_mut() {
        ext.iter_mut().for_each(|r| *r = 0.0);
    }
    if TANGENT {
        values.iter_mut().for_each(|v| *v = 0.0);
    }
    let rp = SyncPtr(residual.as_mut_ptr());
    let vp = SyncPtr(values.as_mut_ptr());
    let mut energy = 0.0;
    let mut worst: Option<(usize, f64)> = None;
    // one element's internal force (and tangent): the element inputs at
    // the current state, then the local evaluation
    let element = |e: usize, f: &mut [f64; 24], k: &mut [[f64; 24]; 24]| {
        let x0 = mesh.element_coords(e, &mesh.nodes);
        let xc = mesh.element_coords(e, x);
        let active = model.active_at(e, lambda);
        let inp = ElementInput {
            reference: &x0,
            current: &xc,
            frames: &mesh.frames[e],
            material: model.material_of(e),
            active_tension: lambda * model.active_tension[e],
            active: active.as_ref(),
            pressure_multiplier: ex.multipliers.map_or(0.0, |m| m[e]),
            velocity: None,
            active_strain: None,
            reference_points: ex.reference_points.map(|r| &r[e]),
        };
        let fa_scaled: [[[f64; 3]; 3]; hex8::NQP];
        let inp = if let Some(all) = &model.active_strain {
            fa_scaled = std::array::from_fn(|q| {
                std::array::from_fn(|i| {
                    std::array::from_fn(|j| {
                        let id = if i == j { 1.0 } else { 0.0 };
                        id + lambda * (all[e][q][i][j] - id)
                    })
                })
            });
            ElementInput {
                active_strain: Some(&fa_scaled),
                ..inp
            }
        } else {
            inp
        };
        let vel;
        let inp = if let Some((v, b)) = ex.velocity {
            vel = mesh.element_coords(e, v);
            ElementInput {
                velocity: Some((&vel, b)),
                ..inp
            }
        } else {
            inp
        };
        local::evaluate::<TANGENT>(&inp, f, k, None)
    };
    let lowest_bad = |a: (f64, Option<(usize, f64)>), b: (f64, Option<(usize, f64)>)| {
        let bad = match (a.1, b.1) {
            (Some(p), Some(q)) => Some(if p.0 <= q.0 { p } else { q }),
            (p, q) => p.or(q),
        };
        (a.0 + b.0, bad)
    };
    match element_forces {
        Some(forces) if !TANGENT => {
            // every element in one parallel pass into its own slot, then
            // each node gathers its elements' forces in color order: the
            // sums of the colored scatter, bit for bit, with one parallel
            // region instead of one per color (their start-up cost was a
            // sixth of an explicit step of the 1,792-element LV)
            forces.resize(mesh.elements.len(), [0.0; 24]);
            let (e_sum, bad) = forces
                .par_iter_mut()
                .enumerate()
                .with_min_len(64)
                .map(|(e, f)| {
                    let mut k = [[0.0; 24]; 24];
                    let out = element(e, f, &mut k);
                    if out.min_j.is_nan() || out.min_j <= 0.0 || !out.energy.is_finite() {
                        (0.0, Some((e, out.min_j)))
                    } else {
                        (out.energy, None)
                    }
                })
                .reduce(|| (0.0, None), lowest_bad);
            energy += e_sum;
            worst = bad;
            if worst.is_none() {
                let forces = &*forces;
                residual
                    .par_chunks_mut(3)
                    .enumerate()
                    .with_min_len(64)
                    .for_each(|(node, r)| {
                        let (a, b) = (pat.incidence_ptr[node], pat.incidence_ptr[node + 1]);
                        for &(e, l) in &pat.incidence[a as usize..b as usize] {
                            let fe = &forces[e as usize];
                            for i in 0..3 {
                                r[i] += fe[3 * l as usize + i];
                            }
                        }
                    });
            }
        }
        _ => {
            for color in &pat.colors {
                let (e_sum, bad) = color
                    .par_iter()
                    .with_min_len(64)
                    .map(|&e| {
                        let e = e as usize;
                        let el = &mesh.elements[e];
                        let mut f = [0.0; 24];
                        let mut k = [[0.0; 24]; 24];
                        let out = element(e, &mut f, &mut k);
                        if out.min_j.is_nan() || out.min_j <= 0.0 || !out.energy.is_finite() {
                            return (0.0, Some((e, out.min_j)));
                        }
                        // SAFETY: elements of one color share no node, so no two
                        // threads write the same residual or matrix entry.
                        unsafe {
                            let r = &rp;
                            for a in 0..8 {
                                for i in 0..3 {
                                    *r.0.add(3 * el[a] + i) += f[3 * a + i];
                                }
                            }
                            if TANGENT {
                                let v = &vp;
                                let offs = &pat.elem_offsets[e];
                                for b in 0..8 {
                                    for c in 0..3 {
                                        let base = pat.col_ptr[3 * el[b] + c] as usize;
                                        for a in 0..8 {
                                            let p = base + offs[8 * a + b] as usize;
                                            for rr in 0..3 {
                                                *v.0.add(p + rr) += k[3 * a + rr][3 * b + c];
                                            }
                                        }
                                    }
                                }
                            }
                        }
                        (out.energy, None)
                    })
                    .reduce(|| (0.0, None), lowest_bad);
                energy += e_sum;
                if let Some(b) = bad {
                    worst = Some(match worst {
                        Some(w) if w.0 <= b.0 => w,
                        _ => b,
                    });
                }
            }
        }
    }
    if let Some((e, j)) = worst {
        let c = mesh.centroid(e, x);
        return Err(StepFailure::InvertedElement {
            element: e,
            jacobian: j,
            x: c[0],
            y: c[1],
            z: c[2],
        });
    }
    // follower pressure
    for (fi, (face, p)) in model.pressure_faces.iter().enumerate() {
        let xf: [[f64; 3]; 4] = std::array::from_fn(|a| x[face[a]]);
        let mut f = [0.0; 12];
        let mut k = [[0.0; 12]; 12];
        quad4::pressure_load(
            &xf,
            lambda * p,
            &mut f,
            if TANGENT { Some(&mut k) } else { None },
        );
        for a in 0..4 {
            for i in 0..3 {
                residual[3 * face[a] + i] -= f[3 * a + i];
            }
        }
        if let Some(ext) = external.as_deref_mut() {
            for a in 0..4 {
                for i in 0..3 {
                    ext[3 * face[a] + i] += f[3 * a + i];
                }
            }
        }
        if TANGENT {
            let offs = &pat.face_offsets[fi];
            for b in 0..4 {
                for c in 0..3 {
                    let base = pat.col_ptr[3 * face[b] + c] as usize;
                    for a in 0..4 {
                        let pos = base + offs[4 * a + b] as usize;
                        for rr in 0..3 {
                            values[pos + rr] -= k[3 * a + rr][3 * b + c];
                        }
                    }
                }
            }
        }
    }
    // body force and springs
    for d in 0..pat.n {
        residual[d] -= lambda * pat.body_load[d];
    }
    if let Some(ext) = external {
        for d in 0..pat.n {
            ext[d] += lambda * pat.body_load[d];
        }
    }
    for (nidx, &ks) in model.spring.iter().enumerate() {
        if ks == 0.0 {
            continue;
        }
        for i in 0..3 {
            let u = x[nidx][i] - mesh.nodes[nidx][i];
            residual[3 * nidx + i] += ks * u;
            energy += 0.5 * ks * u * u;
            if TANGENT {
                values[pat.diag[3 * nidx + i] as usize] += ks;
            }
        }
    }
    if let Some(c) = &model.shell_contact {
        energy += c.add(
            x,
            residual,
            if TANGENT { Some((pat, values)) } else { None },
        );
    }
    let mut ext2 = 0.0;
    for d in 0..pat.n {
        if pat.constrained[d] {
            residual[d] = 0.0;
        } else {
            let b = lambda * pat.body_load[d];
            ext2 += b * b;
        }
    }
    // pressure loads: facet-wise norm (a scale for the tolerance only)
    if !model.pressure_faces.is_empty() {
        let mut s2 = 0.0;
        for (face, p) in &model.pressure_faces {
            let xf: [[f64; 3]; 4] = std::array::from_fn(|a| x[face[a]]);
            let na = quad4::nodal_area_vectors(&xf);
            for a in 0..4 {
                for i in 0..3 {
                    let v = lambda * p * na[a][i];
                    s2 += v * v;
                }
            }
        }
        ext2 += s2;
    }
    if TANGENT {
        for col in 0..pat.n {
            let (s, e) = (pat.col_ptr[col] as usize, pat.col_ptr[col + 1] as usize);
            if pat.constrained[col] {
                let du = ex.lift.map_or(0.0, |l| l[col]);
                if du != 0.0 {
                    for p in s..e {
                        let row = pat.row_idx[p] as usize;
                        if !pat.constrained[row] {
                            residual[row] += values[p] * du;
                        }
                    }
                }
                values[s..e].iter_mut().for_each(|v| *v = 0.0);
                values[pat.diag[col] as usize] = 1.0;
            } else {
                for p in s..e {
                    if pat.constrained[pat.row_idx[p] as usize] {
                        values[p] = 0.0;
                    }
                }
            }
        }
    }
    Ok(AssemblyTotals {
        strain_energy: energy,
        external_norm: ext2.sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::MaterialSpec;
    use crate::mesh::EllipsoidSpec;
    use crate::model::{Constraint, Load, Part};

    /// Max |K_ij - K_ji| / max |K| over the assembled matrix.
    fn asymmetry(pat: &Pattern, v: &[f64]) -> f64 {
        let mut map = std::collections::HashMap::new();
        let mut kmax = 0.0f64;
        for c in 0..pat.n {
            for p in pat.col_ptr[c] as usize..pat.col_ptr[c + 1] as usize {
                map.insert((pat.row_idx[p] as usize, c), v[p]);
                kmax = kmax.max(v[p].abs());
            }
        }
        map.iter()
            .map(|(&(r, c), &a)| (a - map[&(c, r)]).abs())
            .fold(0.0, f64::max)
            / kmax
    }

    /// A coarse Land 2015 LV, neo-Hookean, 2 kPa on the endocardium, fixed base.
    fn pressurised_lv() -> Model {
        let mesh = EllipsoidSpec::land2015(12, 6, 2).build().unwrap();
        let mat = MaterialSpec::NeoHookeanAbaqus {
            c10_pa: 5e3,
            d1_per_pa: 1e-5,
            density_kg_m3: 1e3,
        };
        Model::new(
            mesh,
            vec![Part {
                element_set: "all".into(),
                material: mat,
            }],
            vec![Load::Pressure {
                surface: "endo".into(),
                pressure_pa: 2e3,
            }],
            vec![Constraint::fixed("base")],
        )
        .unwrap()
    }

    #[test]
    fn pressure_tangent_symmetric_when_surface_boundary_fixed() {
        let model = pressurised_lv();
        let pat = Pattern::new(&model);
        // a deformed, non-symmetric state
        let x: Vec<[f64; 3]> = model
            .mesh
            .nodes
            .iter()
            .map(|p| {
                if model.mesh.node_sets["base"]
                    .contains(&model.mesh.nodes.iter().position(|q| q == p).unwrap())
                {
                    *p
                } else {
                    [
                        p[0] * 1.05 + 1e-4 * p[2].sin(),
                        p[1] * 0.98 + 2e-4,
                        p[2] * 1.02 + 0.1 * p[0] * p[1] / 1e-2,
                    ]
                }
            })
            .collect();
        let mut v = vec![0.0; pat.nnz()];
        let mut r = vec![0.0; pat.n];
        assemble::<true>(&model, &pat, &x, 1.0, &mut v, &mut r).unwrap();
        let a = asymmetry(&pat, &v);
        assert!(a < 1e-12, "asymmetry {a}");
    }

    /// The one-pass assembly (per-element slots, gathered per node in
    /// color order) gives the residual and the external force of the
    /// colored scatter bit for bit, and the same first inverted element.
    #[test]
    fn one_pass_element_forces_equal_the_colored_scatter() {
        let model = pressurised_lv();
        let pat = Pattern::new(&model);
        assert!(pat.colors.len() > 1);
        let deform = |p: &[f64; 3], s: f64| {
            [
                p[0] * (1.0 + 0.05 * s) + 1e-4 * p[2].sin(),
                p[1] * (1.0 - 0.02 * s) + 2e-4,
                p[2] * (1.0 + 0.02 * s) + 0.1 * s * p[0] * p[1] / 1e-2,
            ]
        };
        let x: Vec<[f64; 3]> = model.mesh.nodes.iter().map(|p| deform(p, 1.0)).collect();
        let v: Vec<[f64; 3]> = model.mesh.nodes.iter().map(|p| deform(p, 0.3)).collect();
        let ex = Extras {
            x: &x,
            lambda: 0.7,
            multipliers: None,
            velocity: Some((&v, [0.06, 1.2])),
            lift: None,
            reference_points: None,
        };
        let run = |scratch: Option<&mut Vec<[f64; 24]>>| {
            let (mut r, mut e) = (vec![0.0; pat.n], vec![0.0; pat.n]);
            assemble_with::<false>(&model, &pat, &ex, &mut [], &mut r, Some(&mut e), scratch)
                .unwrap();
            (r, e)
        };
        let colored = run(None);
        let mut scratch = Vec::new();
        let one_pass = run(Some(&mut scratch));
        assert_eq!(scratch.len(), model.mesh.elements.len());
        for (a, b) in one_pass.0.iter().zip(&colored.0) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        assert_eq!(one_pass.1, colored.1);
        // an inverted element is found by both, the lowest id first
        let mut bad = x.clone();
        for &n in &model.mesh.elements[5] {
            bad[n] = [0.0; 3];
        }
        for &n in &model.mesh.elements[40] {
            bad[n] = [1.0, 0.0, 0.0];
        }
        let ex = Extras { x: &bad, ..ex };
        let fail = |scratch: Option<&mut Vec<[f64; 24]>>| {
            let mut r = vec![0.0; pat.n];
            match assemble_with::<false>(&model, &pat, &ex, &mut [], &mut r, None, scratch) {
                Err(StepFailure::InvertedElement { element, .. }) => element,
                other => panic!("{other:?}"),
            }
        };
        let first = fail(None);
        assert_eq!(fail(Some(&mut scratch)), first);
    }
}
