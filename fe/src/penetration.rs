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

use nalgebra::Vector3;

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

/// Self-penetration of the quadrilateral facets `faces` at positions `x`
/// (see the module doc). O(nodes x facets): meant for the endocardium of a
/// structural mesh, a few thousand facets.
pub fn surface_self_penetration(faces: &[[usize; 4]], x: &[[f64; 3]]) -> Penetration {
    let at = |p: usize| Vector3::from(x[p]);
    // per facet: twice its area vector (the diagonals' cross product), its
    // unit normal (none without area) and its longest edge
    let facets: Vec<(Vector3<f64>, Option<Vector3<f64>>, f64)> = faces
        .iter()
        .map(|f| {
            let area2 = (at(f[2]) - at(f[0])).cross(&(at(f[3]) - at(f[1])));
            let size = (0..4)
                .map(|k| (at(f[k]) - at(f[(k + 1) % 4])).norm())
                .fold(0.0f64, f64::max);
            (area2, area2.try_normalize(0.0), size)
        })
        .collect();
    // area-weighted node normals
    let mut node_normal = vec![Vector3::zeros(); x.len()];
    let mut on_surface = vec![false; x.len()];
    for (f, (area2, _, _)) in faces.iter().zip(&facets) {
        for &p in f {
            on_surface[p] = true;
            node_normal[p] += area2;
        }
    }
    let mut out = Penetration::default();
    for p in (0..x.len()).filter(|&p| on_surface[p]) {
        // (a node or facet without area has no direction: never counted)
        let Some(np) = node_normal[p].try_normalize(0.0) else {
            continue;
        };
        let xp = at(p);
        for (f, (_, normal, size)) in faces.iter().zip(&facets) {
            let facing = normal.is_some_and(|n| np.dot(&n) < -0.5);
            if f.contains(&p) || !facing {
                continue;
            }
            for [a, b, c] in [[f[0], f[1], f[2]], [f[0], f[2], f[3]]] {
                let (e1, e2) = (at(b) - at(a), at(c) - at(a));
                let nt = e1.cross(&e2);
                let nt2 = nt.norm_squared();
                if nt2 <= 0.0 {
                    continue;
                }
                let g = (xp - at(a)).dot(&nt) / nt2.sqrt();
                if g >= 0.0 || -g >= *size {
                    continue;
                }
                // barycentric coordinates of the projection onto the triangle
                let q = xp - at(a) - nt * (g / nt2.sqrt());
                let v = e1.cross(&q).dot(&nt) / nt2;
                let u = q.cross(&e2).dot(&nt) / nt2;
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
