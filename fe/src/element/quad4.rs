//! Bilinear quadrilateral surface facet of a hexahedron, for follower
//! pressure and surface tractions.
//!
//! Nodes at $(\xi,\eta) = (-1,-1), (1,-1), (1,1), (-1,1)$. The area vector is
//! $\mathbf n\,da = (\mathbf x_{,\xi} \times \mathbf x_{,\eta})\, d\xi\, d\eta$, pointing out of
//! the solid for the faces listed in [`super::hex8::FACES`].
//!
//! A pressure $p$ acting on the current surface gives the nodal forces
//!
//! $$ \mathbf f_a = -p \int N_a\, \mathbf x_{,\xi}\times\mathbf x_{,\eta}\, d\xi\, d\eta, $$
//!
//! and their consistent (load-stiffness) derivative
//!
//! $$ \frac{\partial \mathbf f_a}{\partial \mathbf x_b} = -p \int N_a \left( N_{b,\eta}\,[\mathbf x_{,\xi}]_\times
//!   - N_{b,\xi}\,[\mathbf x_{,\eta}]_\times \right) d\xi\, d\eta, $$
//!
//! where $[\mathbf a]_\times \mathbf v = \mathbf a \times \mathbf v$. The derivative is not symmetric
//! element by element; summed over a surface whose boundary is held fixed it
//! is the Hessian of $-p\,V_{cavity}$ and therefore symmetric.

const G: f64 = 0.577_350_269_189_625_8;
const QP: [[f64; 2]; 4] = [[-G, -G], [G, -G], [G, G], [-G, G]];
const NODE: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];

#[inline]
fn shape(q: [f64; 2]) -> ([f64; 4], [[f64; 2]; 4]) {
    let mut n = [0.0; 4];
    let mut d = [[0.0; 2]; 4];
    for a in 0..4 {
        let p = NODE[a];
        n[a] = 0.25 * (1.0 + q[0] * p[0]) * (1.0 + q[1] * p[1]);
        d[a][0] = 0.25 * p[0] * (1.0 + q[1] * p[1]);
        d[a][1] = 0.25 * (1.0 + q[0] * p[0]) * p[1];
    }
    (n, d)
}

#[inline]
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Nodal area vectors $\int N_a\, \mathbf n\, da$ of the facet (current configuration).
#[inline]
pub fn nodal_area_vectors(x: &[[f64; 3]; 4]) -> [[f64; 3]; 4] {
    let mut out = [[0.0; 3]; 4];
    for &q in &QP {
        let (n, d) = shape(q);
        let mut xs = [0.0; 3];
        let mut xe = [0.0; 3];
        for a in 0..4 {
            for i in 0..3 {
                xs[i] += d[a][0] * x[a][i];
                xe[i] += d[a][1] * x[a][i];
            }
        }
        let nda = cross(xs, xe);
        for a in 0..4 {
            for i in 0..3 {
                out[a][i] += n[a] * nda[i];
            }
        }
    }
    out
}

/// Follower-pressure forces `f` (12) and, if `k` is given, their derivative
/// $\partial f / \partial x$ (12x12, row = force component, column = position component),
/// for pressure `p` [Pa] on a facet with current node positions `x` [m].
#[inline]
pub fn pressure_load(
    x: &[[f64; 3]; 4],
    p: f64,
    f: &mut [f64; 12],
    k: Option<&mut [[f64; 12]; 12]>,
) {
    *f = [0.0; 12];
    let mut kk = k;
    if let Some(k) = kk.as_deref_mut() {
        *k = [[0.0; 12]; 12];
    }
    for &q in &QP {
        let (n, d) = shape(q);
        let mut xs = [0.0; 3];
        let mut xe = [0.0; 3];
        for a in 0..4 {
            for i in 0..3 {
                xs[i] += d[a][0] * x[a][i];
                xe[i] += d[a][1] * x[a][i];
            }
        }
        let nda = cross(xs, xe);
        for a in 0..4 {
            for i in 0..3 {
                f[3 * a + i] -= p * n[a] * nda[i];
            }
        }
        if let Some(k) = kk.as_deref_mut() {
            // skew(a) v = a x v: skew(a) = [[0,-a3,a2],[a3,0,-a1],[-a2,a1,0]]
            let sk = |v: [f64; 3]| [[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]];
            let sxs = sk(xs);
            let sxe = sk(xe);
            for a in 0..4 {
                for b in 0..4 {
                    for i in 0..3 {
                        for j in 0..3 {
                            k[3 * a + i][3 * b + j] -=
                                p * n[a] * (d[b][1] * sxs[i][j] - d[b][0] * sxe[i][j]);
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pressure_tangent_matches_finite_differences() {
        let x = [
            [0.0, 0.0, 0.1],
            [1.1, 0.05, 0.0],
            [1.0, 0.9, 0.2],
            [-0.1, 1.2, 0.05],
        ];
        let p = 3.0;
        let mut f0 = [0.0; 12];
        let mut k = [[0.0; 12]; 12];
        pressure_load(&x, p, &mut f0, Some(&mut k));
        let h = 1e-6;
        for b in 0..4 {
            for j in 0..3 {
                let mut xp = x;
                xp[b][j] += h;
                let mut xm = x;
                xm[b][j] -= h;
                let (mut fp, mut fm) = ([0.0; 12], [0.0; 12]);
                pressure_load(&xp, p, &mut fp, None);
                pressure_load(&xm, p, &mut fm, None);
                for r in 0..12 {
                    let fd = (fp[r] - fm[r]) / (2.0 * h);
                    assert!(
                        (fd - k[r][3 * b + j]).abs() < 1e-7,
                        "{fd} vs {}",
                        k[r][3 * b + j]
                    );
                }
            }
        }
        // flat unit square: total force = -p * area * normal
        let sq = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let mut f = [0.0; 12];
        pressure_load(&sq, 2.0, &mut f, None);
        let fz: f64 = (0..4).map(|a| f[3 * a + 2]).sum();
        assert!((fz + 2.0).abs() < 1e-14);
    }
}
