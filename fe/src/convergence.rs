//! Resolution studies of the myocardium model: how dLVV, dLVP, the
//! sub-apical rotation and the captured actuator volume change as the mesh
//! or the actuator-membership sub-sampling is refined, and the observed
//! order and Richardson extrapolation of such a sequence.
//!
//! A level is one [`Resolution`] (mesh divisions and sub-points per Gauss
//! octant, $m^3$ per Gauss point, see [`crate::actuator::embed`]). Every
//! level runs the design twice, as the cases do: no-load (dLVV, rotation)
//! and blocked with the fluid's bulk modulus (dLVP).
//!
//! # Observed order with unequal refinement ratios
//!
//! For three levels of size $h_1 > h_2 > h_3$ with values $f_i = f^* + C h_i^p$
//! the ratio of successive differences fixes $p$:
//!
//! $$ r = \frac{f_1 - f_2}{f_2 - f_3} = \frac{h_1^p - h_2^p}{h_2^p - h_3^p}, $$
//!
//! solved for $p$ by bisection (the right side rises monotonically with $p$);
//! then $f^* = f_3 + (f_3 - f_2)\,h_3^p / (h_2^p - h_3^p)$. A sequence whose
//! differences change sign ($r \le 0$, oscillating) or whose order falls
//! outside $[0.1, 8]$ has no estimate ([`richardson`] returns `None`).

use crate::error::FeError;
use crate::myocardium::{CavityMode, LvMesh, Myocardium};
use crate::solver::statics::StaticSettings;

/// One level of a resolution study.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolution {
    pub mesh: LvMesh,
    /// Sub-points per direction per Gauss-point octant (m; m^3 per point).
    pub subsamples: usize,
}

/// The measured quantities of one level.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelResult {
    pub resolution: Resolution,
    pub elements: usize,
    /// No-load volume reduction [% of the undeformed cavity].
    pub dlvv_percent: f64,
    /// Blocked cavity pressure at the level's activation [mmHg].
    pub dlvp_mmhg: f64,
    /// The blocked cavity pressure's largest value over the activation ramp
    /// [mmHg] and the fraction of the level's activation where it was
    /// reached ([`crate::myocardium::MyocardiumResult::blocked_pressure_peak`]);
    /// equal to `dlvp_mmhg` at fraction 1 when the ramp is not past a
    /// maximum.
    pub dlvp_peak_mmhg: f64,
    pub dlvp_peak_activation: f64,
    /// Sub-apical (first marker plane) rotation, no-load, mean and SD [deg].
    pub rotation_mean_deg: f64,
    pub rotation_sd_deg: f64,
    /// Captured / nominal actuator volume, summed over all actuators (1 with
    /// [`crate::actuator::ActuatorVolume::Nominal`]).
    pub captured_fraction: f64,
    /// Sampled / nominal actuator volume, before any volume-consistent
    /// scaling.
    pub sampled_fraction: f64,
    /// Wall time of both solves and both set-ups [s].
    pub wall_seconds: f64,
}

impl Resolution {
    /// `design` on this mesh and sub-point count, with `cavity`.
    pub fn of(&self, design: &Myocardium, cavity: CavityMode) -> Myocardium {
        Myocardium {
            mesh: self.mesh,
            subsamples: self.subsamples,
            cavity,
            ..design.clone()
        }
    }
}

impl std::fmt::Display for Resolution {
    /// `NCxNLxNT m=M`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let m = &self.mesh;
        write!(
            f,
            "{}x{}x{} m={}",
            m.circumferential, m.longitudinal, m.transmural, self.subsamples
        )
    }
}

impl std::fmt::Display for LevelResult {
    /// One line: resolution, elements, dLVV, dLVP (with its maximum over
    /// the ramp when the final value is below it), rotation, captured volume
    /// fraction and wall time.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let peak = if self.dlvp_peak_mmhg > self.dlvp_mmhg * (1.0 + 1e-3) {
            format!(
                " (maximum {:.1} mmHg at {:.3} of the activation)",
                self.dlvp_peak_mmhg, self.dlvp_peak_activation
            )
        } else {
            String::new()
        };
        write!(
            f,
            "{} ({} el): dLVV {:.2} %, dLVP {:.1} mmHg{peak}, rotation {:.2} +- {:.2} deg, captured {:.3} (sampled {:.3}), {:.0} s",
            self.resolution,
            self.elements,
            self.dlvv_percent,
            self.dlvp_mmhg,
            self.rotation_mean_deg,
            self.rotation_sd_deg,
            self.captured_fraction,
            self.sampled_fraction,
            self.wall_seconds
        )
    }
}

/// Runs `design` at `resolution`: no-load then blocked with `bulk_modulus_pa`.
pub fn run_level(
    design: &Myocardium,
    resolution: Resolution,
    bulk_modulus_pa: f64,
    settings: &StaticSettings,
) -> Result<LevelResult, FeError> {
    let start = std::time::Instant::now();
    let (built, free) = resolution.of(design, CavityMode::NoLoad).run(settings)?;
    let (_, blocked) = resolution
        .of(design, CavityMode::Blocked { bulk_modulus_pa })
        .run(settings)?;
    let (dlvp_peak_activation, dlvp_peak_mmhg) = blocked
        .blocked_pressure_peak()
        .unwrap_or((1.0, blocked.dlvp_mmhg));
    let captured: f64 = built.embed.captured_volume_m3.iter().sum();
    let sampled: f64 = built.embed.sampled_volume_m3.iter().sum();
    let nominal: f64 = built.embed.nominal_volume_m3.iter().sum();
    let rotation = free.rotations.first().ok_or(FeError::InvalidParameter {
        name: "marker_planes (count)",
        value: 0.0,
        allowed: "at least one marker plane (the sub-apical rotation)",
    })?;
    Ok(LevelResult {
        resolution,
        elements: built.model.mesh.elements.len(),
        dlvv_percent: free.dlvv_percent,
        dlvp_mmhg: blocked.dlvp_mmhg,
        dlvp_peak_mmhg,
        dlvp_peak_activation,
        rotation_mean_deg: rotation.mean_deg,
        rotation_sd_deg: rotation.sd_deg,
        captured_fraction: captured / nominal,
        sampled_fraction: sampled / nominal,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}

/// The blocked pressure's maximum of one level: the largest cavity
/// pressure over the activation ramp and where it was reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakLevel {
    pub resolution: Resolution,
    pub elements: usize,
    /// Largest blocked cavity pressure over the ramp [mmHg].
    pub peak_mmhg: f64,
    /// The activation (0-1, [`Myocardium::activation`]) where it was
    /// reached: the ramp's load factor times the ramp's target.
    pub peak_activation: f64,
    /// The vertex of the parabola through the largest sample and its
    /// neighbours, as (activation, mmHg)
    /// ([`crate::myocardium::MyocardiumResult::blocked_pressure_peak_parabola`]):
    /// its distance from the largest sample estimates the latter's sampling
    /// error; `None` where the ramp passed no maximum or the spacing around
    /// it is too uneven ([`crate::myocardium::parabolic_maximum`]).
    pub parabola: Option<(f64, f64)>,
    /// Blocked cavity pressure at the end of the ramp [mmHg].
    pub final_mmhg: f64,
    /// Wall time of the set-up and the solve [s].
    pub wall_seconds: f64,
}

impl std::fmt::Display for PeakLevel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} ({} el): maximum {:.1} mmHg at {:.3} of the activation",
            self.resolution, self.elements, self.peak_mmhg, self.peak_activation
        )?;
        if let Some((a, p)) = self.parabola {
            write!(f, " (parabola {p:.1} mmHg at {a:.3})")?;
        }
        write!(
            f,
            ", {:.1} mmHg at the end, {:.0} s",
            self.final_mmhg, self.wall_seconds
        )
    }
}

/// Runs `design` blocked (bulk modulus `bulk_modulus_pa`) at `resolution`
/// and returns its pressure maximum over the ramp to `design.activation`.
/// A maximum at the end of the ramp means the ramp did not pass one: the
/// caller should ramp further.
pub fn run_blocked_peak(
    design: &Myocardium,
    resolution: Resolution,
    bulk_modulus_pa: f64,
    settings: &StaticSettings,
) -> Result<PeakLevel, FeError> {
    let start = std::time::Instant::now();
    let (built, blocked) = resolution
        .of(design, CavityMode::Blocked { bulk_modulus_pa })
        .run(settings)?;
    let (lambda, peak_mmhg) = blocked
        .blocked_pressure_peak()
        .unwrap_or((1.0, blocked.dlvp_mmhg));
    Ok(PeakLevel {
        resolution,
        elements: built.model.mesh.elements.len(),
        peak_mmhg,
        peak_activation: lambda * design.activation,
        parabola: blocked
            .blocked_pressure_peak_parabola()
            .map(|(l, p)| (l * design.activation, p)),
        final_mmhg: blocked.dlvp_mmhg,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}

/// Observed order and extrapolated value of a three-level sequence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Richardson {
    pub order: f64,
    pub extrapolated: f64,
}

/// Observed order and Richardson extrapolation of values `f` at sizes `h`
/// (strictly decreasing, positive); `None` for an oscillating or stagnant
/// sequence or an order outside [0.1, 8] (see the module docs).
pub fn richardson(h: [f64; 3], f: [f64; 3]) -> Option<Richardson> {
    if !(h[0] > h[1] && h[1] > h[2] && h[2] > 0.0) || f.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let (d12, d23) = (f[0] - f[1], f[1] - f[2]);
    if d23 == 0.0 || d12 == 0.0 {
        return None;
    }
    let r = d12 / d23;
    if r <= 0.0 {
        return None;
    }
    let g = |p: f64| (h[0].powf(p) - h[1].powf(p)) / (h[1].powf(p) - h[2].powf(p)) - r;
    let (lo, hi) = (0.1, 8.0);
    if g(lo) > 0.0 || g(hi) < 0.0 {
        return None;
    }
    let p = crate::verification::bisect(g, lo, hi);
    let (a, b) = (h[1].powf(p), h[2].powf(p));
    Some(Richardson {
        order: p,
        extrapolated: f[2] + (f[2] - f[1]) * b / (a - b),
    })
}

/// Characteristic element size of a level relative to one element per wall
/// [1]: $N_e^{-1/3}$ (the LV meshes refine all three directions together).
pub fn mesh_size(mesh: &LvMesh) -> f64 {
    ((mesh.circumferential * mesh.longitudinal * mesh.transmural) as f64).powf(-1.0 / 3.0)
}

/// Sub-cell size of the membership sampling relative to a Gauss octant: 1/m.
pub fn subsample_size(subsamples: usize) -> f64 {
    1.0 / subsamples as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn richardson_recovers_order_and_limit_with_unequal_ratios() {
        let h: [f64; 3] = [1.0 / 24.0, 1.0 / 32.0, 1.0 / 48.0];
        let f = h.map(|x| 3.0 - 40.0 * x.powf(1.7));
        let r = richardson(h, f).expect("monotone");
        assert!((r.order - 1.7).abs() < 1e-9, "{r:?}");
        assert!((r.extrapolated - 3.0).abs() < 1e-9, "{r:?}");
    }

    #[test]
    fn richardson_refuses_oscillation_and_bad_sizes() {
        let h = [0.3, 0.2, 0.1];
        assert!(richardson(h, [1.0, 2.0, 1.5]).is_none());
        assert!(richardson([0.1, 0.2, 0.3], [1.0, 2.0, 2.5]).is_none());
        assert!(richardson(h, [1.0, f64::NAN, 2.0]).is_none());
    }
}
