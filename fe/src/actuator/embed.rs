//! Gauss-point membership of actuators and their local frames; installs
//! the active strain into a [`Model`].

use super::Actuator;
use crate::assembly::local::ActivePoint;
use crate::element::hex8::{self, NQP, QP_XI};
use crate::error::FeError;
use crate::material::IsoLaw;
use crate::mesh::{Frame, cross, normalize};
use crate::model::Model;

/// What the embedding resolved, per actuator.
#[derive(Debug, Clone, PartialEq)]
pub struct EmbedReport {
    /// Nominal actuator volume, centreline length x cross-section area [m^3].
    pub nominal_volume_m3: Vec<f64>,
    /// Volume the sub-point sampling finds in the Gauss points,
    /// $\sum \phi_s\,w\,dV$ [m^3], before any volume-consistent scaling.
    pub sampled_volume_m3: Vec<f64>,
    /// Volume the Gauss points carry, $\sum \phi\,w\,dV$ [m^3]: the sampled
    /// volume, or the nominal one where the embedding is volume-consistent
    /// (short of it only where every point of the actuator is full).
    pub captured_volume_m3: Vec<f64>,
    /// Gauss points with $\phi > 0$ per actuator.
    pub points: Vec<usize>,
    /// Gauss points claimed by more than one actuator (the one with the
    /// largest fraction wins).
    pub overlapping_points: usize,
}

/// What volume each actuator's Gauss points carry.
///
/// The membership fraction $\phi_s$ of a Gauss point is the share of its
/// octant's $m^3$ sub-points inside the cross-section. Summed with the
/// quadrature weights, $\sum \phi_s\,w\,dV$ misses the nominal volume
/// $L A$ (centreline length x cross-section area) by the sampling error,
/// which on meshes whose elements are as large as the actuator swings by a
/// few % from one mesh to the next (seed 1's 3 mm McKibben: 0.93-1.09 of
/// nominal from 24 x 10 x 3 to 64 x 27 x 8 elements, 27 sub-points).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ActuatorVolume {
    /// $\phi = \phi_s$ (the default).
    #[default]
    Sampled,
    /// $\phi = \min(1, c\,\phi_s)$ with one factor c per actuator such that
    /// $\sum \phi\,w\,dV = L A$: the sampling decides where the actuator
    /// is, its nominal size how much of it there is.
    Nominal,
}

/// One Gauss point's claim: the sampled fraction, the actuator
/// (`usize::MAX`: none), its local frame and the point's volume $w\,dV$ [m^3].
#[derive(Clone, Copy)]
struct Claim {
    fraction: f64,
    actuator: usize,
    frame: Frame,
    volume_m3: f64,
}

const UNCLAIMED: Claim = Claim {
    fraction: 0.0,
    actuator: usize::MAX,
    frame: [[0.0; 3]; 3],
    volume_m3: 0.0,
};

/// Closest point of segment (a, b) to x: (parameter in [0, 1], distance^2).
#[inline]
fn closest_on_segment(a: [f64; 3], b: [f64; 3], x: [f64; 3]) -> (f64, f64) {
    let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let ax = [x[0] - a[0], x[1] - a[1], x[2] - a[2]];
    let l2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    let t = ((ax[0] * ab[0] + ax[1] * ab[1] + ax[2] * ab[2]) / l2).clamp(0.0, 1.0);
    let d: [f64; 3] = std::array::from_fn(|i| ax[i] - t * ab[i]);
    (t, d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
}

/// Local frame and transverse offsets of point x from actuator `act`,
/// restricted to the candidate segments `segs`: returns
/// (frame, d1, d2, inside-the-length) or None if no candidate.
fn locate(act: &Actuator, segs: &[usize], x: [f64; 3]) -> Option<(Frame, f64, f64, bool)> {
    let n = act.centreline.len();
    let mut best: Option<(usize, f64, f64)> = None;
    for &s in segs {
        let (t, d2) = closest_on_segment(act.centreline[s], act.centreline[(s + 1) % n], x);
        if best.is_none_or(|b| d2 < b.2) {
            best = Some((s, t, d2));
        }
    }
    let (s, t, _) = best?;
    let (a, b) = (act.centreline[s], act.centreline[(s + 1) % n]);
    let (na, nb) = (act.wall_normal[s], act.wall_normal[(s + 1) % n]);
    let axial = normalize([b[0] - a[0], b[1] - a[1], b[2] - a[2]]);
    let nw: [f64; 3] = std::array::from_fn(|i| (1.0 - t) * na[i] + t * nb[i]);
    let dn = nw[0] * axial[0] + nw[1] * axial[1] + nw[2] * axial[2];
    let t2 = normalize(std::array::from_fn(|i| nw[i] - dn * axial[i]));
    let t1 = cross(t2, axial);
    let c: [f64; 3] = std::array::from_fn(|i| a[i] + t * (b[i] - a[i]));
    let d: [f64; 3] = std::array::from_fn(|i| x[i] - c[i]);
    let d1 = d[0] * t1[0] + d[1] * t1[1] + d[2] * t1[2];
    let d2 = d[0] * t2[0] + d[1] * t2[1] + d[2] * t2[2];
    // beyond the ends of an open centreline: outside
    let along = d[0] * axial[0] + d[1] * axial[1] + d[2] * axial[2];
    let inside_length = act.closed
        || !((s == 0 && t == 0.0 && along < 0.0) || (s + 2 == n && t == 1.0 && along > 0.0));
    Some(([axial, t1, t2], d1, d2, inside_length))
}

/// Embeds `actuators` into `model` at activation 1 (the static solver ramps
/// the free strains with its load factor; call again with another
/// `activation` for another level). `subsamples` = m sub-points per
/// direction per Gauss-point octant (m^3 per point), in [1, 16]; `volume`
/// chooses whether the points carry the sampled or the nominal volume.
///
/// Overrides the mesh frame at every Gauss point that holds actuator, so the
/// matrix law there must be isotropic (neo-Hookean); otherwise an error
/// names the element.
pub fn embed_actuators(
    model: &mut Model,
    actuators: &[Actuator],
    activation: f64,
    subsamples: usize,
    volume: ActuatorVolume,
) -> Result<EmbedReport, FeError> {
    crate::error::check_range("activation", activation, 0.0, 1.0, true, true, "in [0, 1]")?;
    if !(1..=16).contains(&subsamples) {
        return Err(FeError::InvalidParameter {
            name: "subsamples",
            value: subsamples as f64,
            allowed: "an integer in [1, 16]",
        });
    }
    let mut mats = Vec::with_capacity(actuators.len());
    for a in actuators {
        a.validate()?;
        mats.push(a.kind.material.validate()?);
    }
    let mesh = &model.mesh;
    let ne = mesh.elements.len();
    // segment bounding boxes, inflated by the cross-section radius
    let seg_boxes: Vec<Vec<([f64; 3], [f64; 3])>> = actuators
        .iter()
        .map(|a| {
            let n = a.centreline.len();
            let r = a.kind.cross_section.outer_radius();
            let segs = if a.closed { n } else { n - 1 };
            (0..segs)
                .map(|s| {
                    let (p, q) = (a.centreline[s], a.centreline[(s + 1) % n]);
                    (
                        std::array::from_fn(|i| p[i].min(q[i]) - r),
                        std::array::from_fn(|i| p[i].max(q[i]) + r),
                    )
                })
                .collect()
        })
        .collect();
    let mut report = EmbedReport {
        nominal_volume_m3: actuators
            .iter()
            .map(|a| a.length() * a.kind.cross_section.area())
            .collect(),
        sampled_volume_m3: vec![0.0; actuators.len()],
        captured_volume_m3: vec![0.0; actuators.len()],
        points: vec![0; actuators.len()],
        overlapping_points: 0,
    };
    let m = subsamples;
    // pass 1: per element and Gauss point, the actuator with the largest
    // fraction there, its fraction and its frame
    let mut claims: Vec<(usize, [Claim; NQP])> = Vec::new();
    let mut segs: Vec<usize> = Vec::new();
    for e in 0..ne {
        let x0 = mesh.element_coords(e, &mesh.nodes);
        let lo: [f64; 3] =
            std::array::from_fn(|i| x0.iter().map(|p| p[i]).fold(f64::INFINITY, f64::min));
        let hi: [f64; 3] =
            std::array::from_fn(|i| x0.iter().map(|p| p[i]).fold(f64::NEG_INFINITY, f64::max));
        let mut best = [UNCLAIMED; NQP];
        let mut claimed = [0u8; NQP];
        for (ia, act) in actuators.iter().enumerate() {
            segs.clear();
            for (s, (bl, bh)) in seg_boxes[ia].iter().enumerate() {
                if (0..3).all(|i| bl[i] <= hi[i] && bh[i] >= lo[i]) {
                    segs.push(s);
                }
            }
            if segs.is_empty() {
                continue;
            }
            let cs = act.kind.cross_section;
            for q in 0..NQP {
                let mut inside = 0usize;
                for k in 0..m * m * m {
                    let sub = [k % m, (k / m) % m, k / (m * m)];
                    // octant of the Gauss point: xi in [0, 1] or [-1, 0] per direction
                    let xi: [f64; 3] = std::array::from_fn(|i| {
                        let u = (sub[i] as f64 + 0.5) / m as f64;
                        if QP_XI[q][i] > 0.0 { u } else { -u }
                    });
                    let x = interpolate(&x0, xi);
                    if let Some((_, d1, d2, true)) = locate(act, &segs, x)
                        && cs.contains(d1, d2)
                    {
                        inside += 1;
                    }
                }
                if inside == 0 {
                    continue;
                }
                let phi = inside as f64 / (m * m * m) as f64;
                claimed[q] += 1;
                if phi > best[q].fraction {
                    let xq = interpolate(&x0, QP_XI[q]);
                    let (frame, ..) = locate(act, &segs, xq).expect("candidate segments");
                    best[q] = Claim {
                        fraction: phi,
                        actuator: ia,
                        frame,
                        volume_m3: 0.0,
                    };
                }
            }
        }
        if best.iter().all(|b| b.actuator == usize::MAX) {
            continue;
        }
        if !matches!(model.material_of(e).law, IsoLaw::NeoHookean(_)) {
            return Err(FeError::InvalidParameter {
                name: "actuator in an anisotropic matrix element (element id)",
                value: e as f64,
                allowed: "an isotropic (neo-Hookean) matrix wherever actuators are embedded",
            });
        }
        for q in 0..NQP {
            let b = &mut best[q];
            if b.actuator != usize::MAX {
                b.volume_m3 = hex8::gradients(&x0, QP_XI[q]).1;
                report.sampled_volume_m3[b.actuator] += b.fraction * b.volume_m3;
                if claimed[q] > 1 {
                    report.overlapping_points += 1;
                }
            }
        }
        claims.push((e, best));
    }
    // ActuatorVolume::Nominal: scale each actuator's fractions so that
    // sum phi w dV equals its nominal volume (fractions capped at 1; the
    // cap's excess goes to the actuator's other points)
    let scale = match volume {
        ActuatorVolume::Nominal => volume_scales(&claims, &report.nominal_volume_m3),
        ActuatorVolume::Sampled => vec![1.0; actuators.len()],
    };
    // pass 2: the active points
    let mut active_index = vec![u32::MAX; ne];
    let mut active_points: Vec<[ActivePoint; NQP]> = Vec::with_capacity(claims.len());
    for &(e, best) in &claims {
        let pts: [ActivePoint; NQP] = std::array::from_fn(|q| {
            let ia = best[q].actuator;
            if ia == usize::MAX {
                ActivePoint {
                    fraction: 0.0,
                    stretch: [1.0; 3],
                    material: *model.material_of(e),
                }
            } else {
                let phi = (best[q].fraction * scale[ia]).min(1.0);
                let eps = actuators[ia].free_strain_at(activation);
                // axial free strain in full (the axial force phi A E eps of a
                // partly filled point is the actuator's), transverse strains
                // times phi (the displaced volume is the actuator's)
                ActivePoint {
                    fraction: phi,
                    stretch: [1.0 + eps[0], 1.0 + phi * eps[1], 1.0 + phi * eps[2]],
                    material: mats[ia],
                }
            }
        });
        for (q, b) in best.iter().enumerate() {
            if b.actuator != usize::MAX {
                report.captured_volume_m3[b.actuator] += pts[q].fraction * b.volume_m3;
                report.points[b.actuator] += 1;
                model.mesh.frames[e][q] = b.frame;
            }
        }
        active_index[e] = active_points.len() as u32;
        active_points.push(pts);
    }
    model.active_index = active_index;
    model.active_points = active_points;
    Ok(report)
}

/// Per actuator, the factor c with $\sum \min(1, c\,\phi_s)\,w\,dV = V_{nom}$
/// (bisection; the sum rises monotonically with c). An actuator whose
/// points cannot hold its nominal volume even when full gets the factor that
/// fills them all (every claimed point has $\phi_s \ge 1/m^3 > 0$).
fn volume_scales(claims: &[(usize, [Claim; NQP])], nominal_m3: &[f64]) -> Vec<f64> {
    // (fraction, volume) per point, grouped by actuator
    let mut pts: Vec<Vec<(f64, f64)>> = vec![Vec::new(); nominal_m3.len()];
    for (_, best) in claims {
        for b in best.iter().filter(|b| b.actuator != usize::MAX) {
            pts[b.actuator].push((b.fraction, b.volume_m3));
        }
    }
    pts.iter()
        .zip(nominal_m3)
        .map(|(p, &target)| {
            if p.is_empty() {
                return 1.0;
            }
            let carried = |c: f64| p.iter().map(|&(f, w)| (c * f).min(1.0) * w).sum::<f64>();
            let c_full = 1.0 / p.iter().map(|&(f, _)| f).fold(1.0, f64::min);
            if carried(c_full) <= target {
                return c_full;
            }
            let (mut lo, mut hi) = (0.0, c_full);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if carried(mid) < target {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        })
        .collect()
}

#[inline]
fn interpolate(x0: &[[f64; 3]; 8], xi: [f64; 3]) -> [f64; 3] {
    let n = hex8::shape(xi);
    std::array::from_fn(|i| (0..8).map(|a| n[a] * x0[a][i]).sum())
}
