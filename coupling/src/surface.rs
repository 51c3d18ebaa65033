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
