//! Obstacles: analytic shapes and closed triangulated surfaces, voxelized
//! onto the lattice nodes $\mathbf x_{ijk} = \mathbf x_0 + \Delta x\,(i, j, k)$.
//! A node is solid when it lies inside the shape.

pub mod mesh;

pub use mesh::TriangleMesh;

/// A solid obstacle, in metres.
#[derive(Debug, Clone)]
pub enum Shape {
    Sphere {
        centre: [f64; 3],
        radius: f64,
    },
    /// Infinite if `half_length` is `None`; `axis` need not be normalized.
    Cylinder {
        point: [f64; 3],
        axis: [f64; 3],
        radius: f64,
        half_length: Option<f64>,
    },
    Cuboid {
        min: [f64; 3],
        max: [f64; 3],
    },
    Mesh(TriangleMesh),
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl Shape {
    /// Mark the nodes inside the shape (`inside[x + nx (y + ny z)] = true`).
    pub fn voxelize(&self, dims: [usize; 3], origin_m: [f64; 3], dx_m: f64, inside: &mut [bool]) {
        let [nx, ny, nz] = dims;
        let node = |x: usize, y: usize, z: usize| {
            [
                origin_m[0] + dx_m * x as f64,
                origin_m[1] + dx_m * y as f64,
                origin_m[2] + dx_m * z as f64,
            ]
        };
        if let Shape::Mesh(m) = self {
            m.voxelize(dims, origin_m, dx_m, inside);
            return;
        }
        for z in 0..nz {
            for y in 0..ny {
                for x in 0..nx {
                    if self.contains_analytic(node(x, y, z)) {
                        inside[x + nx * (y + ny * z)] = true;
                    }
                }
            }
        }
    }

    /// Whether the shape has an analytic inside test, which
    /// [`Shape::wall_fraction`] needs (spheres, cylinders, cuboids; not meshes).
    pub fn is_analytic(&self) -> bool {
        !matches!(self, Shape::Mesh(_))
    }

    /// Where the segment from `outside` to `inside` [m] first crosses the
    /// surface, as the fraction $q \in [0, 1]$ of its length from `outside`:
    /// the wall distance of interpolated bounce-back. Found by bisection on
    /// the inside test (to the last bit of `f64`), so it is exact for every
    /// analytic shape as long as the segment crosses the surface once (a
    /// segment one lattice link long on a shape larger than the grid
    /// spacing). `None` for a mesh, or if the end points are not outside
    /// and inside.
    pub fn wall_fraction(&self, outside: [f64; 3], inside: [f64; 3]) -> Option<f64> {
        if !self.is_analytic() || self.contains_analytic(outside) || !self.contains_analytic(inside)
        {
            return None;
        }
        let at = |t: f64| [0, 1, 2].map(|k| outside[k] + t * (inside[k] - outside[k]));
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for _ in 0..64 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if self.contains_analytic(at(mid)) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Some(0.5 * (lo + hi))
    }

    fn contains_analytic(&self, p: [f64; 3]) -> bool {
        match *self {
            Shape::Sphere { centre, radius } => {
                let d = sub(p, centre);
                dot(d, d) <= radius * radius
            }
            Shape::Cylinder {
                point,
                axis,
                radius,
                half_length,
            } => {
                let n = dot(axis, axis).sqrt();
                let a = [axis[0] / n, axis[1] / n, axis[2] / n];
                let d = sub(p, point);
                let along = dot(d, a);
                let perp2 = dot(d, d) - along * along;
                perp2 <= radius * radius && half_length.is_none_or(|h| along.abs() <= h)
            }
            Shape::Cuboid { min, max } => (0..3).all(|k| p[k] >= min[k] && p[k] <= max[k]),
            Shape::Mesh(_) => false,
        }
    }

    /// Validate parameters; the error names the bad one.
    pub fn validate(&self) -> Result<(), crate::error::InputError> {
        use crate::error::InputError;
        let bad = |name: &'static str, value: f64| InputError::OutOfRange {
            name,
            value,
            allowed: "a finite value > 0".into(),
        };
        match self {
            Shape::Sphere { radius, .. } if !(radius.is_finite() && *radius > 0.0) => {
                Err(bad("sphere.radius_m", *radius))
            }
            Shape::Cylinder { radius, .. } if !(radius.is_finite() && *radius > 0.0) => {
                Err(bad("cylinder.radius_m", *radius))
            }
            Shape::Cylinder { axis, .. } if !(dot(*axis, *axis) > 0.0) => {
                Err(bad("cylinder.axis length", 0.0))
            }
            Shape::Cuboid { min, max } if (0..3).any(|k| !(max[k] > min[k])) => {
                Err(InputError::Geometry {
                    what: format!("cuboid min {min:?} must be below max {max:?} on every axis"),
                })
            }
            Shape::Mesh(m) => m.check_closed(),
            _ => Ok(()),
        }
    }
}
