//! Hexahedral meshes with named node, surface and element sets and a local
//! material frame at every Gauss point.
//!
//! Generators: [`box_mesh`] (box/beam, optional interior distortion),
//! [`ellipsoid`] (idealized LV: truncated ellipsoidal shell with helix
//! fibres), [`tube`] (thick cylinder, open or closed by end caps),
//! [`dogbone`] (tensile specimen), all built from the structured blocks of
//! [`block`]. Surfaces are lists of quadrilateral
//! facets whose node order gives the normal pointing out of the solid.

pub mod block;
pub mod box_mesh;
pub mod dogbone;
pub mod ellipsoid;
pub mod tube;

use std::collections::BTreeMap;

use crate::element::hex8::{self, NQP, QP_XI};
use crate::error::FeError;

pub use box_mesh::BoxSpec;
pub use dogbone::DogboneSpec;
pub use ellipsoid::{ApexCap, EllipsoidSpec};
pub use tube::{TubeCaps, TubeSpec};

/// Local material frame at one Gauss point: columns are unit vectors
/// (fibre, sheet, normal) in reference coordinates.
pub type Frame = [[f64; 3]; 3];

/// The identity frame (fibres along x).
pub const IDENTITY_FRAME: Frame = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// A hexahedral mesh (reference configuration, metres).
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    pub nodes: Vec<[f64; 3]>,
    /// 8 node ids per element (VTK order). Collapsed (repeated) nodes are allowed
    /// where a generator closes a pole, as long as every Gauss point has J > 0.
    pub elements: Vec<[usize; 8]>,
    /// Material frame per element and Gauss point.
    pub frames: Vec<[Frame; NQP]>,
    pub node_sets: BTreeMap<String, Vec<usize>>,
    /// Outward-oriented quadrilateral facets.
    pub surface_sets: BTreeMap<String, Vec<[usize; 4]>>,
    pub element_sets: BTreeMap<String, Vec<usize>>,
}

impl Mesh {
    /// A generator's mesh from its parts, checked ([`Mesh::check`]); `frames`
    /// `None` = the global axes at every Gauss point.
    pub(crate) fn from_parts(
        nodes: Vec<[f64; 3]>,
        elements: Vec<[usize; 8]>,
        frames: Option<Vec<[Frame; NQP]>>,
        node_sets: BTreeMap<String, Vec<usize>>,
        surface_sets: BTreeMap<String, Vec<[usize; 4]>>,
        element_sets: BTreeMap<String, Vec<usize>>,
    ) -> Result<Self, FeError> {
        let ne = elements.len();
        let mesh = Self {
            nodes,
            elements,
            frames: frames.unwrap_or_else(|| vec![[IDENTITY_FRAME; NQP]; ne]),
            node_sets,
            surface_sets,
            element_sets,
        };
        mesh.check()?;
        Ok(mesh)
    }

    pub fn node_set(&self, name: &str) -> Result<&[usize], FeError> {
        self.node_sets
            .get(name)
            .map(|v| v.as_slice())
            .ok_or_else(|| FeError::UnknownSet {
                kind: "node",
                name: name.to_string(),
            })
    }
    pub fn surface_set(&self, name: &str) -> Result<&[[usize; 4]], FeError> {
        self.surface_sets
            .get(name)
            .map(|v| v.as_slice())
            .ok_or_else(|| FeError::UnknownSet {
                kind: "surface",
                name: name.to_string(),
            })
    }
    pub fn element_set(&self, name: &str) -> Result<&[usize], FeError> {
        self.element_sets
            .get(name)
            .map(|v| v.as_slice())
            .ok_or_else(|| FeError::UnknownSet {
                kind: "element",
                name: name.to_string(),
            })
    }

    /// Node coordinates of element `e`.
    #[inline]
    pub fn element_coords(&self, e: usize, x: &[[f64; 3]]) -> [[f64; 3]; 8] {
        let el = &self.elements[e];
        std::array::from_fn(|a| x[el[a]])
    }

    /// Centroid of element `e` in configuration `x`.
    pub fn centroid(&self, e: usize, x: &[[f64; 3]]) -> [f64; 3] {
        let c = self.element_coords(e, x);
        let mut s = [0.0; 3];
        for p in &c {
            for i in 0..3 {
                s[i] += p[i] / 8.0;
            }
        }
        s
    }

    /// Checks that every element has a positive reference Jacobian at every
    /// Gauss point and that all ids are in range.
    pub fn check(&self) -> Result<(), FeError> {
        let n = self.nodes.len();
        if self.frames.len() != self.elements.len() {
            return Err(FeError::WrongLength {
                name: "frames",
                got: self.frames.len(),
                expected: self.elements.len(),
            });
        }
        for (e, el) in self.elements.iter().enumerate() {
            if let Some(&bad) = el.iter().find(|&&v| v >= n) {
                return Err(FeError::InvalidParameter {
                    name: "element node id",
                    value: bad as f64,
                    allowed: "< number of nodes",
                });
            }
            let x = self.element_coords(e, &self.nodes);
            for &xi in &QP_XI {
                let (_, det) = hex8::gradients(&x, xi);
                if det.is_nan() || det <= 0.0 {
                    let c = self.centroid(e, &self.nodes);
                    return Err(FeError::BadReferenceElement {
                        element: e,
                        jacobian: det,
                        x: c[0],
                        y: c[1],
                        z: c[2],
                    });
                }
            }
        }
        for (name, set) in &self.node_sets {
            if set.iter().any(|&v| v >= n) {
                return Err(FeError::UnknownSet {
                    kind: "node (ids out of range in)",
                    name: name.clone(),
                });
            }
        }
        Ok(())
    }

    /// Total reference volume [m^3].
    pub fn volume(&self) -> f64 {
        (0..self.elements.len())
            .map(|e| {
                let x = self.element_coords(e, &self.nodes);
                QP_XI
                    .iter()
                    .map(|&xi| hex8::gradients(&x, xi).1)
                    .sum::<f64>()
            })
            .sum()
    }

    /// Volume enclosed by a surface set together with its closure by the
    /// plane z = `z_cap` (the LV cavity below the base), in configuration `x`:
    /// $V = \frac13\oint \mathbf x\cdot\mathbf n\,da$ over the surface with the normal
    /// pointing into the cavity, using the divergence theorem with the origin
    /// moved onto the cap plane (the flat cap then contributes nothing).
    pub fn cavity_volume(&self, surface: &str, x: &[[f64; 3]], z_cap: f64) -> Result<f64, FeError> {
        let faces = self.surface_set(surface)?;
        let mut v = 0.0;
        for f in faces {
            let p: [[f64; 3]; 4] = std::array::from_fn(|a| {
                let q = x[f[a]];
                [q[0], q[1], q[2] - z_cap]
            });
            let na = crate::element::quad4::nodal_area_vectors(&p);
            for a in 0..4 {
                v += (p[a][0] * na[a][0] + p[a][1] * na[a][1] + p[a][2] * na[a][2]) / 3.0;
            }
        }
        // facets point out of the solid, i.e. into the cavity
        Ok(-v)
    }
}

/// Builds per-Gauss-point frames for a mesh from a function of the
/// Gauss point's interpolated generator parameters.
pub(crate) fn frames_from_params(
    params: &[[f64; 3]; 8],
    frame: impl Fn([f64; 3]) -> Frame,
) -> [Frame; NQP] {
    std::array::from_fn(|q| {
        let n = hex8::shape(QP_XI[q]);
        let mut p = [0.0; 3];
        for a in 0..8 {
            for i in 0..3 {
                p[i] += n[a] * params[a][i];
            }
        }
        frame(p)
    })
}

pub(crate) fn normalize(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / n, v[1] / n, v[2] / n]
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(crate) fn check_divisions(name: &'static str, n: usize, min: usize) -> Result<(), FeError> {
    if n < min || n > 100_000 {
        return Err(FeError::InvalidParameter {
            name,
            value: n as f64,
            allowed: "an integer in [min, 100000] (min 1, or 3 for circumferential)",
        });
    }
    Ok(())
}
