//! Actuator centrelines on the idealized LV ([`EllipsoidSpec`]): rings and
//! helices at a transmural depth.
//!
//! On the surface $t$ = const of the ellipsoidal shell (parameters $s$ apex to
//! base, $v$ circumferential) the directions $\partial_v\mathbf x$ and $\partial_s\mathbf x$
//! are orthogonal (a surface of revolution). A curve at helix angle $\alpha$ from
//! the basal plane, tangent $\cos\alpha\,\mathbf e_c + \sin\alpha\,\mathbf e_l$ (the mesh's
//! fibre convention: $\mathbf e_c$ along $+v$, $\mathbf e_l$ apex to base), satisfies
//!
//! $$ \frac{dv}{ds} = \frac{|\partial_s\mathbf x|}{|\partial_v\mathbf x|\,\tan\alpha}, $$
//!
//! integrated here with the midpoint rule from the basal end ($s = s_{hi}$,
//! $v = v_0$) to $s_{lo}$. $\alpha = 0$ gives a closed ring at one height.

use super::{Actuator, ActuatorType};
use crate::error::{FeError, check_range};
use crate::mesh::{EllipsoidSpec, cross, normalize};

/// Position on the shell at transmural t in [0, 1], longitudinal s in [0, 1]
/// and angle v (the parametrization of [`EllipsoidSpec`]).
pub fn lv_position(spec: &EllipsoidSpec, t: f64, s: f64, v: f64) -> [f64; 3] {
    let rs = spec.endo_short_radius_m + t * (spec.epi_short_radius_m - spec.endo_short_radius_m);
    let rl = spec.endo_long_radius_m + t * (spec.epi_long_radius_m - spec.endo_long_radius_m);
    let ub = (spec.base_z_m / rl).acos();
    let u = std::f64::consts::PI + s * (ub - std::f64::consts::PI);
    [rs * u.sin() * v.cos(), rs * u.sin() * v.sin(), rl * u.cos()]
}

/// Outward wall normal at (t, s, v): $\partial_v\mathbf x\times\partial_s\mathbf x$ normalized.
pub fn lv_normal(spec: &EllipsoidSpec, t: f64, s: f64, v: f64) -> [f64; 3] {
    let (xv, xs) = tangents(spec, t, s, v);
    normalize(cross(xv, xs))
}

fn tangents(spec: &EllipsoidSpec, t: f64, s: f64, v: f64) -> ([f64; 3], [f64; 3]) {
    let h = 1e-6;
    let d = |a: [f64; 3], b: [f64; 3], dh: f64| -> [f64; 3] {
        std::array::from_fn(|i| (a[i] - b[i]) / dh)
    };
    let xv = d(
        lv_position(spec, t, s, v + h),
        lv_position(spec, t, s, v - h),
        2.0 * h,
    );
    let (s1, s0) = ((s + h).min(1.0), (s - h).max(0.0));
    let xs = d(
        lv_position(spec, t, s1, v),
        lv_position(spec, t, s0, v),
        s1 - s0,
    );
    (xv, xs)
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// Where and how an actuator family runs on the LV.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LvPlacement {
    /// Transmural depth of the centreline, 0 = endocardium, 1 = epicardium.
    pub depth: f64,
    /// Helix angle from the basal plane [rad]; 0 = circumferential rings.
    pub helix_angle_rad: f64,
    /// Number of actuators: helices equally spaced in v, or rings equally
    /// spaced in s between `s_lo` and `s_hi`.
    pub count: usize,
    /// Longitudinal extent (s, 0 apex to 1 base) of helices; rings sit at
    /// $s_k = s_{lo} + (k + \frac12)(s_{hi}-s_{lo})/N$.
    pub s_lo: f64,
    pub s_hi: f64,
    /// Angle v of the first helix at its basal end [rad].
    pub phase_rad: f64,
}

/// Centrelines of one actuator family; `vertices` per actuator (>= 8).
pub fn lv_actuators(
    spec: &EllipsoidSpec,
    name: &str,
    kind: &ActuatorType,
    place: &LvPlacement,
    vertices: usize,
) -> Result<Vec<Actuator>, FeError> {
    check_range(
        "depth",
        place.depth,
        0.0,
        1.0,
        true,
        true,
        "in [0, 1] (0 endo, 1 epi)",
    )?;
    check_range(
        "helix_angle_rad",
        place.helix_angle_rad,
        -1.45,
        1.45,
        true,
        true,
        "in [-83, 83] deg (a longitudinal actuator would not be a helix)",
    )?;
    check_range("s_lo", place.s_lo, 0.05, 1.0, true, false, "in [0.05, 1)")?;
    check_range(
        "s_hi",
        place.s_hi,
        place.s_lo,
        1.0,
        false,
        true,
        "in (s_lo, 1]",
    )?;
    if place.count == 0 || place.count > 1000 || vertices < 8 {
        return Err(FeError::InvalidParameter {
            name: "count / vertices",
            value: place.count as f64,
            allowed: "count in [1, 1000], vertices >= 8",
        });
    }
    let t = place.depth;
    let n = place.count;
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let (mut cl, mut nw) = (Vec::with_capacity(vertices), Vec::with_capacity(vertices));
        let closed = place.helix_angle_rad == 0.0;
        if closed {
            let s = place.s_lo + (k as f64 + 0.5) * (place.s_hi - place.s_lo) / n as f64;
            for i in 0..vertices {
                let v = place.phase_rad + 2.0 * std::f64::consts::PI * i as f64 / vertices as f64;
                cl.push(lv_position(spec, t, s, v));
                nw.push(lv_normal(spec, t, s, v));
            }
        } else {
            let ta = place.helix_angle_rad.tan();
            let ds = (place.s_hi - place.s_lo) / (vertices - 1) as f64;
            let mut v = place.phase_rad + 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            let dvds = |s: f64, v: f64| {
                let (xv, xs) = tangents(spec, t, s, v);
                norm(xs) / (norm(xv) * ta)
            };
            for i in 0..vertices {
                let s = place.s_hi - i as f64 * ds;
                cl.push(lv_position(spec, t, s, v));
                nw.push(lv_normal(spec, t, s, v));
                // going down in s: dv = -dv/ds ds (midpoint rule)
                let vm = v - 0.5 * ds * dvds(s, v);
                v -= ds * dvds(s - 0.5 * ds, vm);
            }
        }
        out.push(Actuator {
            name: format!("{name}_{k}"),
            kind: kind.clone(),
            centreline: cl,
            closed,
            wall_normal: nw,
            scale: 1.0,
        });
    }
    Ok(out)
}
