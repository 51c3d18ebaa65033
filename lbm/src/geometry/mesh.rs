//! Closed triangulated surfaces and their voxelization by ray parity.
//!
//! For each lattice row $(y, z)$ a ray along $+x$ is intersected with every
//! triangle whose $yz$ bounding box contains the row; nodes between the
//! 1st and 2nd, 3rd and 4th, ... crossings are inside. The ray is nudged by
//! an irrational fraction of $\Delta x$ so that it never passes exactly
//! through a vertex or an edge of a mesh laid out on the grid.

use crate::error::InputError;
use std::collections::HashMap;

#[derive(Debug, Clone)]
pub struct TriangleMesh {
    /// Vertex positions [m].
    pub vertices: Vec<[f64; 3]>,
    /// Vertex indices of each triangle.
    pub triangles: Vec<[usize; 3]>,
}

impl TriangleMesh {
    /// Every edge must be shared by exactly two triangles, and every index
    /// must exist.
    pub fn check_closed(&self) -> Result<(), InputError> {
        let mut edges: HashMap<(usize, usize), u32> = HashMap::new();
        for (t, tri) in self.triangles.iter().enumerate() {
            for &v in tri {
                if v >= self.vertices.len() {
                    return Err(InputError::Geometry {
                        what: format!(
                            "triangle {t} uses vertex {v}, but the mesh has {} vertices",
                            self.vertices.len()
                        ),
                    });
                }
            }
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
        if self.triangles.is_empty() {
            return Err(InputError::Geometry {
                what: "triangle mesh has no triangles".into(),
            });
        }
        if let Some((e, n)) = edges.iter().find(|(_, n)| **n != 2) {
            return Err(InputError::Geometry {
                what: format!(
                    "triangle mesh is not closed: edge {e:?} belongs to {n} triangles (need 2)"
                ),
            });
        }
        Ok(())
    }

    pub fn voxelize(&self, dims: [usize; 3], origin_m: [f64; 3], dx_m: f64, inside: &mut [bool]) {
        let [nx, ny, nz] = dims;
        let nudge = [dx_m * 1.234_567e-7, dx_m * 2.718_281e-7];
        let mut crossings: Vec<f64> = Vec::new();
        for z in 0..nz {
            for y in 0..ny {
                let py = origin_m[1] + dx_m * y as f64 + nudge[0];
                let pz = origin_m[2] + dx_m * z as f64 + nudge[1];
                crossings.clear();
                for tri in &self.triangles {
                    let [a, b, c] = tri.map(|i| self.vertices[i]);
                    if py < a[1].min(b[1]).min(c[1]) || py > a[1].max(b[1]).max(c[1]) {
                        continue;
                    }
                    if pz < a[2].min(b[2]).min(c[2]) || pz > a[2].max(b[2]).max(c[2]) {
                        continue;
                    }
                    // barycentric coordinates of (py, pz) in the yz projection
                    let det = (b[1] - a[1]) * (c[2] - a[2]) - (c[1] - a[1]) * (b[2] - a[2]);
                    if det == 0.0 {
                        continue; // triangle parallel to the ray
                    }
                    let s = ((py - a[1]) * (c[2] - a[2]) - (c[1] - a[1]) * (pz - a[2])) / det;
                    let t = ((b[1] - a[1]) * (pz - a[2]) - (py - a[1]) * (b[2] - a[2])) / det;
                    if s < 0.0 || t < 0.0 || s + t > 1.0 {
                        continue;
                    }
                    crossings.push(a[0] + s * (b[0] - a[0]) + t * (c[0] - a[0]));
                }
                crossings.sort_by(f64::total_cmp);
                for pair in crossings.chunks_exact(2) {
                    let lo = ((pair[0] - origin_m[0]) / dx_m).ceil().max(0.0) as usize;
                    let hi = ((pair[1] - origin_m[0]) / dx_m).floor();
                    if hi < 0.0 {
                        continue;
                    }
                    let hi = (hi as usize).min(nx.saturating_sub(1));
                    for x in lo..=hi {
                        if x < nx {
                            inside[x + nx * (y + ny * z)] = true;
                        }
                    }
                }
            }
        }
    }

    /// A closed axis-aligned box of 12 triangles (for tests and simple cases).
    pub fn cuboid(min: [f64; 3], max: [f64; 3]) -> TriangleMesh {
        let v = |i: usize| {
            [
                if i & 1 == 0 { min[0] } else { max[0] },
                if i & 2 == 0 { min[1] } else { max[1] },
                if i & 4 == 0 { min[2] } else { max[2] },
            ]
        };
        let vertices = (0..8).map(v).collect();
        let quads = [
            [0, 1, 3, 2],
            [4, 6, 7, 5],
            [0, 4, 5, 1],
            [2, 3, 7, 6],
            [0, 2, 6, 4],
            [1, 5, 7, 3],
        ];
        let mut triangles = Vec::new();
        for q in quads {
            triangles.push([q[0], q[1], q[2]]);
            triangles.push([q[0], q[2], q[3]]);
        }
        TriangleMesh {
            vertices,
            triangles,
        }
    }

    /// A closed UV sphere (latitude-longitude triangulation).
    pub fn uv_sphere(centre: [f64; 3], radius: f64, n_lat: usize, n_lon: usize) -> TriangleMesh {
        let mut vertices = vec![[centre[0], centre[1], centre[2] + radius]];
        for i in 1..n_lat {
            let th = std::f64::consts::PI * i as f64 / n_lat as f64;
            for j in 0..n_lon {
                let ph = 2.0 * std::f64::consts::PI * j as f64 / n_lon as f64;
                vertices.push([
                    centre[0] + radius * th.sin() * ph.cos(),
                    centre[1] + radius * th.sin() * ph.sin(),
                    centre[2] + radius * th.cos(),
                ]);
            }
        }
        let south = vertices.len();
        vertices.push([centre[0], centre[1], centre[2] - radius]);
        let ring = |i: usize, j: usize| 1 + (i - 1) * n_lon + (j % n_lon);
        let mut triangles = Vec::new();
        for j in 0..n_lon {
            triangles.push([0, ring(1, j), ring(1, j + 1)]);
            triangles.push([south, ring(n_lat - 1, j + 1), ring(n_lat - 1, j)]);
        }
        for i in 1..n_lat - 1 {
            for j in 0..n_lon {
                triangles.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
                triangles.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
            }
        }
        TriangleMesh {
            vertices,
            triangles,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Shape;

    #[test]
    fn mesh_cuboid_voxelizes_like_the_analytic_cuboid() {
        let dims = [12, 10, 9];
        let (min, max) = ([2.3, 1.6, 2.1], [8.7, 7.2, 6.4]);
        let mut a = vec![false; 12 * 10 * 9];
        let mut b = a.clone();
        Shape::Cuboid { min, max }.voxelize(dims, [0.0; 3], 1.0, &mut a);
        Shape::Mesh(TriangleMesh::cuboid(min, max)).voxelize(dims, [0.0; 3], 1.0, &mut b);
        assert_eq!(a, b);
        assert_eq!(a.iter().filter(|v| **v).count(), 6 * 6 * 4);
    }

    #[test]
    fn mesh_sphere_volume_is_close_to_the_analytic_sphere() {
        let n = 40;
        let dims = [n, n, n];
        let r = 14.3;
        let mut a = vec![false; n * n * n];
        let mut b = a.clone();
        Shape::Sphere {
            centre: [19.5, 20.1, 19.8],
            radius: r,
        }
        .voxelize(dims, [0.0; 3], 1.0, &mut a);
        Shape::Mesh(TriangleMesh::uv_sphere([19.5, 20.1, 19.8], r, 64, 128))
            .voxelize(dims, [0.0; 3], 1.0, &mut b);
        let (va, vb) = (
            a.iter().filter(|v| **v).count() as f64,
            b.iter().filter(|v| **v).count() as f64,
        );
        let differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
        assert!(((va - vb) / va).abs() < 0.01, "{va} vs {vb}");
        assert!((differ as f64) < 0.01 * va, "{differ} nodes differ");
    }

    #[test]
    fn open_mesh_is_refused() {
        let mut m = TriangleMesh::cuboid([0.0; 3], [1.0; 3]);
        m.triangles.pop();
        assert!(matches!(m.check_closed(), Err(InputError::Geometry { .. })));
    }
}
