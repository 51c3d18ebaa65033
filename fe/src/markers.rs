//! Rotation markers: material points on the epicardium, tracked through
//! the deformation, and their rotation about the LV long axis.
//!
//! A marker is a point of one element at fixed natural coordinates
//! $\boldsymbol\xi$, so its position is $\mathbf x = \sum_a N_a(\boldsymbol\xi)\,\mathbf x_a$ in any
//! configuration. Its rotation is the change of its azimuth about the long
//! axis (the z axis through the base centre, fixed by the support):
//!
//! $$ \theta = -\,\mathrm{wrap}\big(\operatorname{atan2}(y, x) - \operatorname{atan2}(y_0, x_0)\big), $$
//!
//! signed **as seen from the apex**, positive counter-clockwise (the seeds'
//! convention: the apex turns counter-clockwise, the base clockwise, seen
//! from the apex). Looking from the apex (from $-z$) mirrors the x-y plane,
//! hence the minus sign. A plane reports the mean and the sample standard
//! deviation ($n-1$) of its markers.

use std::io::Write;

use crate::actuator::lv::lv_position;
use crate::element::hex8;
use crate::error::FeError;
use crate::mesh::{EllipsoidSpec, Mesh};

/// One marker.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Plane name (`subapical`, `apical`, `mid`, `basal`).
    pub plane: String,
    /// Index within its plane (1-based, as in seed 000's figure).
    pub index: usize,
    pub element: usize,
    pub xi: [f64; 3],
    /// Reference position [m].
    pub reference: [f64; 3],
}

/// Markers of several planes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MarkerSet {
    pub markers: Vec<Marker>,
}

/// Rotation statistics of one plane [deg].
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneRotation {
    pub plane: String,
    /// Mean reference height of the plane's markers [m].
    pub height_m: f64,
    pub per_marker_deg: Vec<f64>,
    pub mean_deg: f64,
    pub sd_deg: f64,
}

/// Marker rotation [rad] about the z axis, seen from the apex (ccw positive).
pub fn rotation_seen_from_apex(reference: [f64; 3], current: [f64; 3]) -> f64 {
    let d = current[1].atan2(current[0]) - reference[1].atan2(reference[0]);
    let w =
        (d + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI;
    -w
}

impl MarkerSet {
    /// Adds `count` equally spaced markers on the outer surface of transmural
    /// element layer `layer` (0-based; the mesh of `spec` has
    /// `spec.transmural_divisions` layers, plus any extra the caller added
    /// outside) at height `z_m`, the first at angle `phase_rad`. `wall` is
    /// the shell whose outer surface is the epicardium (t = 1 of `wall`).
    #[allow(clippy::too_many_arguments)] // plain geometric inputs, each documented above
    pub fn add_lv_plane(
        &mut self,
        mesh: &Mesh,
        mesh_spec: &EllipsoidSpec,
        wall: &EllipsoidSpec,
        layer: usize,
        plane: &str,
        z_m: f64,
        count: usize,
        phase_rad: f64,
    ) -> Result<(), FeError> {
        let (nc, nl) = (
            mesh_spec.circumferential_divisions,
            mesh_spec.longitudinal_divisions,
        );
        let z_apex = lv_position(wall, 1.0, 0.0, 0.0)[2];
        let z_base = lv_position(wall, 1.0, 1.0, 0.0)[2];
        if !(z_m > z_apex && z_m < z_base) || count == 0 {
            return Err(FeError::InvalidParameter {
                name: "marker plane height z_m",
                value: z_m,
                allowed: "strictly between the epicardial apex and the base, with count >= 1",
            });
        }
        // s with z(s) = z_m on the epicardium (z increases with s)
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if lv_position(wall, 1.0, mid, 0.0)[2] < z_m {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let s = 0.5 * (lo + hi);
        let dv = 2.0 * std::f64::consts::PI / nc as f64;
        for k in 0..count {
            let v = (phase_rad + 2.0 * std::f64::consts::PI * k as f64 / count as f64)
                .rem_euclid(2.0 * std::f64::consts::PI);
            let i = ((v / dv).floor() as usize).min(nc - 1);
            let j = ((s * nl as f64).floor() as usize).min(nl - 1);
            if j == 0 && mesh_spec.apex == crate::mesh::ApexCap::Square {
                // the elements next to the square core do not span s = 0..1/nl
                return Err(FeError::InvalidParameter {
                    name: "marker plane height z_m",
                    value: z_m,
                    allowed: "above the first node ring from the apex with mesh.apex = \"square\"",
                });
            }
            let e = (layer * nl + j) * nc + i;
            if e >= mesh.elements.len() {
                return Err(FeError::InvalidParameter {
                    name: "marker layer",
                    value: layer as f64,
                    allowed: "a transmural element layer of the mesh",
                });
            }
            let xi = [
                2.0 * (v / dv - i as f64) - 1.0,
                2.0 * (s * nl as f64 - j as f64) - 1.0,
                1.0,
            ];
            let x0 = mesh.element_coords(e, &mesh.nodes);
            self.markers.push(Marker {
                plane: plane.to_string(),
                index: k + 1,
                element: e,
                xi,
                reference: interpolate(&x0, xi),
            });
        }
        Ok(())
    }

    /// Marker positions [m] in configuration `x`.
    pub fn positions(&self, mesh: &Mesh, x: &[[f64; 3]]) -> Vec<[f64; 3]> {
        self.markers
            .iter()
            .map(|m| interpolate(&mesh.element_coords(m.element, x), m.xi))
            .collect()
    }

    /// Rotation statistics per plane, in the order the planes were added.
    pub fn plane_rotations(&self, mesh: &Mesh, x: &[[f64; 3]]) -> Vec<PlaneRotation> {
        let pos = self.positions(mesh, x);
        let mut out: Vec<PlaneRotation> = Vec::new();
        for (m, p) in self.markers.iter().zip(&pos) {
            let r = rotation_seen_from_apex(m.reference, *p).to_degrees();
            match out.iter_mut().find(|o| o.plane == m.plane) {
                Some(o) => {
                    o.per_marker_deg.push(r);
                    o.height_m += m.reference[2];
                }
                None => out.push(PlaneRotation {
                    plane: m.plane.clone(),
                    height_m: m.reference[2],
                    per_marker_deg: vec![r],
                    mean_deg: 0.0,
                    sd_deg: 0.0,
                }),
            }
        }
        for o in &mut out {
            let n = o.per_marker_deg.len() as f64;
            o.height_m /= n;
            o.mean_deg = o.per_marker_deg.iter().sum::<f64>() / n;
            o.sd_deg = if n > 1.0 {
                (o.per_marker_deg
                    .iter()
                    .map(|r| (r - o.mean_deg).powi(2))
                    .sum::<f64>()
                    / (n - 1.0))
                    .sqrt()
            } else {
                0.0
            };
        }
        out
    }

    /// Writes a marker time series as CSV, units in the header:
    /// `time_s,activation,<plane>_<k>_x_m,.._y_m,.._z_m,.._rotation_deg,...`,
    /// one row per (time, activation, configuration).
    pub fn write_csv<W: Write>(
        &self,
        mesh: &Mesh,
        rows: &[(f64, f64, &[[f64; 3]])],
        mut out: W,
    ) -> std::io::Result<()> {
        let mut head = String::from("time_s,activation");
        for m in &self.markers {
            let n = format!("{}_{}", m.plane, m.index);
            head.push_str(&format!(",{n}_x_m,{n}_y_m,{n}_z_m,{n}_rotation_deg"));
        }
        writeln!(out, "{head}")?;
        for (t, a, x) in rows {
            let pos = self.positions(mesh, x);
            let mut line = format!("{t:.9e},{a:.9e}");
            for (m, p) in self.markers.iter().zip(&pos) {
                let r = rotation_seen_from_apex(m.reference, *p).to_degrees();
                line.push_str(&format!(
                    ",{:.9e},{:.9e},{:.9e},{:.9e}",
                    p[0], p[1], p[2], r
                ));
            }
            writeln!(out, "{line}")?;
        }
        Ok(())
    }
}

#[inline]
fn interpolate(x0: &[[f64; 3]; 8], xi: [f64; 3]) -> [f64; 3] {
    let n = hex8::shape(xi);
    std::array::from_fn(|i| (0..8).map(|a| n[a] * x0[a][i]).sum())
}
