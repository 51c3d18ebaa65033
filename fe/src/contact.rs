//! Frictionless penalty self-contact of a surface: the endocardium meeting
//! itself in a fold of a collapsing cavity.
//!
//! A surface node $p$ and a facet $f$ of the same surface that face each
//! other ([`crate::penetration::facing_pairs`]: opposed normals, $p$ projecting
//! inside one of $f$'s triangles $t$) have the signed gap
//! $g = (\mathbf x_p - \sum_i N_i\mathbf x_i)\cdot\hat{\mathbf n}_t$ (the $N_i$ the projection's
//! barycentric weights, $\hat{\mathbf n}_t$ into the cavity). The contact engages
//! below a clearance $\delta_p$, with the energy $\Pi = \phi(\delta_p - g)$ of a penalty
//! that grows as the cube of the overlap over the clearance band and as its
//! square beyond, where the flanks touch ([`smoothed_penalty`], $\varepsilon = \delta_p$):
//!
//! $$ \Pi \approx \tfrac12\,k_p\,\langle \tfrac12\delta_p - g\rangle_+^2 \;(g \le 0), \qquad
//!    k_p = \frac{\beta\,E}{h_p}\,A_p, \quad \delta_p = \gamma\,h_p, $$
//!
//! $A_p$ the node's reference tributary area [m^2], $h_p$ the mean over its
//! facets of $\sqrt{A_f}$ (the local facet size), $E$ [Pa] the wall's Young's
//! modulus, $\beta$ the penalty factor (the normal stiffness per unit area
//! is $\beta E/h$: a contact pressure $p_c$ sinks a node $p_c h/(\beta E)$ into the
//! penalty) and $\gamma$ the clearance factor. Each node takes one pair, the
//! facet of its candidates with the largest gap (a node over a shared edge
//! projects into both facets). With $\mathbf v = \partial g/\partial\mathbf x$ ($\hat{\mathbf n}_t$ on $p$,
//! $-N_i\hat{\mathbf n}_t$ on the triangle's nodes: exact, since moving a vertex within the
//! plane does not move it), the nodal forces (internal-force sign) and the
//! tangent are
//!
//! $$ \mathbf r = -\phi'\,\mathbf v, \qquad
//!    \mathbf K = \phi''\,\mathbf v\otimes\mathbf v - \phi'\,\frac{\partial^2 g}{\partial\mathbf x^2}, $$
//!
//! equal and opposite on the two flanks. The second term (the normal's rotation
//! and the projection's sliding, first order in the overlap) is taken by
//! central differences of $\mathbf v$: near a crease the wall's own stiffness
//! almost vanishes, and without it Newton cycles instead of converging. A
//! node pressed with a contact pressure $p_c$ sits at $g = \tfrac12\delta_p - p_c h/(\beta E)$: for
//! $p_c < \tfrac12\gamma\beta E$ it stays in front of the facet, and [`crate::penetration`]
//! finds nothing; a pair it does find is a contact the penalty could not hold.
//!
//! **Active set.** A Newton solve evaluates a list of candidate pairs that
//! only grows: the facing pairs within one facet size of each of its
//! iterates ([`SelfContact::candidates`]), gathered before each tangent;
//! the contact of a candidate switches on and off with its gap, and the
//! line search's trial states add no pairs. When the solve has converged,
//! the static solver checks for pairs in contact that were not candidates
//! ([`SelfContact::missed`]) and, if there are, solves again from there. The
//! contact couples nodes that share no element, so the matrix pattern grows
//! by the candidates' node pairs ([`SelfContact::links`]) first. The explicit
//! solver evaluates the forces alone, with candidates searched every few steps
//! ([`crate::solver::explicit::ExplicitSettings::self_contact_search_interval`]).
//!
//! **Limit.** A node's force is discontinuous where its projection leaves the
//! triangle (beyond the slack of [`crate::penetration::project_on_facet`]) and no
//! other candidate facet takes it over, as where the facet across the edge
//! does not face the node: the force drops to zero in one step. Measured on
//! seed 1's endo + mid at 48 x 20 x 6: one node 0.75 mm behind a facet on such
//! an edge, 1.8 N switched on and off by a step of 1e-7 m, stalls the static
//! solver's relaxation (cases/README.md, the mesh-convergence section).

use crate::assembly::global::Pattern;
use crate::element::quad4;
use crate::error::{FeError, check_positive, check_range};
use crate::model::Model;
use crate::penetration::{facet_size, facing_pairs, plane_projection, project_on_facet};

/// Penalty and clearance of [`SelfContact`] (dimensionless).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SelfContactSpec {
    /// $\beta$: normal stiffness $\beta E/h$ per unit area, in [0.1, 1000].
    pub penalty_factor: f64,
    /// $\gamma$: clearance $\gamma h$ at which the contact engages, in [0, 0.5].
    pub clearance_factor: f64,
}

impl Default for SelfContactSpec {
    /// $\beta = 10$ (a node under a contact pressure of 10 % of $E$ moves
    /// 1 % of its facet size into the penalty), $\gamma = 0.05$.
    fn default() -> Self {
        Self {
            penalty_factor: 10.0,
            clearance_factor: 0.05,
        }
    }
}

impl SelfContactSpec {
    fn validate(&self) -> Result<(), FeError> {
        check_range(
            "self_contact penalty_factor",
            self.penalty_factor,
            0.1,
            1000.0,
            true,
            true,
            "in [0.1, 1000]",
        )?;
        check_range(
            "self_contact clearance_factor",
            self.clearance_factor,
            0.0,
            0.5,
            true,
            true,
            "in [0, 0.5]",
        )?;
        Ok(())
    }
}

/// The self-contact of one surface of a model.
#[derive(Debug, Clone, PartialEq)]
pub struct SelfContact {
    faces: Vec<[usize; 4]>,
    /// Per node: $k_p$ [N/m], $\delta_p$ and $h_p$ [m] (0 off the surface).
    stiffness: Vec<f64>,
    clearance: Vec<f64>,
    size: Vec<f64>,
}

/// What [`SelfContact::add`] found.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactTotals {
    /// Nodes in contact ($g < \delta_p$ with one of their candidates).
    pub active_pairs: usize,
    /// Largest overlap $\delta_p - g$ [m].
    pub max_overlap_m: f64,
    /// Penalty energy $\sum\Pi$ [J].
    pub energy_j: f64,
}

impl Model {
    /// Puts surface set `surface` in frictionless penalty contact with itself
    /// (see [`crate::contact`]), with the wall's Young's modulus
    /// `youngs_modulus_pa` setting the penalty.
    pub fn set_self_contact(
        &mut self,
        surface: &str,
        youngs_modulus_pa: f64,
        spec: &SelfContactSpec,
    ) -> Result<(), FeError> {
        spec.validate()?;
        check_positive("self_contact youngs_modulus_pa", youngs_modulus_pa)?;
        let faces = self.mesh.surface_set(surface)?.to_vec();
        // A_p: the nodal areas; h_p: the mean of sqrt(A_f) over the node's facets
        let nn = self.mesh.nodes.len();
        let (mut area, mut h, mut count) = (vec![0.0f64; nn], vec![0.0f64; nn], vec![0u32; nn]);
        for f in &faces {
            let xf: [[f64; 3]; 4] = std::array::from_fn(|a| self.mesh.nodes[f[a]]);
            let na = quad4::nodal_area_vectors(&xf)
                .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt());
            let af: f64 = na.iter().sum();
            for a in 0..4 {
                area[f[a]] += na[a];
                h[f[a]] += af.sqrt();
                count[f[a]] += 1;
            }
        }
        for (hp, &c) in h.iter_mut().zip(&count) {
            *hp = if c > 0 { *hp / c as f64 } else { 0.0 };
        }
        let beta_e = spec.penalty_factor * youngs_modulus_pa;
        self.self_contact = Some(SelfContact {
            stiffness: area
                .iter()
                .zip(&h)
                .map(|(a, h)| if *h > 0.0 { beta_e * a / h } else { 0.0 })
                .collect(),
            clearance: h.iter().map(|h| spec.clearance_factor * h).collect(),
            size: h,
            faces,
        });
        Ok(())
    }
}

/// The gap $g$ of point $\mathbf x_p$ = `x[0]` to the plane of the triangle
/// `x[1..4]` and its gradient over the 12 coordinates,
/// $\partial g/\partial\mathbf x_p = \hat{\mathbf n}$, $\partial g/\partial\mathbf x_i = -N_i\hat{\mathbf n}$ ($N_i$ the
/// barycentric coordinates of the projection, not clamped).
fn gap_gradient(x: &[[f64; 3]; 4]) -> (f64, [f64; 12]) {
    let at = |i: usize| nalgebra::Vector3::from(x[i]);
    let (g, u, v, n) = plane_projection(at(0), [at(1), at(2), at(3)])
        .expect("a triangle that a node projects into has an area");
    let w = [1.0, -(1.0 - u - v), -u, -v];
    (g, std::array::from_fn(|k| w[k / 3] * n[k % 3]))
}

/// $\partial^2 g/\partial\mathbf x^2$ (12 x 12, symmetric) of [`gap_gradient`]'s gap by central
/// differences of its exact gradient, with a step of $10^{-6}$ of the
/// triangle's size: truncation of order $(10^{-6})^2$ and round-off of order
/// $10^{-16}/10^{-6}$ relative to the entries (estimates, not measured), far
/// below what Newton's rate notices.
fn gap_hessian(x: [[f64; 3]; 4]) -> [[f64; 12]; 12] {
    let size = (1..4)
        .flat_map(|a| (a + 1..4).map(move |b| (a, b)))
        .map(|(a, b)| {
            ((x[a][0] - x[b][0]).powi(2)
                + (x[a][1] - x[b][1]).powi(2)
                + (x[a][2] - x[b][2]).powi(2))
            .sqrt()
        })
        .fold(0.0f64, f64::max);
    let step = 1e-6 * size;
    let mut h = [[0.0; 12]; 12];
    for col in 0..12 {
        let (mut xp, mut xm) = (x, x);
        xp[col / 3][col % 3] += step;
        xm[col / 3][col % 3] -= step;
        let (gp, gm) = (gap_gradient(&xp).1, gap_gradient(&xm).1);
        for row in 0..12 {
            h[row][col] = (gp[row] - gm[row]) / (2.0 * step);
        }
    }
    for a in 0..12 {
        for b in a + 1..12 {
            let m = 0.5 * (h[a][b] + h[b][a]);
            h[a][b] = m;
            h[b][a] = m;
        }
    }
    h
}

/// The penalty $\phi(o)$ of an overlap $o = \delta - g > 0$ and its first two
/// derivatives, for stiffness `k` [N/m] and smoothing band `band` $= \varepsilon$ [m]:
/// cubic, $k o^3/(6\varepsilon)$, up to $o = \varepsilon$, then quadratic, $k(o^2/2 - \varepsilon o/2 + \varepsilon^2/6)$;
/// twice continuously differentiable ($\phi'' = k\,o/\varepsilon$, then $k$), so the
/// stiffness of a contact does not jump on or off (a pair switching in and
/// out of contact at every Newton iteration is what a jump causes). With
/// $\varepsilon = 0$ it is the plain $k o^2/2$.
fn smoothed_penalty(k: f64, o: f64, band: f64) -> (f64, f64, f64) {
    if o < band {
        (
            k * o.powi(3) / (6.0 * band),
            k * o * o / (2.0 * band),
            k * o / band,
        )
    } else {
        (
            k * (0.5 * o * o - 0.5 * band * o + band * band / 6.0),
            k * (o - 0.5 * band),
            k,
        )
    }
}

/// A node and a facet (index into the surface's facets) that may touch.
pub type Candidate = (usize, usize);

impl SelfContact {
    /// Facing node-facet pairs at `x` within one facet size of each other
    /// ($g < h$), sorted: the pairs a Newton solve from `x` evaluates.
    pub fn candidates(&self, x: &[[f64; 3]]) -> Vec<Candidate> {
        let mut out = Vec::new();
        self.candidates_into(x, &mut out);
        out
    }

    /// [`SelfContact::candidates`] into a reused buffer.
    pub fn candidates_into(&self, x: &[[f64; 3]], out: &mut Vec<Candidate>) {
        out.clear();
        facing_pairs(
            &self.faces,
            x,
            |_, size| size,
            |c| out.push((c.node, c.facet)),
        );
        out.sort_unstable();
    }

    /// Facing pairs at `x` in contact ($g < \delta_p$) that are not in the
    /// sorted `candidates`: their number and the first one's node.
    pub fn missed(&self, x: &[[f64; 3]], candidates: &[Candidate]) -> (usize, Option<usize>) {
        let (mut n, mut first) = (0, None);
        facing_pairs(
            &self.faces,
            x,
            |p, _| self.clearance[p],
            |c| {
                if candidates.binary_search(&(c.node, c.facet)).is_err() {
                    n += 1;
                    first.get_or_insert(c.node);
                }
            },
        );
        (n, first)
    }

    /// The largest fraction of the step `dx` (3 entries per node) that moves
    /// no surface node by more than its facet size $h_p$.
    pub fn step_limit(&self, dx: &[f64]) -> f64 {
        self.size
            .iter()
            .enumerate()
            .filter(|(_, h)| **h > 0.0)
            .map(|(p, _)| {
                let m = (dx[3 * p].powi(2) + dx[3 * p + 1].powi(2) + dx[3 * p + 2].powi(2)).sqrt();
                self.size[p] / m
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The node pairs (lower id first, sorted, unique) that `candidates`
    /// couple: each node with the nodes of its facet.
    pub fn links(&self, candidates: &[Candidate]) -> Vec<(usize, usize)> {
        let mut out: Vec<(usize, usize)> = candidates
            .iter()
            .flat_map(|&(p, f)| self.faces[f].map(|q| (p.min(q), p.max(q))))
            .filter(|(a, b)| a != b)
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Adds the forces of the `candidates` in contact at `x` to `residual`
    /// (free dofs only) and, with `tangent`, their stiffness to the matrix
    /// values; the pattern must hold the candidates' [`Self::links`].
    pub fn add(
        &self,
        x: &[[f64; 3]],
        candidates: &[Candidate],
        pat: &Pattern,
        residual: &mut [f64],
        mut tangent: Option<&mut [f64]>,
    ) -> ContactTotals {
        let mut tot = ContactTotals::default();
        // candidates are sorted by node: one pair per node, its largest gap
        for group in candidates.chunk_by(|a, b| a.0 == b.0) {
            let p = group[0].0;
            let Some(c) = group
                .iter()
                .filter_map(|&(_, fi)| {
                    let f = &self.faces[fi];
                    project_on_facet(x, p, fi, f, self.clearance[p], facet_size(f, x))
                })
                .max_by(|a, b| a.gap_m.total_cmp(&b.gap_m))
            else {
                continue;
            };
            let overlap = self.clearance[p] - c.gap_m;
            let (energy, force, stiffness) =
                smoothed_penalty(self.stiffness[p], overlap, self.clearance[p]);
            tot.energy_j += energy;
            tot.active_pairs += 1;
            tot.max_overlap_m = tot.max_overlap_m.max(overlap);
            // dg/dx: the normal on the node, -N_i times it on the triangle
            let nodes = [p, c.triangle[0], c.triangle[1], c.triangle[2]];
            let w = [1.0, -c.weights[0], -c.weights[1], -c.weights[2]];
            for (a, &na) in nodes.iter().enumerate() {
                for i in 0..3 {
                    let d = 3 * na + i;
                    if !pat.constrained[d] {
                        residual[d] -= force * w[a] * c.normal[i];
                    }
                }
            }
            let Some(values) = tangent.as_deref_mut() else {
                continue;
            };
            let h = gap_hessian(nodes.map(|n| x[n]));
            for (b, &nb) in nodes.iter().enumerate() {
                for j in 0..3 {
                    let col = 3 * nb + j;
                    if pat.constrained[col] {
                        continue;
                    }
                    for (a, &na) in nodes.iter().enumerate() {
                        let pos = pat
                            .position(3 * na, col)
                            .expect("contact pair in the pattern (SelfContact::links)");
                        for i in 0..3 {
                            if !pat.constrained[3 * na + i] {
                                let vv = w[a] * w[b] * c.normal[i] * c.normal[j];
                                values[pos + i] += stiffness * vv - force * h[3 * a + i][3 * b + j];
                            }
                        }
                    }
                }
            }
        }
        tot
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assembly::global::Pattern;

    /// Two unit squares facing each other across `gap` (the lower one's
    /// normal up), nodes 0-3 at z = 0 and 4-7 at z = gap.
    fn facing(gap: f64) -> (Vec<[usize; 4]>, Vec<[f64; 3]>) {
        let mut x = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        x.extend(x.clone().iter().map(|p| [p[0], p[1], gap]));
        (vec![[0, 1, 2, 3], [4, 7, 6, 5]], x)
    }

    fn contact(faces: Vec<[usize; 4]>, n: usize, k: f64, delta: f64) -> SelfContact {
        SelfContact {
            faces,
            stiffness: vec![k; n],
            clearance: vec![delta; n],
            size: vec![1.0; n],
        }
    }

    #[test]
    fn forces_balance_and_vanish_beyond_the_clearance() {
        let (f, x) = facing(0.05);
        let c = contact(f.clone(), 8, 100.0, 0.1);
        let links: Vec<(usize, usize)> = (0..8)
            .flat_map(|a| (a + 1..8).map(move |b| (a, b)))
            .collect();
        let pat = Pattern::dense_for_tests(8, &links);
        let mut r = vec![0.0; 24];
        let cand = c.candidates(&x);
        assert_eq!(cand.len(), 8);
        let t = c.add(&x, &cand, &pat, &mut r, None);
        // every node faces the other square at g = 0.05 < delta: 8 pairs
        assert_eq!(t.active_pairs, 8);
        assert!((t.max_overlap_m - 0.05).abs() < 1e-12);
        for i in 0..3 {
            let s: f64 = (0..8).map(|n| r[3 * n + i]).sum();
            assert!(s.abs() < 1e-9, "net force {i}: {s}");
        }
        // the upper square (normal -z) is pushed up: internal force -z on it
        assert!(r[3 * 4 + 2] < 0.0 && r[2] > 0.0);
        let (_, far) = facing(0.2);
        let mut r = vec![0.0; 24];
        assert_eq!(c.add(&far, &cand, &pat, &mut r, None).active_pairs, 0);
        assert!(r.iter().all(|v| *v == 0.0));
        // the same pairs are found as missed when they were not candidates
        assert_eq!(c.missed(&x, &[]).0, 8);
        assert_eq!(c.missed(&x, &cand).0, 0);
        assert_eq!(c.missed(&far, &[]).0, 0);
        // and link each node to the four nodes of the facet it faces
        assert_eq!(c.links(&cand).len(), 16);
    }

    #[test]
    fn tangent_is_the_derivative_of_the_forces() {
        // a small tilted square (nodes 4-7, normal about -z) over the middle
        // of a slightly warped unit square (nodes 0-3, normal about +z), its
        // nodes off the lower square's diagonal: each of them faces one
        // triangle, inside it, for any small motion of any node
        let mut x = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.02],
            [0.0, 1.0, 0.0],
        ];
        for (p, z) in [
            ([0.35, 0.45], 0.05),
            ([0.4, 0.6], 0.04),
            ([0.65, 0.6], 0.03),
            ([0.6, 0.4], 0.045),
        ] {
            x.push([p[0], p[1], z]);
        }
        let c = contact(vec![[0, 1, 2, 3], [4, 5, 6, 7]], 8, 100.0, 0.1);
        let links: Vec<(usize, usize)> = (0..8)
            .flat_map(|a| (a + 1..8).map(move |b| (a, b)))
            .collect();
        let pat = Pattern::dense_for_tests(8, &links);
        let mut r = vec![0.0; 24];
        let mut k = vec![0.0; pat.nnz()];
        let cand = c.candidates(&x);
        assert_eq!(c.add(&x, &cand, &pat, &mut r, Some(&mut k)).active_pairs, 4);
        let entry = |row: usize, col: usize| k[pat.position(3 * (row / 3), col).unwrap() + row % 3];
        let kmax = (0..24)
            .flat_map(|r| (0..24).map(move |c| (r, c)))
            .map(|(r, c)| entry(r, c).abs())
            .fold(0.0f64, f64::max);
        let mut geometric = 0.0f64;
        for col in 0..24 {
            let h = 1e-7;
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[col / 3][col % 3] += h;
            xm[col / 3][col % 3] -= h;
            let (mut rp, mut rm) = (vec![0.0; 24], vec![0.0; 24]);
            c.add(&xp, &cand, &pat, &mut rp, None);
            c.add(&xm, &cand, &pat, &mut rm, None);
            for row in 0..24 {
                let fd = (rp[row] - rm[row]) / (2.0 * h);
                let kij = entry(row, col);
                assert!(
                    (fd - kij).abs() <= 1e-6 * kmax,
                    "K[{row}][{col}] {fd} vs {kij}"
                );
                // entries of the normal's rotation: tangential rows and columns
                if row % 3 != 2 && col % 3 != 2 {
                    geometric = geometric.max(kij.abs());
                }
            }
        }
        // the rotation term is there (the overlaps are 5-7 % of the size)
        assert!(geometric > 1e-3 * kmax, "{geometric} of {kmax}");
    }

    #[test]
    fn gap_hessian_matches_the_plane_distance_of_a_rotated_triangle() {
        // g = z_p for the triangle in z = 0; lifting vertex a = (1, 0, 0) by
        // dz tilts the plane to height x dz, so g = z_p - x_p dz and
        // d2g/(dx_p dz_a) = -1
        // (vertex order with the normal along +z)
        let x = [
            [0.0, 0.5, 0.3],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0],
        ];
        assert!((gap_gradient(&x).0 - 0.3).abs() < 1e-15);
        let h = gap_hessian(x);
        assert!((h[0][5] + 1.0).abs() < 1e-6, "{}", h[0][5]);
        assert!((h[5][0] - h[0][5]).abs() < 1e-12);
    }

    #[test]
    fn smoothed_penalty_is_twice_continuously_differentiable() {
        let (k, band) = (3.0, 0.2);
        // derivatives by central differences, and continuity across the band's end
        for o in [0.05, 0.15, 0.2 - 1e-9, 0.2 + 1e-9, 0.3] {
            let h = 1e-6;
            let (_, f, s) = smoothed_penalty(k, o, band);
            let (ep, fp, _) = smoothed_penalty(k, o + h, band);
            let (em, fm, _) = smoothed_penalty(k, o - h, band);
            assert!((f - (ep - em) / (2.0 * h)).abs() < 1e-6, "force at {o}");
            assert!((s - (fp - fm) / (2.0 * h)).abs() < 1e-5, "stiffness at {o}");
        }
        let (e0, f0, s0) = smoothed_penalty(k, 0.0, band);
        assert_eq!((e0, f0, s0), (0.0, 0.0, 0.0));
        // beyond the band: k (o - band / 2), the plain penalty shifted by half the band
        let (_, f, s) = smoothed_penalty(k, 0.5, band);
        assert!((f - k * 0.4).abs() < 1e-12 && s == k);
        // no band: the plain quadratic
        assert_eq!(smoothed_penalty(k, 0.5, 0.0), (0.375, 1.5, 3.0));
    }

    #[test]
    fn a_spec_outside_its_range_is_refused() {
        let bad = SelfContactSpec {
            penalty_factor: 0.0,
            ..Default::default()
        };
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("penalty_factor"), "{e}");
    }
}
