//! Self-penetration of a surface. The structural model has no contact: a
//! cavity that collapses far enough lets one flank of a fold of the
//! endocardium pass through the other, and nothing in the equilibrium
//! stops it. This check finds where that has happened, so that a result
//! past that point is reported as such instead of taken as physical.
//!
//! A surface node $p$ penetrates facet $f$ (not one of its own facets) when
//! - the two face each other: $\hat{\mathbf n}_p\cdot\hat{\mathbf n}_f < -\tfrac12$
//!   (node normal: the area-weighted mean of its facets' normals), as the
//!   two flanks of a closed fold do;
//! - $p$ lies behind one of the facet's two triangles, $g = (\mathbf x_p - \mathbf x_a)\cdot\hat{\mathbf n}_t < 0$,
//!   by less than the facet's longest edge (deeper is the far side of the
//!   wall, not a flank), and projects inside it.
//!
//! Facets are oriented as the cavity's ([`crate::cavity`]: normals into the
//! cavity), so "behind" is inside the wall.

/// Result of [`surface_self_penetration`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Penetration {
    /// Node-facet pairs that penetrate.
    pub pairs: usize,
    /// Largest penetration depth [m] (0 if none).
    pub max_depth_m: f64,
    /// Node of the deepest penetration and its position [m].
    pub deepest_node: Option<usize>,
    pub deepest_at_m: [f64; 3],
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn unit(a: [f64; 3]) -> [f64; 3] {
    let l = dot(a, a).sqrt().max(f64::MIN_POSITIVE);
    [a[0] / l, a[1] / l, a[2] / l]
}

/// Self-penetration of the quadrilateral facets `faces` at positions `x`
/// (see the module doc). O(nodes x facets): meant for the endocardium of a
/// structural mesh, a few thousand facets.
pub fn surface_self_penetration(faces: &[[usize; 4]], x: &[[f64; 3]]) -> Penetration {
    let facet_normal = |f: &[usize; 4]| unit(cross(sub(x[f[2]], x[f[0]]), sub(x[f[3]], x[f[1]])));
    let mut node_normal = vec![[0.0f64; 3]; x.len()];
    let mut on_surface = vec![false; x.len()];
    for f in faces {
        // area-weighted: the unnormalized diagonal cross product is twice the area vector
        let n = cross(sub(x[f[2]], x[f[0]]), sub(x[f[3]], x[f[1]]));
        for &p in f {
            on_surface[p] = true;
            for i in 0..3 {
                node_normal[p][i] += n[i];
            }
        }
    }
    let mut out = Penetration::default();
    for p in (0..x.len()).filter(|&p| on_surface[p]) {
        let np = unit(node_normal[p]);
        for f in faces {
            if f.contains(&p) || dot(np, facet_normal(f)) >= -0.5 {
                continue;
            }
            let size = (0..4)
                .map(|k| {
                    dot(
                        sub(x[f[k]], x[f[(k + 1) % 4]]),
                        sub(x[f[k]], x[f[(k + 1) % 4]]),
                    )
                })
                .fold(0.0f64, f64::max)
                .sqrt();
            for [a, b, c] in [[f[0], f[1], f[2]], [f[0], f[2], f[3]]] {
                let (xa, xb, xc) = (x[a], x[b], x[c]);
                let nt = cross(sub(xb, xa), sub(xc, xa));
                let area2 = dot(nt, nt);
                if area2 <= 0.0 {
                    continue;
                }
                let n = unit(nt);
                let g = dot(sub(x[p], xa), n);
                if g >= 0.0 || -g >= size {
                    continue;
                }
                // barycentric coordinates of the projection
                let q = sub(sub(x[p], xa), [g * n[0], g * n[1], g * n[2]]);
                let (e1, e2) = (sub(xb, xa), sub(xc, xa));
                let v = dot(cross(e1, q), nt) / area2;
                let u = dot(cross(q, e2), nt) / area2;
                if u >= 0.0 && v >= 0.0 && u + v <= 1.0 {
                    out.pairs += 1;
                    if -g > out.max_depth_m {
                        out.max_depth_m = -g;
                        out.deepest_node = Some(p);
                        out.deepest_at_m = x[p];
                    }
                    break;
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two unit squares facing each other across a 1 m gap (normals
    /// opposed, the lower one's up): nodes 0-3 at z = 0, 4-7 at z = 1.
    fn facing_squares() -> (Vec<[usize; 4]>, Vec<[f64; 3]>) {
        let x = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
            [0.0, 1.0, 1.0],
        ];
        // lower: counter-clockwise seen from above (normal +z); upper: clockwise (-z)
        (vec![[0, 1, 2, 3], [4, 7, 6, 5]], x)
    }

    #[test]
    fn facing_flanks_apart_do_not_penetrate() {
        let (f, x) = facing_squares();
        assert_eq!(surface_self_penetration(&f, &x).pairs, 0);
    }

    #[test]
    fn a_node_pushed_through_the_opposite_flank_is_found_with_its_depth() {
        let (f, mut x) = facing_squares();
        // the upper square sags through the lower one at one corner (node 6
        // moves to z = -0.2 above the lower square's interior)
        x[6] = [0.8, 0.7, -0.2];
        let p = surface_self_penetration(&f, &x);
        assert_eq!(p.pairs, 1, "{p:?}");
        assert_eq!(p.deepest_node, Some(6));
        assert!((p.max_depth_m - 0.2).abs() < 1e-12, "{p:?}");
        // beyond the lower square's footprint it is not behind it
        x[6] = [1.5, 0.7, -0.2];
        assert_eq!(surface_self_penetration(&f, &x).pairs, 0);
    }
}
