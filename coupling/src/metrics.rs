//! Haemodynamic metrics of a systole and its time series (SI inside;
//! clinical units on request).
//!
//! - Ejection fraction from the cavity volume,
//!   $EF_V = (EDV - ESV)/EDV$, with $EDV$ the volume at the start of the
//!   record and $ESV$ the smallest volume after it.
//! - Ejection fraction from the outflow, $EF_Q = \int Q\,dt / EDV$, the
//!   seed's way ("integrating the flow rate"): the integral summed over
//!   every fluid step when the run supplies it
//!   ([`TimeSeries::ejected_every_step_m3`]), else the trapezoidal rule
//!   over the samples. Sampling matters: in the systolic runs $Q$ carries
//!   fast acoustic content, and the trapezoid over samples ten steps apart
//!   overstated $EF_Q$ by 2.2 points of EDV (54.6 % against 52.3 % summed
//!   every step, 3.2 mm optimized design).
//! - The leakage check: the volume the wall displaced and the volume that
//!   left through the outlet agree, $|EF_V - EF_Q| \le 0.02\,EF_V$ (2 %
//!   relative). A larger gap means the immersed boundary leaks (fluid
//!   crosses the wall) or the lattice compresses.
//! - The isovolumetric check: the cavity volume changes by less than 1 %
//!   of EDV before the valve first opens.
//! - Rotation of markers about the long axis (sub-apical rotation): the
//!   mean and standard deviation of the signed angles between each
//!   marker's initial and current projections on the plane normal to the
//!   axis, positive counter-clockwise seen from the tip of `axis`.

use crate::surface::{cross, dot, norm, sub};
use crate::units::{PA_PER_MMHG, mmhg};

/// One sample of the systole's time series.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Sample {
    pub time_s: f64,
    /// LV (cavity) pressure [Pa], from the virtual sensor.
    pub lv_pressure_pa: f64,
    /// Aortic pressure [Pa].
    pub aortic_pressure_pa: f64,
    /// Cavity volume [m³].
    pub lv_volume_m3: f64,
    /// Outflow rate through the outlet [m³/s], positive out.
    pub outflow_m3_s: f64,
    pub valve_open: bool,
    /// Open share of the valve's opening [1]: the fraction of its lattice
    /// nodes that are fluid (0 closed, 1 fully open; between while it opens
    /// over `outlet.valve_opening_time_ms`).
    pub valve_open_area: f64,
    /// Sub-apical rotation [rad].
    pub rotation_rad: f64,
}

/// The recorded series.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct TimeSeries {
    pub samples: Vec<Sample>,
    /// $\int Q\,dt$ [m³] summed over every step up to the last sample,
    /// when the producer has it (the samples alone alias fast content).
    pub ejected_every_step_m3: Option<f64>,
}

/// The summary of a systole.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    pub end_diastolic_volume_m3: f64,
    pub end_systolic_volume_m3: f64,
    pub ejected_volume_m3: f64,
    pub ejection_fraction_volume: f64,
    pub ejection_fraction_outflow: f64,
    /// $|EF_V - EF_Q| / EF_V$.
    pub leakage_relative: f64,
    pub leakage_ok: bool,
    /// Cavity volume change before the valve opened, over EDV.
    pub isovolumetric_volume_change: f64,
    pub isovolumetric_ok: bool,
    pub peak_lv_pressure_pa: f64,
    pub peak_lv_pressure_time_s: f64,
    /// The rotation at the last sample [rad].
    pub final_rotation_rad: f64,
    /// Time of the peak outflow [s] (peak ejection).
    pub peak_outflow_time_s: f64,
}

impl Summary {
    pub fn peak_lv_pressure_mmhg(&self) -> f64 {
        mmhg(self.peak_lv_pressure_pa)
    }
    pub fn end_diastolic_volume_ml(&self) -> f64 {
        self.end_diastolic_volume_m3 * 1e6
    }
    pub fn end_systolic_volume_ml(&self) -> f64 {
        self.end_systolic_volume_m3 * 1e6
    }
}

impl TimeSeries {
    pub fn push(&mut self, s: Sample) {
        self.samples.push(s);
    }

    /// The summary; `None` with fewer than two samples or a non-positive EDV.
    pub fn summary(&self) -> Option<Summary> {
        let s = &self.samples;
        if s.len() < 2 || s[0].lv_volume_m3 <= 0.0 {
            return None;
        }
        let edv = s[0].lv_volume_m3;
        let esv = s
            .iter()
            .map(|x| x.lv_volume_m3)
            .fold(f64::INFINITY, f64::min);
        let ejected: f64 = self.ejected_every_step_m3.unwrap_or_else(|| {
            s.windows(2)
                .map(|w| {
                    0.5 * (w[0].outflow_m3_s + w[1].outflow_m3_s) * (w[1].time_s - w[0].time_s)
                })
                .sum()
        });
        let ef_v = (edv - esv) / edv;
        let ef_q = ejected / edv;
        let leakage = if ef_v > 0.0 {
            (ef_v - ef_q).abs() / ef_v
        } else {
            f64::INFINITY
        };
        let opened = s.iter().position(|x| x.valve_open).unwrap_or(s.len());
        let iso = s[..opened]
            .iter()
            .map(|x| (x.lv_volume_m3 - edv).abs() / edv)
            .fold(0.0, f64::max);
        let (peak_i, peak) = s
            .iter()
            .enumerate()
            .map(|(i, x)| (i, x.lv_pressure_pa))
            .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
        let peak_q = s
            .iter()
            .fold((0.0, f64::NEG_INFINITY), |a, x| {
                if x.outflow_m3_s > a.1 {
                    (x.time_s, x.outflow_m3_s)
                } else {
                    a
                }
            })
            .0;
        Some(Summary {
            end_diastolic_volume_m3: edv,
            end_systolic_volume_m3: esv,
            ejected_volume_m3: ejected,
            ejection_fraction_volume: ef_v,
            ejection_fraction_outflow: ef_q,
            leakage_relative: leakage,
            leakage_ok: leakage <= 0.02,
            isovolumetric_volume_change: iso,
            isovolumetric_ok: iso < 0.01,
            peak_lv_pressure_pa: peak,
            peak_lv_pressure_time_s: s[peak_i].time_s,
            final_rotation_rad: s[s.len() - 1].rotation_rad,
            peak_outflow_time_s: peak_q,
        })
    }

    /// Columns for a CSV or a plot: time [s], LVP [mmHg], AoP [mmHg], LVV
    /// [mL], Q [mL/s], valve (0/1), rotation [deg].
    pub fn clinical_rows(&self) -> impl Iterator<Item = [f64; 7]> + '_ {
        self.samples.iter().map(|x| {
            [
                x.time_s,
                x.lv_pressure_pa / PA_PER_MMHG,
                x.aortic_pressure_pa / PA_PER_MMHG,
                x.lv_volume_m3 * 1e6,
                x.outflow_m3_s * 1e6,
                if x.valve_open { 1.0 } else { 0.0 },
                x.rotation_rad.to_degrees(),
            ]
        })
    }
}

/// Mean and standard deviation [rad] of the rotation of `current` marker
/// positions against `initial` ones about the axis through `axis_point`
/// along `axis` (any length); counter-clockwise seen from the axis tip is
/// positive. Markers on the axis are skipped; `None` if none remain.
pub fn rotation_about_axis(
    initial: &[[f64; 3]],
    current: &[[f64; 3]],
    axis_point: [f64; 3],
    axis: [f64; 3],
) -> Option<(f64, f64)> {
    let l = norm(axis);
    if l == 0.0 || !l.is_finite() {
        return None;
    }
    let e = axis.map(|v| v / l);
    let project = |x: [f64; 3]| {
        let d = sub(x, axis_point);
        let a = dot(d, e);
        [d[0] - a * e[0], d[1] - a * e[1], d[2] - a * e[2]]
    };
    let mut angles = [0.0f64; 64];
    let mut n = 0;
    for (p0, p1) in initial.iter().zip(current) {
        let (a, b) = (project(*p0), project(*p1));
        if norm(a) < 1e-12 || norm(b) < 1e-12 || n == angles.len() {
            continue;
        }
        angles[n] = dot(cross(a, b), e).atan2(dot(a, b));
        n += 1;
    }
    if n == 0 {
        return None;
    }
    let mean = angles[..n].iter().sum::<f64>() / n as f64;
    let var = angles[..n].iter().map(|a| (a - mean).powi(2)).sum::<f64>() / n as f64;
    Some((mean, var.sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic systole: volume 120 mL, isovolumetric for 50 ms, then
    /// ejecting 80 mL along a cosine; outflow = -dV/dt.
    fn synthetic(leak: f64) -> TimeSeries {
        use std::f64::consts::PI;
        let mut ts = TimeSeries::default();
        let (edv, sv) = (120e-6, 80e-6);
        for k in 0..=3000 {
            let t = k as f64 * 1e-4;
            let (v, q, open) = if t < 0.05 {
                (edv, 0.0, false)
            } else {
                let x = (t - 0.05) / 0.25;
                let v = edv - sv * 0.5 * (1.0 - (PI * x).cos());
                let q = sv * 0.5 * PI / 0.25 * (PI * x).sin();
                (v, q * (1.0 - leak), true)
            };
            ts.push(Sample {
                time_s: t,
                lv_pressure_pa: (80.0 + 40.0 * (PI * t / 0.3).sin()) * PA_PER_MMHG,
                aortic_pressure_pa: 0.0,
                lv_volume_m3: v,
                outflow_m3_s: q,
                valve_open: open,
                valve_open_area: if open { 1.0 } else { 0.0 },
                rotation_rad: 0.1 * t,
            });
        }
        ts
    }

    #[test]
    fn ejection_fraction_two_ways_and_the_leakage_check() {
        let s = synthetic(0.0).summary().unwrap();
        assert!((s.ejection_fraction_volume - 80.0 / 120.0).abs() < 1e-12);
        assert!((s.ejection_fraction_outflow - 80.0 / 120.0).abs() < 1e-6);
        assert!(s.leakage_ok && s.isovolumetric_ok);
        assert!((s.peak_lv_pressure_mmhg() - 120.0).abs() < 1e-6);
        assert!((s.peak_lv_pressure_time_s - 0.15).abs() < 1e-9);
        // 5 % of the displaced volume lost: caught
        let leaky = synthetic(0.05).summary().unwrap();
        assert!(!leaky.leakage_ok);
        assert!((leaky.leakage_relative - 0.05).abs() < 1e-4);
        let rows: Vec<_> = synthetic(0.0).clinical_rows().collect();
        assert!((rows[0][3] - 120.0).abs() < 1e-9);
    }

    #[test]
    fn rotation_of_markers_about_the_axis() {
        let angle = 8.5f64.to_radians();
        let init = [
            [0.02, 0.0, 0.01],
            [0.0, 0.02, 0.01],
            [-0.02, 0.0, 0.01],
            [0.0, -0.02, 0.01],
        ];
        let (c, s) = (angle.cos(), angle.sin());
        let cur: Vec<[f64; 3]> = init
            .iter()
            .map(|p| [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2] - 0.003])
            .collect();
        let (mean, sd) = rotation_about_axis(&init, &cur, [0.0; 3], [0.0, 0.0, 2.0]).unwrap();
        assert!((mean - angle).abs() < 1e-12 && sd < 1e-12);
        let (mean, _) = rotation_about_axis(&init, &cur, [0.0; 3], [0.0, 0.0, -1.0]).unwrap();
        assert!((mean + angle).abs() < 1e-12);
        assert!(rotation_about_axis(&init, &cur, [0.0; 3], [0.0; 3]).is_none());
    }
}
