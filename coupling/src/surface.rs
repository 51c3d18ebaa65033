//! Triangulated surfaces: areas, normals, enclosed volume.
//!
//! A surface is a list of vertices [m] and of triangles, each three vertex
//! indices ordered counter-clockwise seen from the side the normal points
//! to. For the endocardium the normal points into the cavity (the fluid).

use crate::error::CouplingError;

/// $\mathbf a \times \mathbf b$.
#[inline]
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// $\mathbf a \cdot \mathbf b$.
#[inline]
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// $\mathbf a - \mathbf b$.
#[inline]
pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// $|\mathbf a|$.
#[inline]
pub fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// Check that every triangle names existing, distinct vertices and that
/// every vertex is finite.
pub fn check(vertices: &[[f64; 3]], triangles: &[[usize; 3]]) -> Result<(), CouplingError> {
    for (v, p) in vertices.iter().enumerate() {
        if p.iter().any(|x| !x.is_finite()) {
            return Err(CouplingError::Mesh {
                what: format!("vertex {v} is not finite: {p:?}"),
            });
        }
    }
    for (t, tri) in triangles.iter().enumerate() {
        if tri.iter().any(|&i| i >= vertices.len()) {
            return Err(CouplingError::Mesh {
                what: format!(
                    "triangle {t} = {tri:?} names a vertex >= {}",
                    vertices.len()
                ),
            });
        }
        if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
            return Err(CouplingError::Mesh {
                what: format!("triangle {t} = {tri:?} repeats a vertex"),
            });
        }
    }
    Ok(())
}

/// Area vector $\frac12 (\mathbf x_1 - \mathbf x_0)\times(\mathbf x_2 - \mathbf x_0)$ [m²].
#[inline]
pub fn area_vector(vertices: &[[f64; 3]], tri: [usize; 3]) -> [f64; 3] {
    let c = cross(
        sub(vertices[tri[1]], vertices[tri[0]]),
        sub(vertices[tri[2]], vertices[tri[0]]),
    );
    [0.5 * c[0], 0.5 * c[1], 0.5 * c[2]]
}

/// Volume enclosed by a closed, consistently oriented surface [m³], by the
/// divergence theorem: $V = \frac16 \sum_t \mathbf x_0\cdot(\mathbf x_1\times\mathbf x_2)$.
/// Positive when the normals point outward; for an endocardium whose
/// normals point into the cavity, it is the negative of the cavity volume.
pub fn enclosed_volume(vertices: &[[f64; 3]], triangles: &[[usize; 3]]) -> f64 {
    triangles
        .iter()
        .map(|t| dot(vertices[t[0]], cross(vertices[t[1]], vertices[t[2]])) / 6.0)
        .sum()
}

/// Area attributed to each vertex [m²]: one third of each incident
/// triangle. Sums to the surface area. Writes `out[..vertices.len()]`.
pub fn vertex_areas(vertices: &[[f64; 3]], triangles: &[[usize; 3]], out: &mut [f64]) {
    for o in out.iter_mut().take(vertices.len()) {
        *o = 0.0;
    }
    for &t in triangles {
        let a = norm(area_vector(vertices, t)) / 3.0;
        for &v in &t {
            out[v] += a;
        }
    }
}

/// Unit vertex normals: the normalised sum of incident area vectors
/// (area-weighted). Writes `out[..vertices.len()]`.
pub fn vertex_normals(vertices: &[[f64; 3]], triangles: &[[usize; 3]], out: &mut [[f64; 3]]) {
    for o in out.iter_mut().take(vertices.len()) {
        *o = [0.0; 3];
    }
    for &t in triangles {
        let a = area_vector(vertices, t);
        for &v in &t {
            for k in 0..3 {
                out[v][k] += a[k];
            }
        }
    }
    for o in out.iter_mut().take(vertices.len()) {
        let l = norm(*o);
        if l > 0.0 {
            *o = o.map(|x| x / l);
        }
    }
}

/// The surface offset by `distance_m` against its unit vertex normals,
/// $\mathbf x_i - d\,\hat{\mathbf n}_i$ (away from the side the area vectors
/// point to): `normals` is scratch of one entry per vertex, `out` gets
/// one position per vertex [m].
pub fn offset_along_normals(
    vertices: &[[f64; 3]],
    triangles: &[[usize; 3]],
    distance_m: f64,
    normals: &mut Vec<[f64; 3]>,
    out: &mut Vec<[f64; 3]>,
) {
    normals.resize(vertices.len(), [0.0; 3]);
    vertex_normals(vertices, triangles, normals);
    out.clear();
    out.extend(
        vertices
            .iter()
            .zip(normals.iter())
            .map(|(x, n)| [0, 1, 2].map(|a| x[a] - distance_m * n[a])),
    );
}

/// An orthonormal basis $(\mathbf e_1, \mathbf e_2)$ of the plane normal
/// to the unit vector `n`, $\mathbf e_1 \perp$ the coordinate axis least
/// aligned with `n`, $\mathbf e_2 = \mathbf n \times \mathbf e_1$.
pub fn tangent_basis(n: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let axis = if n[0].abs() <= n[1].abs() && n[0].abs() <= n[2].abs() {
        [1.0, 0.0, 0.0]
    } else if n[1].abs() <= n[2].abs() {
        [0.0, 1.0, 0.0]
    } else {
        [0.0, 0.0, 1.0]
    };
    let e1 = cross(n, axis);
    let l1 = norm(e1);
    let e1 = e1.map(|x| x / l1);
    (e1, cross(n, e1))
}

/// Each vertex's neighbours over the triangles' edges, in compressed rows.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct VertexNeighbours {
    offsets: Vec<usize>,
    indices: Vec<usize>,
}

impl VertexNeighbours {
    pub fn of(vertices: usize, triangles: &[[usize; 3]]) -> Self {
        let mut lists = vec![Vec::new(); vertices];
        for t in triangles {
            for e in 0..3 {
                let (a, b) = (t[e], t[(e + 1) % 3]);
                lists[a].push(b);
                lists[b].push(a);
            }
        }
        let mut offsets = Vec::with_capacity(vertices + 1);
        let mut indices = Vec::new();
        offsets.push(0);
        for mut l in lists {
            l.sort_unstable();
            l.dedup();
            indices.extend(l);
            offsets.push(indices.len());
        }
        VertexNeighbours { offsets, indices }
    }

    pub fn of_vertex(&self, v: usize) -> &[usize] {
        &self.indices[self.offsets[v]..self.offsets[v + 1]]
    }
}

/// Principal curvatures [1/m] at each vertex, of the shape operator
/// $S = -\nabla_s\hat{\mathbf n}$ of the unit normals `normals`:
/// positive where the surface is concave on the side the normals point to
/// (the inside of a pipe of radius $R$ with inward normals: $1/R$ and 0).
/// $S$ is the symmetric $2\times2$ map of the tangent plane fitted by
/// least squares to the one-ring, $\hat{\mathbf n}_j - \hat{\mathbf n}_i
/// \approx -S\,(\mathbf x_j - \mathbf x_i)$ (tangential parts); the
/// curvatures are its eigenvalues, larger first. A vertex whose
/// neighbours do not span the plane gets zeros.
pub fn principal_curvatures(
    vertices: &[[f64; 3]],
    normals: &[[f64; 3]],
    neighbours: &VertexNeighbours,
    out: &mut [[f64; 2]],
) {
    for (i, o) in out.iter_mut().enumerate().take(vertices.len()) {
        let n = normals[i];
        let (e1, e2) = tangent_basis(n);
        // normal equations of rows [a b 0] s = p and [0 a b] s = q,
        // s = (s11, s12, s22)
        let mut m = [[0.0; 3]; 3];
        let mut r = [0.0; 3];
        let mut scale = 0.0;
        for &j in neighbours.of_vertex(i) {
            let dx = sub(vertices[j], vertices[i]);
            let dn = sub(normals[j], n);
            let (a, b) = (dot(dx, e1), dot(dx, e2));
            let (p, q) = (-dot(dn, e1), -dot(dn, e2));
            let rows = [([a, b, 0.0], p), ([0.0, a, b], q)];
            for (row, val) in rows {
                for u in 0..3 {
                    r[u] += row[u] * val;
                    for w in 0..3 {
                        m[u][w] += row[u] * row[w];
                    }
                }
            }
            scale += a * a + b * b;
        }
        let det = |m: &[[f64; 3]; 3]| {
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        };
        let dm = det(&m);
        if !(scale > 0.0 && dm.abs() > 1e-9 * scale.powi(3)) {
            *o = [0.0; 2];
            continue;
        }
        let mut s = [0.0; 3];
        for (c, sc) in s.iter_mut().enumerate() {
            let mut mc = m;
            for u in 0..3 {
                mc[u][c] = r[u];
            }
            *sc = det(&mc) / dm;
        }
        let mean = 0.5 * (s[0] + s[2]);
        let radius = (0.25 * (s[0] - s[2]).powi(2) + s[1] * s[1]).sqrt();
        *o = [mean + radius, mean - radius];
    }
}

/// A closed cylinder-free test surface: a UV sphere of radius `r` about
/// `centre` with outward normals (`n_lat` >= 2 bands, `n_lon` >= 3).
pub fn uv_sphere(
    centre: [f64; 3],
    r: f64,
    n_lat: usize,
    n_lon: usize,
) -> (Vec<[f64; 3]>, Vec<[usize; 3]>) {
    ellipsoid(centre, [r, r, r], n_lat, n_lon)
}

/// A UV ellipsoid with semi-axes `axes` about `centre`, outward normals.
pub fn ellipsoid(
    centre: [f64; 3],
    axes: [f64; 3],
    n_lat: usize,
    n_lon: usize,
) -> (Vec<[f64; 3]>, Vec<[usize; 3]>) {
    use std::f64::consts::PI;
    let mut v = vec![[centre[0], centre[1], centre[2] + axes[2]]];
    for i in 1..n_lat {
        let th = PI * i as f64 / n_lat as f64;
        for j in 0..n_lon {
            let ph = 2.0 * PI * j as f64 / n_lon as f64;
            v.push([
                centre[0] + axes[0] * th.sin() * ph.cos(),
                centre[1] + axes[1] * th.sin() * ph.sin(),
                centre[2] + axes[2] * th.cos(),
            ]);
        }
    }
    v.push([centre[0], centre[1], centre[2] - axes[2]]);
    let south = v.len() - 1;
    let ring = |i: usize, j: usize| 1 + (i - 1) * n_lon + j % n_lon;
    let mut t = Vec::new();
    for j in 0..n_lon {
        t.push([0, ring(1, j), ring(1, j + 1)]);
    }
    for i in 1..n_lat - 1 {
        for j in 0..n_lon {
            t.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
            t.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
        }
    }
    for j in 0..n_lon {
        t.push([south, ring(n_lat - 1, j + 1), ring(n_lat - 1, j)]);
    }
    (v, t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn principal_curvatures_of_a_sphere_and_a_pipe() {
        // a sphere of radius r seen from inside (normals inward): 1/r, 1/r
        let r = 0.02;
        let (v, t) = uv_sphere([0.0; 3], r, 24, 48);
        let mut nrm = vec![[0.0; 3]; v.len()];
        vertex_normals(&v, &t, &mut nrm);
        let inward: Vec<[f64; 3]> = nrm.iter().map(|n| n.map(|x| -x)).collect();
        let nb = VertexNeighbours::of(v.len(), &t);
        let mut k = vec![[0.0; 2]; v.len()];
        principal_curvatures(&v, &inward, &nb, &mut k);
        for (i, kk) in k.iter().enumerate() {
            let z = v[i][2] / r;
            // the one-ring fit of chords is first order in the edge length
            // (here 2.6 mm on a 20 mm sphere): each within 3 %, their mean
            // within 1 %
            if z.abs() < 0.9 {
                for c in kk {
                    assert!((c * r - 1.0).abs() < 0.03, "vertex {i}: {kk:?}");
                }
                assert!(
                    (0.5 * (kk[0] + kk[1]) * r - 1.0).abs() < 0.01,
                    "vertex {i}: {kk:?}"
                );
            }
        }
        // outward normals: the convex side, -1/r
        principal_curvatures(&v, &nrm, &nb, &mut k);
        assert!((k[v.len() / 2][0] * r + 1.0).abs() < 0.01);
        // a pipe: 1/R around, 0 along
        let (pv, pt) = crate::wss::pipe_wall([0.0, 0.0], r, 0.0, 0.01, 64, 8);
        let mut pn = vec![[0.0; 3]; pv.len()];
        vertex_normals(&pv, &pt, &mut pn);
        let nb = VertexNeighbours::of(pv.len(), &pt);
        let mut pk = vec![[0.0; 2]; pv.len()];
        principal_curvatures(&pv, &pn, &nb, &mut pk);
        let mid = 4 * 64 + 3;
        assert!(
            dot(pn[mid], pv[mid]) < 0.0,
            "pipe_wall's normals point inwards"
        );
        assert!((pk[mid][0] * r - 1.0).abs() < 0.01, "{:?}", pk[mid]);
        assert!(pk[mid][1].abs() * r < 0.01, "{:?}", pk[mid]);
    }

    #[test]
    fn sphere_volume_area_and_normals() {
        let r = 0.02;
        let (v, t) = uv_sphere([0.01, 0.0, -0.01], r, 64, 128);
        check(&v, &t).unwrap();
        let vol = enclosed_volume(&v, &t);
        let exact = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        assert!((vol / exact - 1.0).abs() < 2e-3, "{vol} vs {exact}");
        let mut a = vec![0.0; v.len()];
        vertex_areas(&v, &t, &mut a);
        let area: f64 = a.iter().sum();
        assert!((area / (4.0 * std::f64::consts::PI * r * r) - 1.0).abs() < 2e-3);
        let mut nrm = vec![[0.0; 3]; v.len()];
        vertex_normals(&v, &t, &mut nrm);
        for (p, n) in v.iter().zip(&nrm) {
            let radial = sub(*p, [0.01, 0.0, -0.01]).map(|x| x / r);
            assert!(dot(radial, *n) > 0.999);
        }
    }

    #[test]
    fn bad_triangle_is_reported() {
        let v = vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        assert!(check(&v, &[[0, 1, 3]]).is_err());
        assert!(check(&v, &[[0, 1, 1]]).is_err());
        assert!(check(&v, &[[0, 1, 2]]).is_ok());
    }
}
