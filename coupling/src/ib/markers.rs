//! Lagrangian markers on a triangulated surface.
//!
//! Each triangle is split uniformly into $m^2$ congruent sub-triangles,
//! $m = \lceil \ell_{max}/(1.5\,s) \rceil$ with $\ell_{max}$ the triangle's
//! longest edge and $s$ the target spacing (about one lattice spacing),
//! and one marker sits at the centroid of each sub-triangle, carrying its
//! area $A_k = A_t/m^2$ [m²]. Centroids of sub-triangles that share an
//! edge are at most $\tfrac23$ of the longest median apart, below
//! $\ell_{max}/m \cdot \tfrac{2}{3}\cdot\tfrac{\sqrt3}{2}\cdot 1.5 \approx 0.87\,\ell_{max}/(1.5m)$,
//! so neighbouring markers are at most about $s$ apart, while a mesh of
//! right triangles with legs $h$ is not refined further (about two markers
//! per $h^2$; denser markers only slow the forcing iterations down).
//!
//! A marker keeps the barycentric coordinates $\lambda_{k,i}$ of its place in
//! the parent triangle, which fixes both directions of the transfer with the
//! surface mesh:
//! - position and velocity of a marker from the vertices (e.g. the FE
//!   endocardial nodes): $\mathbf X_k = \sum_i \lambda_{k,i}\,\mathbf x_{t(k),i}$;
//! - nodal forces from marker forces, the transpose:
//!   $\mathbf F_v = \sum_{k} \lambda_{k,i(v)}\,\mathbf F_k$, which conserves the
//!   total force and the moment about any point (barycentric weights
//!   reproduce linear functions).
//!
//! **Retraction.** A diffuse interface acts on the fluid as a wall displaced
//! towards the fluid: in the `ib-poiseuille` problem (Peskin 4-point, five
//! multi-direct iterations) the pipe carries the flow of a pipe $0.46\,h$
//! narrower ([`crate::delta::Kernel::effective_wall_offset_cells`]).
//! Following Breugem (J. Comput. Phys. 231, 2012, 4469), the markers may
//! be retracted by $r_d$ away from the fluid, so that the effective wall
//! lands on the surface: they sit on the offset surface of vertices
//! $\mathbf x_i - r_d\,\hat{\mathbf n}_i$ ($\hat{\mathbf n}_i$ the unit
//! vertex normal; the surfaces here are oriented with their area vectors
//! into the fluid) and carry its areas $A'_k$.
//!
//! A wall that moves with the surface's velocity but sits on the larger
//! offset surface would displace the offset surface's volume change,
//! $\Delta V + r_d\,\Delta A$, not the surface's: measured in the
//! `moving-wall-mass` problem (a first version that shifted each triangle's
//! markers along its own normal and imposed the surface velocity as it
//! is), the ejected volume was 6.7 % above the displaced one (2026-12-23).
//! The normal part of the marker velocity is therefore scaled by the area
//! ratio of the parent triangle, $A_t/A'_t$, so that the volume flux the
//! markers impose, $\sum_k A'_k\,\mathbf v_k\cdot\hat{\mathbf n}'_k$, is the
//! surface's $\sum_t A_t\,\mathbf v\cdot\hat{\mathbf n}_t$; the tangential part
//! is the surface's.

use crate::error::{CouplingError, positive};
use crate::surface::{self, norm, sub};

/// Markers on a surface: where they are, whom they belong to, their areas.
#[derive(Debug, Clone)]
pub struct MarkerSet {
    /// Parent triangle of each marker.
    pub triangle: Vec<usize>,
    /// Barycentric coordinates in the parent triangle (sum to 1).
    pub barycentric: Vec<[f64; 3]>,
    /// Current positions [m].
    pub position_m: Vec<[f64; 3]>,
    /// Current areas $A_k$ [m²].
    pub area_m2: Vec<f64>,
    /// Sub-division count $m$ of each triangle (for area updates).
    subdivisions: Vec<usize>,
    /// Retraction $r_d$ [m] away from the fluid (0: markers on the
    /// surface).
    retraction_m: f64,
    /// With a retraction: the offset surface's vertices [m] and the
    /// surface's unit vertex normals (scratch), and per triangle the unit
    /// normal of its offset and the area ratio $A_t/A'_t$.
    offset_vertices: Vec<[f64; 3]>,
    vertex_normals: Vec<[f64; 3]>,
    offset_normal: Vec<[f64; 3]>,
    flux_ratio: Vec<f64>,
}

impl MarkerSet {
    /// Markers on the surface (`vertices` [m], `triangles`) at most about
    /// `spacing_m` apart.
    pub fn from_surface(
        vertices: &[[f64; 3]],
        triangles: &[[usize; 3]],
        spacing_m: f64,
    ) -> Result<Self, CouplingError> {
        positive("ib.marker_spacing_m", spacing_m)?;
        surface::check(vertices, triangles)?;
        let mut set = MarkerSet {
            triangle: Vec::new(),
            barycentric: Vec::new(),
            position_m: Vec::new(),
            area_m2: Vec::new(),
            subdivisions: Vec::with_capacity(triangles.len()),
            retraction_m: 0.0,
            offset_vertices: Vec::new(),
            vertex_normals: Vec::new(),
            offset_normal: Vec::new(),
            flux_ratio: Vec::new(),
        };
        for (t, &tri) in triangles.iter().enumerate() {
            let p = tri.map(|i| vertices[i]);
            let longest = norm(sub(p[1], p[0]))
                .max(norm(sub(p[2], p[1])))
                .max(norm(sub(p[0], p[2])));
            let m = ((longest / (1.5 * spacing_m)).ceil() as usize).max(1);
            if m > 4096 {
                return Err(CouplingError::Mesh {
                    what: format!(
                        "triangle {t} has an edge of {longest:.3e} m, {m} marker spacings of {spacing_m:.3e} m; refine the mesh or raise the spacing"
                    ),
                });
            }
            set.subdivisions.push(m);
            let mf = m as f64;
            // sub-triangle (a, b) "up": corners (a,b), (a+1,b), (a,b+1) in
            // units of 1/m along the two edges; "down": (a+1,b), (a+1,b+1), (a,b+1)
            for a in 0..m {
                for b in 0..m - a {
                    let up = [(a as f64 + 1.0 / 3.0) / mf, (b as f64 + 1.0 / 3.0) / mf];
                    set.push_sub(t, up);
                    if a + b + 1 < m {
                        let down = [(a as f64 + 2.0 / 3.0) / mf, (b as f64 + 2.0 / 3.0) / mf];
                        set.push_sub(t, down);
                    }
                }
            }
        }
        set.update(vertices, triangles);
        Ok(set)
    }

    fn push_sub(&mut self, t: usize, st: [f64; 2]) {
        self.triangle.push(t);
        self.barycentric.push([1.0 - st[0] - st[1], st[0], st[1]]);
        self.position_m.push([0.0; 3]);
        self.area_m2.push(0.0);
    }

    /// Number of markers.
    pub fn len(&self) -> usize {
        self.triangle.len()
    }

    pub fn is_empty(&self) -> bool {
        self.triangle.is_empty()
    }

    /// Set the retraction $r_d$ [m], finite and at most `limit_m` in size
    /// (the caller's bound, e.g. one lattice spacing); it applies from the
    /// next [`MarkerSet::update`].
    pub fn set_retraction_m(
        &mut self,
        retraction_m: f64,
        limit_m: f64,
    ) -> Result<(), CouplingError> {
        if !(retraction_m.is_finite() && retraction_m.abs() <= limit_m) {
            return Err(CouplingError::OutOfRange {
                name: "ib.retraction",
                value: retraction_m,
                allowed: "finite, at most one lattice spacing in size",
            });
        }
        self.retraction_m = retraction_m;
        Ok(())
    }

    /// Move markers and their areas with the vertices (same topology).
    pub fn update(&mut self, vertices: &[[f64; 3]], triangles: &[[usize; 3]]) {
        let marker_surface = if self.retraction_m == 0.0 {
            vertices
        } else {
            surface::offset_along_normals(
                vertices,
                triangles,
                self.retraction_m,
                &mut self.vertex_normals,
                &mut self.offset_vertices,
            );
            self.offset_normal.resize(triangles.len(), [0.0; 3]);
            self.flux_ratio.resize(triangles.len(), 1.0);
            for (t, &tri) in triangles.iter().enumerate() {
                let a = norm(surface::area_vector(vertices, tri));
                let av = surface::area_vector(&self.offset_vertices, tri);
                let a_off = norm(av);
                (self.offset_normal[t], self.flux_ratio[t]) = if a_off > 0.0 {
                    (av.map(|x| x / a_off), a / a_off)
                } else {
                    ([0.0; 3], 1.0)
                };
            }
            &self.offset_vertices
        };
        for k in 0..self.triangle.len() {
            let t = self.triangle[k];
            let tri = triangles[t];
            self.position_m[k] = barycentric_combination(self.barycentric[k], tri, marker_surface);
            let m = self.subdivisions[t] as f64;
            self.area_m2[k] = norm(surface::area_vector(marker_surface, tri)) / (m * m);
        }
    }

    /// Marker values (e.g. displacements) from vertex values, by the
    /// barycentric weights.
    pub fn from_vertices(
        &self,
        triangles: &[[usize; 3]],
        vertex_values: &[[f64; 3]],
        out: &mut [[f64; 3]],
    ) {
        for k in 0..self.len() {
            out[k] = barycentric_combination(
                self.barycentric[k],
                triangles[self.triangle[k]],
                vertex_values,
            );
        }
    }

    /// Marker velocities [m/s] from vertex velocities: the barycentric
    /// combination, its normal part scaled by $A_t/A'_t$ when the markers
    /// are retracted (see the module documentation), as of the last
    /// [`MarkerSet::update`].
    pub fn velocities_from_vertices(
        &self,
        triangles: &[[usize; 3]],
        vertex_velocity_m_s: &[[f64; 3]],
        out: &mut [[f64; 3]],
    ) {
        self.from_vertices(triangles, vertex_velocity_m_s, out);
        if self.retraction_m == 0.0 {
            return;
        }
        for (k, v) in out.iter_mut().enumerate().take(self.len()) {
            let t = self.triangle[k];
            let n = self.offset_normal[t];
            let vn = (1.0 - self.flux_ratio[t]) * (v[0] * n[0] + v[1] * n[1] + v[2] * n[2]);
            *v = [0, 1, 2].map(|a| v[a] - vn * n[a]);
        }
    }

    /// Vertex sums (e.g. nodal forces [N]) of marker values: the transpose
    /// of [`MarkerSet::from_vertices`]. Overwrites `out[..n_vertices]`.
    pub fn to_vertices(
        &self,
        triangles: &[[usize; 3]],
        marker_values: &[[f64; 3]],
        out: &mut [[f64; 3]],
    ) {
        for o in out.iter_mut() {
            *o = [0.0; 3];
        }
        for k in 0..self.len() {
            let tri = triangles[self.triangle[k]];
            let l = self.barycentric[k];
            for i in 0..3 {
                for a in 0..3 {
                    out[tri[i]][a] += l[i] * marker_values[k][a];
                }
            }
        }
    }

    /// The lumped $L^2$ projection of marker forces $\mathbf F_k$ [N] on
    /// piecewise-linear tractions of the surface mesh: vertex tractions
    /// $\mathbf t_v = \sum_k \lambda_{k,v}\mathbf F_k / \sum_k \lambda_{k,v} A_k$ [Pa],
    /// then $\mathbf F'_k = A_k \sum_v \lambda_{k,v}\,\mathbf t_v$. It keeps the
    /// total force ($\sum_k \mathbf F'_k = \sum_k \mathbf F_k$) and the part of
    /// the forces the surface mesh resolves, and drops the variation between
    /// markers of one triangle. `vertex_load` and `vertex_area` are scratch
    /// of one entry per vertex.
    pub fn project_on_vertex_tractions(
        &self,
        triangles: &[[usize; 3]],
        forces_n: &[[f64; 3]],
        vertex_load: &mut [[f64; 3]],
        vertex_area: &mut [f64],
        out: &mut [[f64; 3]],
    ) {
        self.to_vertices(triangles, forces_n, vertex_load);
        vertex_area.iter_mut().for_each(|a| *a = 0.0);
        for k in 0..self.len() {
            let tri = triangles[self.triangle[k]];
            for i in 0..3 {
                vertex_area[tri[i]] += self.barycentric[k][i] * self.area_m2[k];
            }
        }
        for (t, &a) in vertex_load.iter_mut().zip(vertex_area.iter()) {
            let inv = if a > 0.0 { 1.0 / a } else { 0.0 };
            *t = t.map(|x| x * inv);
        }
        self.from_vertices(triangles, vertex_load, out);
        for (o, &a) in out.iter_mut().zip(&self.area_m2) {
            *o = o.map(|x| x * a);
        }
    }
}

#[inline]
fn barycentric_combination(l: [f64; 3], tri: [usize; 3], values: &[[f64; 3]]) -> [f64; 3] {
    [0, 1, 2]
        .map(|a| l[0] * values[tri[0]][a] + l[1] * values[tri[1]][a] + l[2] * values[tri[2]][a])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::{dot, uv_sphere};

    #[test]
    fn markers_cover_the_area_and_are_spaced_as_asked() {
        let (v, t) = uv_sphere([0.0; 3], 0.02, 12, 24);
        let h = 1e-3;
        let set = MarkerSet::from_surface(&v, &t, h).unwrap();
        let mesh_area: f64 = t
            .iter()
            .map(|&tri| norm(surface::area_vector(&v, tri)))
            .sum();
        let marker_area: f64 = set.area_m2.iter().sum();
        assert!((marker_area / mesh_area - 1.0).abs() < 1e-12);
        // nearest-neighbour distance of every marker <= spacing
        let mut worst: f64 = 0.0;
        for k in (0..set.len()).step_by(37) {
            let mut best = f64::INFINITY;
            for j in 0..set.len() {
                if j != k {
                    best = best.min(norm(sub(set.position_m[k], set.position_m[j])));
                }
            }
            worst = worst.max(best);
        }
        assert!(worst <= h, "nearest-neighbour distance {worst} > {h}");
        // markers lie on the flat triangles, inside the sphere
        for p in &set.position_m {
            assert!(norm(*p) <= 0.02 + 1e-12);
        }
    }

    /// The projection on vertex tractions keeps a uniform traction and the
    /// total force of any marker forces, and removes a pattern that
    /// alternates between the markers of each triangle.
    #[test]
    fn projection_on_vertex_tractions_keeps_what_the_mesh_resolves() {
        let (v, t) = uv_sphere([0.0; 3], 0.01, 6, 10);
        let set = MarkerSet::from_surface(&v, &t, 1e-3).unwrap();
        let (mut load, mut area) = (vec![[0.0; 3]; v.len()], vec![0.0; v.len()]);
        let mut out = vec![[0.0; 3]; set.len()];
        let traction = [120.0, -35.0, 8.0];
        let uniform: Vec<[f64; 3]> = set
            .area_m2
            .iter()
            .map(|&a| traction.map(|x| x * a))
            .collect();
        set.project_on_vertex_tractions(&t, &uniform, &mut load, &mut area, &mut out);
        for (o, u) in out.iter().zip(&uniform) {
            for a in 0..3 {
                assert!((o[a] - u[a]).abs() <= 1e-12 * traction[a].abs().max(1.0) * 1e-2);
            }
        }
        let any: Vec<[f64; 3]> = (0..set.len())
            .map(|k| {
                [
                    (k as f64 * 0.7).cos(),
                    1.0 + (k % 3) as f64,
                    -(k as f64 * 0.11).sin(),
                ]
            })
            .map(|f| f.map(|x| x * 1e-3))
            .collect();
        set.project_on_vertex_tractions(&t, &any, &mut load, &mut area, &mut out);
        for a in 0..3 {
            let before: f64 = any.iter().map(|f| f[a]).sum();
            let after: f64 = out.iter().map(|f| f[a]).sum();
            assert!((before - after).abs() < 1e-12, "{before} {after}");
        }
        // + and - on alternate markers of each triangle (an even count
        // per triangle), a pattern at the marker scale
        let mut first = vec![usize::MAX; t.len()];
        let alternating: Vec<[f64; 3]> = (0..set.len())
            .map(|k| {
                let tri = set.triangle[k];
                if first[tri] == usize::MAX {
                    first[tri] = k;
                }
                let sign = if (k - first[tri]) % 2 == 0 { 1.0 } else { -1.0 };
                [0.0, 0.0, sign * set.area_m2[k]]
            })
            .collect();
        set.project_on_vertex_tractions(&t, &alternating, &mut load, &mut area, &mut out);
        let norm = |f: &[[f64; 3]]| f.iter().map(|x| x[2] * x[2]).sum::<f64>().sqrt();
        assert!(
            norm(&out) < 0.2 * norm(&alternating),
            "{} of {}",
            norm(&out),
            norm(&alternating)
        );
    }

    /// Retracted markers sit $r_d$ outside a sphere seen from the fluid
    /// inside (area vectors inward), carry the offset sphere's area, and
    /// impose the surface's volume flux, not the larger offset surface's;
    /// a tangential velocity is passed unchanged.
    #[test]
    fn retracted_markers_keep_the_surface_volume_flux() {
        let r = 0.01;
        let (v, t_out) = uv_sphere([0.0; 3], r, 12, 24);
        // inward area vectors: the fluid is inside
        let t: Vec<[usize; 3]> = t_out.iter().map(|t| [t[0], t[2], t[1]]).collect();
        let h = 1e-3;
        let mut set = MarkerSet::from_surface(&v, &t, h).unwrap();
        let rd = 0.46 * h;
        assert!(set.set_retraction_m(1.5 * h, h).is_err());
        set.set_retraction_m(rd, h).unwrap();
        set.update(&v, &t);
        for p in &set.position_m {
            let d = norm(*p);
            // on the offset of the flat triangles: between the offset
            // polyhedron's faces and its vertices' sphere
            assert!(d > r + rd - 0.02 * r && d <= r + rd + 1e-12, "{d}");
        }
        let area: f64 = set.area_m2.iter().sum();
        let area0: f64 = t
            .iter()
            .map(|&tri| norm(surface::area_vector(&v, tri)))
            .sum();
        let expected = area0 * ((r + rd) / r).powi(2);
        assert!((area / expected - 1.0).abs() < 1e-3, "{area} {expected}");
        // a contraction at 0.2 m/s: the surface's flux sum_t A_t v.n_t
        let radial: Vec<[f64; 3]> = v.iter().map(|x| x.map(|c| -0.2 * c / r)).collect();
        let surface_flux: f64 = t
            .iter()
            .map(|&tri| {
                let a = surface::area_vector(&v, tri);
                let vm = barycentric_combination([1.0 / 3.0; 3], tri, &radial);
                dot(a, vm)
            })
            .sum();
        let mut mv = vec![[0.0; 3]; set.len()];
        set.velocities_from_vertices(&t, &radial, &mut mv);
        let marker_flux: f64 = (0..set.len())
            .map(|k| set.area_m2[k] * dot(mv[k], set.offset_normal[set.triangle[k]]))
            .sum();
        assert!(
            (marker_flux / surface_flux - 1.0).abs() < 1e-3,
            "{marker_flux} {surface_flux}"
        );
        // without the scaling the offset sphere would carry (1 + rd/r)^2
        let mut plain = vec![[0.0; 3]; set.len()];
        set.from_vertices(&t, &radial, &mut plain);
        let plain_flux: f64 = (0..set.len())
            .map(|k| set.area_m2[k] * dot(plain[k], set.offset_normal[set.triangle[k]]))
            .sum();
        assert!(plain_flux / surface_flux > 1.0 + 1.5 * rd / r);
        // a rigid rotation about z is tangential: unchanged
        let spin: Vec<[f64; 3]> = v.iter().map(|x| [-x[1], x[0], 0.0]).collect();
        set.velocities_from_vertices(&t, &spin, &mut mv);
        set.from_vertices(&t, &spin, &mut plain);
        for (a, b) in mv.iter().zip(&plain) {
            assert!(norm(sub(*a, *b)) < 0.05 * norm(*b).max(1e-12));
        }
    }

    #[test]
    fn vertex_transfer_is_a_transpose_pair_and_conserves_force() {
        let (v, t) = uv_sphere([0.0; 3], 0.01, 6, 10);
        let set = MarkerSet::from_surface(&v, &t, 1.5e-3).unwrap();
        let vertex_u: Vec<[f64; 3]> = (0..v.len())
            .map(|i| [(i as f64).sin(), (i as f64 * 0.3).cos(), 0.1 * i as f64])
            .collect();
        let marker_f: Vec<[f64; 3]> = (0..set.len())
            .map(|k| [(k as f64 * 0.7).cos(), 1.0, -(k as f64 * 0.11).sin()])
            .collect();
        let mut marker_u = vec![[0.0; 3]; set.len()];
        set.from_vertices(&t, &vertex_u, &mut marker_u);
        let mut vertex_f = vec![[0.0; 3]; v.len()];
        set.to_vertices(&t, &marker_f, &mut vertex_f);
        let lhs: f64 = marker_u
            .iter()
            .zip(&marker_f)
            .map(|(a, b)| dot(*a, *b))
            .sum();
        let rhs: f64 = vertex_u
            .iter()
            .zip(&vertex_f)
            .map(|(a, b)| dot(*a, *b))
            .sum();
        assert!((lhs - rhs).abs() < 1e-10 * lhs.abs().max(1.0));
        for a in 0..3 {
            let fm: f64 = marker_f.iter().map(|f| f[a]).sum();
            let fv: f64 = vertex_f.iter().map(|f| f[a]).sum();
            assert!((fm - fv).abs() < 1e-10);
        }
    }
}
