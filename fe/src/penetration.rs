//! Self-penetration of a surface. A cavity that collapses far enough folds
//! the endocardium until one flank of a fold meets the other. Without
//! contact nothing in the equilibrium stops one passing through the other;
//! with the penalty self-contact of [`crate::contact`] a flank may still
//! sink in where the contact pressure exceeds the penalty's clearance. This
//! check finds where that has happened, so that a result past that point
//! is reported as such instead of taken as physical. Its geometry
//! ([`facing_pairs`]) is also the contact's detection.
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

/// A surface node facing a facet of the same surface (see the module doc),
/// with its signed gap to one of the facet's triangles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FacingPair {
    pub node: usize,
    /// Index of the facet in the facet list.
    pub facet: usize,
    /// The triangle's nodes and the barycentric weights of the node's
    /// projection onto it (each in [0, 1], summing to 1).
    pub triangle: [usize; 3],
    pub weights: [f64; 3],
    /// The triangle's unit normal (into the cavity).
    pub normal: Vector3<f64>,
    /// $g = (\mathbf x_p - \mathbf x_a)\cdot\hat{\mathbf n}_t$ [m]: negative behind the facet.
    pub gap_m: f64,
}

/// Calls `visit` for every surface node $p$ and facet $f$ (not one of
/// $p$'s own) that face each other ($\hat{\mathbf n}_p\cdot\hat{\mathbf n}_f < -\tfrac12$) where $p$
/// projects inside one of $f$'s triangles with a gap $-h_f < g <$ `max_gap(p, h_f)`
/// ($h_f$ the facet's longest edge): at most once per pair, for the first
/// triangle that qualifies. O(nodes x facets) with a distance pre-filter:
/// meant for the endocardium of a structural mesh, a few thousand facets.
pub fn facing_pairs(
    faces: &[[usize; 4]],
    x: &[[f64; 3]],
    max_gap: impl Fn(usize, f64) -> f64,
    mut visit: impl FnMut(&FacingPair),
) {
    let at = |p: usize| Vector3::from(x[p]);
    // per facet: twice its area vector (the diagonals' cross product), its
    // unit normal (none without area), its longest edge and its centroid
    type Facet = (Vector3<f64>, Option<Vector3<f64>>, f64, Vector3<f64>);
    let facets: Vec<Facet> = faces
        .iter()
        .map(|f| {
            let area2 = (at(f[2]) - at(f[0])).cross(&(at(f[3]) - at(f[1])));
            let size = facet_size(f, x);
            let centre = (at(f[0]) + at(f[1]) + at(f[2]) + at(f[3])) * 0.25;
            (area2, area2.try_normalize(0.0), size, centre)
        })
        .collect();
    // area-weighted node normals
    let mut node_normal = vec![Vector3::zeros(); x.len()];
    let mut on_surface = vec![false; x.len()];
    for (f, (area2, ..)) in faces.iter().zip(&facets) {
        for &p in f {
            on_surface[p] = true;
            node_normal[p] += area2;
        }
    }
    for p in (0..x.len()).filter(|&p| on_surface[p]) {
        // (a node or facet without area has no direction: never counted)
        let Some(np) = node_normal[p].try_normalize(0.0) else {
            continue;
        };
        let xp = at(p);
        for (fi, (f, (_, normal, size, centre))) in faces.iter().zip(&facets).enumerate() {
            // a point within h of a triangle of edges <= h is within 2 h of the centroid
            if (xp - centre).norm_squared() > 4.0 * size * size {
                continue;
            }
            let facing = normal.is_some_and(|n| np.dot(&n) < -0.5);
            if f.contains(&p) || !facing {
                continue;
            }
            if let Some(c) = project_on_facet(x, p, fi, f, max_gap(p, *size), *size) {
                visit(&c);
            }
        }
    }
}

/// Node `p` against facet `facet` (nodes `f`): the first of the facet's two
/// triangles that `p` projects inside with a gap $-h < g <$ `max_gap`, if
/// any ($h$ = `size`, the facet's longest edge).
#[inline]
pub fn project_on_facet(
    x: &[[f64; 3]],
    p: usize,
    facet: usize,
    f: &[usize; 4],
    max_gap: f64,
    size: f64,
) -> Option<FacingPair> {
    let at = |p: usize| Vector3::from(x[p]);
    for [a, b, c] in [[f[0], f[1], f[2]], [f[0], f[2], f[3]]] {
        let Some((g, u, v, normal)) = plane_projection(at(p), [at(a), at(b), at(c)]) else {
            continue;
        };
        if g >= max_gap || -g >= size {
            continue;
        }
        // (a slack of 1e-4 of the triangle keeps a node over an edge or a
        // vertex in against round-off and a contact surface's rim against
        // the slight sliding of two faces pressed together)
        const SLACK: f64 = 1e-4;
        if u >= -SLACK && v >= -SLACK && u + v <= 1.0 + SLACK {
            return Some(FacingPair {
                node: p,
                facet,
                triangle: [a, b, c],
                weights: [1.0 - u - v, u, v],
                normal,
                gap_m: g,
            });
        }
    }
    None
}

/// The signed distance $g$ of `xp` to the plane of the triangle `t` (normal
/// along $(\mathbf t_1 - \mathbf t_0)\times(\mathbf t_2 - \mathbf t_0)$), the barycentric coordinates
/// $(u, v)$ of $\mathbf t_1$ and $\mathbf t_2$ for the projection of `xp` onto it (not
/// clamped), and the unit normal; `None` for a triangle without area.
#[inline]
pub(crate) fn plane_projection(
    xp: Vector3<f64>,
    t: [Vector3<f64>; 3],
) -> Option<(f64, f64, f64, Vector3<f64>)> {
    let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
    let nt = e1.cross(&e2);
    let nt2 = nt.norm_squared();
    if nt2 <= 0.0 {
        return None;
    }
    let g = (xp - t[0]).dot(&nt) / nt2.sqrt();
    let q = xp - t[0] - nt * (g / nt2.sqrt());
    let v = e1.cross(&q).dot(&nt) / nt2;
    let u = q.cross(&e2).dot(&nt) / nt2;
    Some((g, u, v, nt / nt2.sqrt()))
}

/// The longest edge [m] of the quadrilateral facet `f` at positions `x`.
#[inline]
pub(crate) fn facet_size(f: &[usize; 4], x: &[[f64; 3]]) -> f64 {
    (0..4)
        .map(|k| (Vector3::from(x[f[k]]) - Vector3::from(x[f[(k + 1) % 4]])).norm())
        .fold(0.0f64, f64::max)
}

/// Self-penetration of the quadrilateral facets `faces` at positions `x`
/// (see the module doc): the pairs of [`facing_pairs`] with $g < 0$.
pub fn surface_self_penetration(faces: &[[usize; 4]], x: &[[f64; 3]]) -> Penetration {
    let mut out = Penetration::default();
    facing_pairs(
        faces,
        x,
        |_, _| 0.0,
        |c| {
            out.pairs += 1;
            if -c.gap_m > out.max_depth_m {
                out.max_depth_m = -c.gap_m;
                out.deepest_node = Some(c.node);
                out.deepest_at_m = x[c.node];
            }
        },
    );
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
