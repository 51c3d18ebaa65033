//! A plain description of a uniform Cartesian node grid and its fields,
//! laid out as the `lbm` crate stores them.
//!
//! Node $(i, j, k)$ sits at $\mathbf x = \mathbf x_0 + h\,(i, j, k)$ and has
//! linear index $c = i + n_x (j + n_y k)$. A vector field is three blocks
//! of $n = n_x n_y n_z$ values (x block, y block, z block); a symmetric
//! tensor field is six blocks in the order xx yy zz xy xz yz.

use crate::error::{CouplingError, positive};
use rayon::prelude::*;

/// Geometry of a uniform node grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// Position of node (0, 0, 0) [m].
    pub origin_m: [f64; 3],
    /// Node spacing $h$ [m].
    pub dx_m: f64,
    /// Nodes along x, y, z.
    pub dims: [usize; 3],
    /// Axes that wrap around.
    pub periodic: [bool; 3],
}

impl Grid {
    /// A grid, checked: spacing finite and positive, every dimension >= 1.
    pub fn new(
        origin_m: [f64; 3],
        dx_m: f64,
        dims: [usize; 3],
        periodic: [bool; 3],
    ) -> Result<Self, CouplingError> {
        positive("grid.dx_m", dx_m)?;
        for (a, &d) in dims.iter().enumerate() {
            if d == 0 {
                return Err(CouplingError::OutOfRange {
                    name: ["grid.dims.x", "grid.dims.y", "grid.dims.z"][a],
                    value: 0.0,
                    allowed: ">= 1",
                });
            }
        }
        if origin_m.iter().any(|v| !v.is_finite()) {
            return Err(CouplingError::OutOfRange {
                name: "grid.origin_m",
                value: f64::NAN,
                allowed: "finite",
            });
        }
        Ok(Grid {
            origin_m,
            dx_m,
            dims,
            periodic,
        })
    }

    /// The grid of an `lbm` fluid configuration.
    pub fn of_fluid(cfg: &lbm::FluidConfig) -> Result<Self, CouplingError> {
        Grid::new(cfg.origin_m, cfg.units.dx_m, cfg.dims, cfg.periodic)
    }

    /// Number of nodes $n$.
    pub fn nodes(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// Linear index of node (i, j, k).
    #[inline]
    pub fn index(&self, ijk: [usize; 3]) -> usize {
        ijk[0] + self.dims[0] * (ijk[1] + self.dims[1] * ijk[2])
    }

    /// Position of node (i, j, k) [m].
    pub fn position_m(&self, ijk: [usize; 3]) -> [f64; 3] {
        [0, 1, 2].map(|a| self.origin_m[a] + self.dx_m * ijk[a] as f64)
    }

    /// Cell volume $h^3$ [m³].
    pub fn cell_volume_m3(&self) -> f64 {
        self.dx_m * self.dx_m * self.dx_m
    }

    /// Position in grid units, $s = (\mathbf x - \mathbf x_0)/h$.
    #[inline]
    pub fn grid_coordinates(&self, x_m: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|a| (x_m[a] - self.origin_m[a]) / self.dx_m)
    }

    /// Node index along `axis` for an integer grid coordinate `i`, wrapped
    /// on a periodic axis; `None` outside a non-periodic one.
    #[inline]
    pub fn wrap(&self, axis: usize, i: i64) -> Option<usize> {
        let n = self.dims[axis] as i64;
        if self.periodic[axis] {
            Some(i.rem_euclid(n) as usize)
        } else if (0..n).contains(&i) {
            Some(i as usize)
        } else {
            None
        }
    }

    /// Nodes per $z$ plane, $n_x n_y$ (plane $z$ holds the nodes
    /// $z\,n_x n_y .. (z + 1)\,n_x n_y$ of each block).
    pub fn plane_len(&self) -> usize {
        self.dims[0] * self.dims[1]
    }

    /// The $z$ planes of a 3-block vector field, in parallel: item $z$ is
    /// the plane's slice of the x, y and z blocks (disjoint for distinct
    /// planes, so each plane's task writes its own nodes).
    pub fn planes_mut<'a>(
        &self,
        field: &'a mut [f64],
    ) -> impl IndexedParallelIterator<Item = [&'a mut [f64]; 3]> + use<'a> {
        let n = self.nodes();
        let (x, rest) = field[..3 * n].split_at_mut(n);
        let (y, z) = rest.split_at_mut(n);
        let pl = self.plane_len();
        x.par_chunks_mut(pl)
            .zip(y.par_chunks_mut(pl))
            .zip(z.par_chunks_mut(pl))
            .map(|((x, y), z)| [x, y, z])
    }

    /// Trilinear interpolation of the `blocks`-component field `field`
    /// (blocks of [`Grid::nodes`]) at `x_m`, written to `out[..blocks]`.
    ///
    /// A point whose eight surrounding nodes are not all inside a
    /// non-periodic grid returns `false` and leaves `out` untouched.
    pub fn trilinear(&self, field: &[f64], blocks: usize, x_m: [f64; 3], out: &mut [f64]) -> bool {
        let s = self.grid_coordinates(x_m);
        let mut base = [0usize; 3];
        let mut next = [0usize; 3];
        let mut frac = [0.0; 3];
        for a in 0..3 {
            if !s[a].is_finite() {
                return false;
            }
            let f = s[a].floor();
            frac[a] = s[a] - f;
            let i = f as i64;
            match (self.wrap(a, i), self.wrap(a, i + 1)) {
                (Some(b), Some(nx)) => {
                    base[a] = b;
                    next[a] = nx;
                }
                // exactly on the last node of a non-periodic axis
                (Some(b), None) if frac[a] == 0.0 => {
                    base[a] = b;
                    next[a] = b;
                }
                _ => return false,
            }
        }
        let n = self.nodes();
        for o in out.iter_mut().take(blocks) {
            *o = 0.0;
        }
        for corner in 0..8 {
            let pick = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
            let mut w = 1.0;
            let mut ijk = [0usize; 3];
            for a in 0..3 {
                if pick[a] == 1 {
                    w *= frac[a];
                    ijk[a] = next[a];
                } else {
                    w *= 1.0 - frac[a];
                    ijk[a] = base[a];
                }
            }
            if w == 0.0 {
                continue;
            }
            let c = self.index(ijk);
            for (b, o) in out.iter_mut().enumerate().take(blocks) {
                *o += w * field[b * n + c];
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trilinear_reproduces_a_linear_field_exactly() {
        let g = Grid::new([0.1, -0.2, 0.3], 0.01, [7, 6, 5], [false; 3]).unwrap();
        let n = g.nodes();
        let mut f = vec![0.0; 2 * n];
        for k in 0..5 {
            for j in 0..6 {
                for i in 0..7 {
                    let x = g.position_m([i, j, k]);
                    let c = g.index([i, j, k]);
                    f[c] = 2.0 * x[0] - 3.0 * x[1] + 0.5 * x[2] + 1.0;
                    f[n + c] = -x[2];
                }
            }
        }
        let p = [0.1234, -0.1789, 0.3333];
        let mut out = [0.0; 2];
        assert!(g.trilinear(&f, 2, p, &mut out));
        let exact = 2.0 * p[0] - 3.0 * p[1] + 0.5 * p[2] + 1.0;
        assert!((out[0] - exact).abs() < 1e-12);
        assert!((out[1] + p[2]).abs() < 1e-12);
        // outside a non-periodic grid
        assert!(!g.trilinear(&f, 2, [0.0, 0.0, 0.0], &mut out));
    }

    #[test]
    fn bad_spacing_is_a_typed_error() {
        assert!(matches!(
            Grid::new([0.0; 3], -1.0, [2, 2, 2], [true; 3]),
            Err(CouplingError::OutOfRange {
                name: "grid.dx_m",
                ..
            })
        ));
    }
}
