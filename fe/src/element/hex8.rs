//! 8-node trilinear hexahedron, 2x2x2 Gauss quadrature, Q1/P0 mean dilatation.
//!
//! # Why this element
//!
//! The matrix silicones are nearly incompressible (Ecoflex: K/mu about 45)
//! and the Land 2015 benchmark is fully incompressible. A displacement-only
//! trilinear hexahedron with full integration locks volumetrically there: it
//! imposes 8 incompressibility constraints per element on about 3 free
//! displacement degrees of freedom per element. The Q1/P0 element imposes
//! one: the strain energy is split as
//!
//! $$ \Psi = \Psi_{iso}(\bar{\mathbf C}) + U(J), \qquad \bar{\mathbf C} = J^{-2/3}\mathbf C, $$
//!
//! the isochoric part is integrated at the 8 Gauss points with the pointwise
//! $\mathbf F$, and the volumetric part is evaluated once per element with the
//! mean dilatation
//!
//! $$ \bar J_e = v_e / V_e = \frac{1}{V_e}\int_{\Omega_e} J \, dV . $$
//!
//! This is the static condensation of the three-field Hu-Washizu element with
//! element-constant pressure and dilatation, so it is exact for homogeneous
//! deformations (passes the large-deformation patch test), it stays accurate
//! as K/mu grows without bound, the tangent is the exact second derivative of
//! a potential (symmetric, quadratic Newton convergence), and it costs the
//! same as a plain hexahedron. An F-bar element would have given the same
//! locking behaviour with a nonsymmetric tangent; quadratic tetrahedra would
//! have needed 3-4 times the unknowns for the same accuracy in the thin
//! walls. Bending-dominated problems (the Land P1 beam) still need a few
//! elements through the thickness (shear locking of the trilinear field);
//! the validation problems report their mesh convergence.
//!
//! Node order (VTK hexahedron): nodes 0-3 on the face $\xi_3=-1$
//! counter-clockwise seen from $+\xi_3$, nodes 4-7 above them.

/// Natural coordinates of the 8 nodes.
pub const NODE_XI: [[f64; 3]; 8] = [
    [-1.0, -1.0, -1.0],
    [1.0, -1.0, -1.0],
    [1.0, 1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
    [1.0, -1.0, 1.0],
    [1.0, 1.0, 1.0],
    [-1.0, 1.0, 1.0],
];

/// The six faces as local node indices, ordered so that
/// $\partial_\xi \mathbf x \times \partial_\eta \mathbf x$ points out of the element:
/// $-\xi_1, +\xi_1, -\xi_2, +\xi_2, -\xi_3, +\xi_3$.
pub const FACES: [[usize; 4]; 6] = [
    [0, 4, 7, 3],
    [1, 2, 6, 5],
    [0, 1, 5, 4],
    [2, 3, 7, 6],
    [0, 3, 2, 1],
    [4, 5, 6, 7],
];

/// Number of Gauss points.
pub const NQP: usize = 8;

const G: f64 = 0.577_350_269_189_625_8; // 1/sqrt(3)

/// Gauss points (weights are all 1).
pub const QP_XI: [[f64; 3]; 8] = [
    [-G, -G, -G],
    [G, -G, -G],
    [G, G, -G],
    [-G, G, -G],
    [-G, -G, G],
    [G, -G, G],
    [G, G, G],
    [-G, G, G],
];

/// Shape functions $N_a(\xi) = \tfrac18 \prod_i (1 + \xi_i \xi_i^a)$.
#[inline]
pub fn shape(xi: [f64; 3]) -> [f64; 8] {
    let mut n = [0.0; 8];
    for (a, na) in n.iter_mut().enumerate() {
        let p = NODE_XI[a];
        *na = 0.125 * (1.0 + xi[0] * p[0]) * (1.0 + xi[1] * p[1]) * (1.0 + xi[2] * p[2]);
    }
    n
}

/// Derivatives $\partial N_a / \partial \xi_i$.
#[inline]
pub fn shape_derivatives(xi: [f64; 3]) -> [[f64; 3]; 8] {
    let mut d = [[0.0; 3]; 8];
    for (a, da) in d.iter_mut().enumerate() {
        let p = NODE_XI[a];
        let f = [1.0 + xi[0] * p[0], 1.0 + xi[1] * p[1], 1.0 + xi[2] * p[2]];
        da[0] = 0.125 * p[0] * f[1] * f[2];
        da[1] = 0.125 * f[0] * p[1] * f[2];
        da[2] = 0.125 * f[0] * f[1] * p[2];
    }
    d
}

/// Reference gradients $\partial N_a/\partial \mathbf X$ and $\det(\partial\mathbf X/\partial\xi)$ at a
/// point, for node coordinates `x` (any configuration).
#[inline]
pub fn gradients(x: &[[f64; 3]; 8], xi: [f64; 3]) -> ([[f64; 3]; 8], f64) {
    let d = shape_derivatives(xi);
    // J_ij = dX_i / dxi_j
    let mut j = [[0.0; 3]; 3];
    for a in 0..8 {
        for i in 0..3 {
            for k in 0..3 {
                j[i][k] += x[a][i] * d[a][k];
            }
        }
    }
    let det = det3(&j);
    let inv = inv3(&j, det);
    // dN/dX_i = dN/dxi_k (dxi_k/dX_i) = d[a][k] inv[k][i]
    let mut g = [[0.0; 3]; 8];
    for a in 0..8 {
        for i in 0..3 {
            g[a][i] = d[a][0] * inv[0][i] + d[a][1] * inv[1][i] + d[a][2] * inv[2][i];
        }
    }
    (g, det)
}

/// Determinant of a 3x3 matrix.
#[inline]
pub fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// Inverse of a 3x3 matrix with known determinant.
#[inline]
pub fn inv3(m: &[[f64; 3]; 3], det: f64) -> [[f64; 3]; 3] {
    let id = 1.0 / det;
    [
        [
            (m[1][1] * m[2][2] - m[1][2] * m[2][1]) * id,
            (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * id,
            (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * id,
        ],
        [
            (m[1][2] * m[2][0] - m[1][0] * m[2][2]) * id,
            (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * id,
            (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * id,
        ],
        [
            (m[1][0] * m[2][1] - m[1][1] * m[2][0]) * id,
            (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * id,
            (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * id,
        ],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partition_of_unity_and_gradients_of_linear_field() {
        let x: [[f64; 3]; 8] = std::array::from_fn(|a| {
            let p = NODE_XI[a];
            [
                1.0 + 0.6 * p[0] + 0.1 * p[1],
                2.0 + 0.4 * p[1] + 0.05 * p[0] * p[2],
                0.3 * p[2] + 0.02 * p[0] * p[1],
            ]
        });
        for &xi in &QP_XI {
            let n = shape(xi);
            assert!((n.iter().sum::<f64>() - 1.0).abs() < 1e-15);
            let (g, det) = gradients(&x, xi);
            assert!(det > 0.0);
            // gradient of the field f(X) = X . (1, 2, 3) must be exact
            for i in 0..3 {
                let s: f64 = (0..8)
                    .map(|a| g[a][i] * (x[a][0] + 2.0 * x[a][1] + 3.0 * x[a][2]))
                    .sum();
                assert!((s - (i + 1) as f64).abs() < 1e-12, "{s}");
            }
        }
    }
}
