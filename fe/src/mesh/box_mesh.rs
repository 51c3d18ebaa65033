//! Box (beam, block) mesh: `divisions` hexahedra along x, y, z.
//!
//! Node sets `x_min`, `x_max`, `y_min`, `y_max`, `z_min`, `z_max`, `all`,
//! `boundary`, `interior`; surface sets of the same face names; element set
//! `all`. Frames are the global axes (fibres along x).

use std::collections::BTreeMap;

use super::block::Block;
use super::{Mesh, check_divisions};
use crate::error::{FeError, check_finite, check_positive};

/// Names of the six faces of a box, in [`crate::element::hex8::FACES`] order.
pub const FACE_NAMES: [&str; 6] = ["x_min", "x_max", "y_min", "y_max", "z_min", "z_max"];

/// Box mesh parameters (metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxSpec {
    pub origin_m: [f64; 3],
    pub lengths_m: [f64; 3],
    pub divisions: [usize; 3],
    /// Random displacement of interior nodes, as a fraction of the local
    /// element size (0 = regular grid; < 0.3 keeps elements valid).
    /// Deterministic for a given `seed`.
    pub distortion: f64,
    pub seed: u64,
}

impl BoxSpec {
    pub fn new(lengths_m: [f64; 3], divisions: [usize; 3]) -> Self {
        Self {
            origin_m: [0.0; 3],
            lengths_m,
            divisions,
            distortion: 0.0,
            seed: 1,
        }
    }

    pub fn build(&self) -> Result<Mesh, FeError> {
        for i in 0..3 {
            check_finite("origin_m", self.origin_m[i])?;
            check_positive("lengths_m", self.lengths_m[i])?;
            check_divisions("divisions", self.divisions[i], 1)?;
        }
        crate::error::check_range(
            "distortion",
            self.distortion,
            0.0,
            0.3,
            true,
            false,
            "in [0, 0.3)",
        )?;
        let [nx, ny, nz] = self.divisions;
        let id = |i: usize, j: usize, k: usize| i + (nx + 1) * (j + (ny + 1) * k);
        let h = [
            self.lengths_m[0] / nx as f64,
            self.lengths_m[1] / ny as f64,
            self.lengths_m[2] / nz as f64,
        ];
        let mut nodes = Vec::with_capacity((nx + 1) * (ny + 1) * (nz + 1));
        let mut rng = self.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut next = || {
            // xorshift64*
            rng ^= rng >> 12;
            rng ^= rng << 25;
            rng ^= rng >> 27;
            (rng.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut sets: BTreeMap<String, Vec<usize>> = BTreeMap::new();
        for k in 0..=nz {
            for j in 0..=ny {
                for i in 0..=nx {
                    let ijk = [i, j, k];
                    let mut p = [0.0; 3];
                    let boundary = i == 0 || i == nx || j == 0 || j == ny || k == 0 || k == nz;
                    for d in 0..3 {
                        p[d] = self.origin_m[d] + ijk[d] as f64 * h[d];
                        if !boundary && self.distortion > 0.0 {
                            p[d] += self.distortion * h[d] * next();
                        }
                    }
                    let n = nodes.len();
                    nodes.push(p);
                    sets.entry("all".into()).or_default().push(n);
                    sets.entry(if boundary { "boundary" } else { "interior" }.into())
                        .or_default()
                        .push(n);
                    for (d, name) in [(0, "x"), (1, "y"), (2, "z")] {
                        let max = self.divisions[d];
                        if ijk[d] == 0 {
                            sets.entry(format!("{name}_min")).or_default().push(n);
                        }
                        if ijk[d] == max {
                            sets.entry(format!("{name}_max")).or_default().push(n);
                        }
                    }
                }
            }
        }
        let mut surfaces = BTreeMap::new();
        let elements = Block {
            cells: [nx, ny, nz],
        }
        .build(|[i, j, k]| id(i, j, k), FACE_NAMES.map(Some), &mut surfaces)
        .elements;
        let ne = elements.len();
        let mut element_sets = BTreeMap::new();
        element_sets.insert("all".to_string(), (0..ne).collect());
        Mesh::from_parts(nodes, elements, None, sets, surfaces, element_sets)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_volume_sets_and_distortion() {
        let mut s = BoxSpec::new([2.0, 1.0, 0.5], [4, 3, 2]);
        s.distortion = 0.25;
        let m = s.build().unwrap();
        assert_eq!(m.nodes.len(), 5 * 4 * 3);
        assert_eq!(m.elements.len(), 24);
        assert!((m.volume() - 1.0).abs() < 1e-12);
        assert_eq!(m.node_sets["x_min"].len(), 12);
        assert_eq!(m.surface_sets["z_max"].len(), 12);
        assert_eq!(m.node_sets["interior"].len(), 6);
        assert!(
            BoxSpec {
                distortion: 0.5,
                ..s
            }
            .build()
            .is_err()
        );
    }
}
