//! The aortic pressure behind the valve: a prescribed waveform (built in or
//! from a CSV table) or a 3-element Windkessel driven by the outflow.

use crate::error::{CouplingError, positive};
use crate::units::{M3_PA_PER_ML_MMHG, PA_PER_MMHG, PA_S_M3_PER_MMHG_S_ML};
use std::f64::consts::PI;

/// The built-in systolic aortic pressure, $p(t)$ in mmHg for $t$ in s:
/// $$p(t) = \begin{cases}
///   p_0 & t \le 0\\
///   p_0 + (p_{max} - p_0)\,\tfrac12\left(1 - \cos\frac{\pi t}{t_{peak}}\right) & 0 < t \le t_{peak}\\
///   p_{max} - (p_{max} - p_{end})\,\tfrac12\left(1 - \cos\frac{\pi (t - t_{peak})}{T - t_{peak}}\right) & t_{peak} < t \le T\\
///   p_{end} & t > T
/// \end{cases}$$
/// with the defaults $p_0 = 80$, $p_{max} = 120$, $p_{end} = 100$ mmHg,
/// $t_{peak} = 0.12$ s and $T = 0.3$ s: the diastolic 80 mmHg at the start of
/// ejection, the systolic peak of 120 mmHg at 40 % of the ejection (as in
/// typical aortic tracings) and 100 mmHg at the end of the 0.3 s ejection.
/// Raised-cosine pieces make $p$ and $dp/dt$ continuous ($dp/dt = 0$ at the
/// start, the peak and the end).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SystolicWaveform {
    pub start_mmhg: f64,
    pub peak_mmhg: f64,
    pub end_mmhg: f64,
    pub peak_time_s: f64,
    pub duration_s: f64,
}

impl Default for SystolicWaveform {
    fn default() -> Self {
        SystolicWaveform {
            start_mmhg: 80.0,
            peak_mmhg: 120.0,
            end_mmhg: 100.0,
            peak_time_s: 0.12,
            duration_s: 0.3,
        }
    }
}

impl SystolicWaveform {
    /// Check the times: $0 < t_{peak} < T$.
    pub fn validate(&self) -> Result<(), CouplingError> {
        positive("aortic.peak_time_s", self.peak_time_s)?;
        if !(self.duration_s > self.peak_time_s && self.duration_s.is_finite()) {
            return Err(CouplingError::OutOfRange {
                name: "aortic.duration_s",
                value: self.duration_s,
                allowed: "> aortic.peak_time_s",
            });
        }
        for (name, v) in [
            ("aortic.start_mmhg", self.start_mmhg),
            ("aortic.peak_mmhg", self.peak_mmhg),
            ("aortic.end_mmhg", self.end_mmhg),
        ] {
            if !v.is_finite() {
                return Err(CouplingError::OutOfRange {
                    name,
                    value: v,
                    allowed: "finite",
                });
            }
        }
        Ok(())
    }

    /// $p(t)$ [Pa].
    pub fn pressure_pa(&self, t_s: f64) -> f64 {
        let ramp = |x: f64| 0.5 * (1.0 - (PI * x).cos());
        let mmhg = if t_s <= 0.0 {
            self.start_mmhg
        } else if t_s <= self.peak_time_s {
            self.start_mmhg + (self.peak_mmhg - self.start_mmhg) * ramp(t_s / self.peak_time_s)
        } else if t_s <= self.duration_s {
            let x = (t_s - self.peak_time_s) / (self.duration_s - self.peak_time_s);
            self.peak_mmhg - (self.peak_mmhg - self.end_mmhg) * ramp(x)
        } else {
            self.end_mmhg
        };
        mmhg * PA_PER_MMHG
    }
}

/// A tabulated waveform, linear between samples, held constant before the
/// first and after the last.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TabulatedWaveform {
    time_s: Vec<f64>,
    pressure_pa: Vec<f64>,
}

impl TabulatedWaveform {
    /// Parse CSV text with the header `time_s,pressure_mmhg` and rows of two
    /// numbers; times strictly increasing; blank lines and `#` comments
    /// skipped.
    pub fn from_csv(text: &str) -> Result<Self, CouplingError> {
        let mut time_s = Vec::new();
        let mut pressure_pa = Vec::new();
        let mut header = false;
        for (i, raw) in text.lines().enumerate() {
            let line = raw.trim();
            let no = i + 1;
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let cols: Vec<&str> = line.split(',').map(str::trim).collect();
            if !header {
                if cols != ["time_s", "pressure_mmhg"] {
                    return Err(CouplingError::Waveform {
                        line: no,
                        what: format!("header must be `time_s,pressure_mmhg`, found `{line}`"),
                    });
                }
                header = true;
                continue;
            }
            if cols.len() != 2 {
                return Err(CouplingError::Waveform {
                    line: no,
                    what: format!("expected 2 columns, found {}", cols.len()),
                });
            }
            let parse = |s: &str, what: &str| {
                s.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| CouplingError::Waveform {
                        line: no,
                        what: format!("{what} `{s}` is not a finite number"),
                    })
            };
            let t = parse(cols[0], "time_s")?;
            let p = parse(cols[1], "pressure_mmhg")?;
            if let Some(&last) = time_s.last()
                && t <= last
            {
                return Err(CouplingError::Waveform {
                    line: no,
                    what: format!("time_s = {t} does not increase (previous {last})"),
                });
            }
            time_s.push(t);
            pressure_pa.push(p * PA_PER_MMHG);
        }
        if time_s.is_empty() {
            return Err(CouplingError::Waveform {
                line: 0,
                what: "no data rows".into(),
            });
        }
        Ok(TabulatedWaveform {
            time_s,
            pressure_pa,
        })
    }

    /// $p(t)$ [Pa].
    pub fn pressure_pa(&self, t_s: f64) -> f64 {
        let n = self.time_s.len();
        if t_s <= self.time_s[0] {
            return self.pressure_pa[0];
        }
        if t_s >= self.time_s[n - 1] {
            return self.pressure_pa[n - 1];
        }
        let j = self.time_s.partition_point(|&t| t <= t_s);
        let (t0, t1) = (self.time_s[j - 1], self.time_s[j]);
        let w = (t_s - t0) / (t1 - t0);
        (1.0 - w) * self.pressure_pa[j - 1] + w * self.pressure_pa[j]
    }
}

/// Three-element Windkessel: a proximal resistance $R_p$ in series with a
/// compliance $C$ parallel to a distal resistance $R_d$ (venous pressure 0):
/// $$p_{Ao} = p_C + R_p Q,\qquad C\,\frac{dp_C}{dt} = Q - \frac{p_C}{R_d}.$$
/// Integrated with the trapezoidal rule (implicit, A-stable, second
/// order): with $a = \Delta t/(2 R_d C)$,
/// $$p_C^{n+1} = \frac{(1 - a)\,p_C^n + \frac{\Delta t}{2C}(Q^n + Q^{n+1})}{1 + a}.$$
/// Defaults (REFERENCE.md): $R_p = 0.058$ mmHg s/mL, $C = 1.54$ mL/mmHg,
/// $R_d = 0.889$ mmHg s/mL; SI inside.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Windkessel {
    /// $R_p$ [Pa s/m³].
    pub proximal_resistance_pa_s_m3: f64,
    /// $C$ [m³/Pa].
    pub compliance_m3_pa: f64,
    /// $R_d$ [Pa s/m³].
    pub distal_resistance_pa_s_m3: f64,
    /// $p_C$ [Pa], the state.
    pub capacitor_pressure_pa: f64,
    /// $Q^n$ [m³/s] of the last committed step.
    pub last_flow_m3_s: f64,
}

impl Windkessel {
    /// The literature parameters with $p_C(0)$ = `initial_pressure_pa`.
    pub fn reference(initial_pressure_pa: f64) -> Self {
        Windkessel {
            proximal_resistance_pa_s_m3: 0.058 * PA_S_M3_PER_MMHG_S_ML,
            compliance_m3_pa: 1.54 * M3_PA_PER_ML_MMHG,
            distal_resistance_pa_s_m3: 0.889 * PA_S_M3_PER_MMHG_S_ML,
            capacitor_pressure_pa: initial_pressure_pa,
            last_flow_m3_s: 0.0,
        }
    }

    pub fn validate(&self) -> Result<(), CouplingError> {
        if !(self.proximal_resistance_pa_s_m3 >= 0.0
            && self.proximal_resistance_pa_s_m3.is_finite())
        {
            return Err(CouplingError::OutOfRange {
                name: "windkessel.proximal_resistance",
                value: self.proximal_resistance_pa_s_m3,
                allowed: "finite and >= 0",
            });
        }
        positive("windkessel.compliance", self.compliance_m3_pa)?;
        positive(
            "windkessel.distal_resistance",
            self.distal_resistance_pa_s_m3,
        )?;
        Ok(())
    }

    fn next_capacitor_pressure(&self, dt_s: f64, flow_m3_s: f64) -> f64 {
        let c = self.compliance_m3_pa;
        let a = dt_s / (2.0 * self.distal_resistance_pa_s_m3 * c);
        ((1.0 - a) * self.capacitor_pressure_pa
            + dt_s / (2.0 * c) * (self.last_flow_m3_s + flow_m3_s))
            / (1.0 + a)
    }

    /// $p_{Ao}^{n+1}$ [Pa] for a trial end-of-step flow, without changing
    /// the state (for the coupling iterations).
    pub fn trial_pressure_pa(&self, dt_s: f64, flow_m3_s: f64) -> f64 {
        self.next_capacitor_pressure(dt_s, flow_m3_s) + self.proximal_resistance_pa_s_m3 * flow_m3_s
    }

    /// Advance one step with end-of-step flow $Q^{n+1}$; returns $p_{Ao}^{n+1}$ [Pa].
    pub fn advance(&mut self, dt_s: f64, flow_m3_s: f64) -> f64 {
        self.capacitor_pressure_pa = self.next_capacitor_pressure(dt_s, flow_m3_s);
        self.last_flow_m3_s = flow_m3_s;
        self.capacitor_pressure_pa + self.proximal_resistance_pa_s_m3 * flow_m3_s
    }

    /// $p_{Ao}$ [Pa] now.
    pub fn pressure_pa(&self) -> f64 {
        self.capacitor_pressure_pa + self.proximal_resistance_pa_s_m3 * self.last_flow_m3_s
    }
}

/// Where the aortic pressure comes from.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum AorticLoad {
    /// The built-in systolic waveform (the default).
    Waveform(SystolicWaveform),
    /// A CSV table.
    Table(TabulatedWaveform),
    /// A Windkessel driven by the computed outflow.
    Windkessel(Windkessel),
}

impl Default for AorticLoad {
    fn default() -> Self {
        AorticLoad::Waveform(SystolicWaveform::default())
    }
}

impl AorticLoad {
    /// $p_{Ao}$ [Pa] at the end of a step to `t_s` with trial outflow
    /// `flow_m3_s` (used only by the Windkessel), state unchanged.
    pub fn trial_pressure_pa(&self, t_s: f64, dt_s: f64, flow_m3_s: f64) -> f64 {
        match self {
            AorticLoad::Waveform(w) => w.pressure_pa(t_s),
            AorticLoad::Table(w) => w.pressure_pa(t_s),
            AorticLoad::Windkessel(w) => w.trial_pressure_pa(dt_s, flow_m3_s),
        }
    }

    /// Commit the step to `t_s` with outflow `flow_m3_s`; returns $p_{Ao}$ [Pa].
    pub fn advance(&mut self, t_s: f64, dt_s: f64, flow_m3_s: f64) -> f64 {
        match self {
            AorticLoad::Waveform(w) => w.pressure_pa(t_s),
            AorticLoad::Table(w) => w.pressure_pa(t_s),
            AorticLoad::Windkessel(w) => w.advance(dt_s, flow_m3_s),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::mmhg;

    #[test]
    fn builtin_waveform_hits_its_three_pressures_smoothly() {
        let w = SystolicWaveform::default();
        w.validate().unwrap();
        assert!((mmhg(w.pressure_pa(0.0)) - 80.0).abs() < 1e-9);
        assert!((mmhg(w.pressure_pa(0.12)) - 120.0).abs() < 1e-9);
        assert!((mmhg(w.pressure_pa(0.3)) - 100.0).abs() < 1e-9);
        let mut max: f64 = 0.0;
        let mut prev = w.pressure_pa(0.0);
        for k in 1..=3000 {
            let p = w.pressure_pa(k as f64 * 1e-4);
            // continuous: no jump above the slope bound pi/2 * 40 mmHg / 0.12 s * dt
            assert!((p - prev).abs() < 0.06 * PA_PER_MMHG);
            max = max.max(p);
            prev = p;
        }
        assert!((mmhg(max) - 120.0).abs() < 1e-6);
        assert!(
            SystolicWaveform {
                peak_time_s: 0.4,
                ..w
            }
            .validate()
            .is_err()
        );
    }

    #[test]
    fn csv_waveform_interpolates_and_rejects_bad_rows() {
        let w =
            TabulatedWaveform::from_csv("# aortic\ntime_s,pressure_mmhg\n0,80\n0.1,120\n0.3,100\n")
                .unwrap();
        assert!((mmhg(w.pressure_pa(0.05)) - 100.0).abs() < 1e-9);
        assert!((mmhg(w.pressure_pa(0.2)) - 110.0).abs() < 1e-9);
        assert!((mmhg(w.pressure_pa(-1.0)) - 80.0).abs() < 1e-9);
        assert!((mmhg(w.pressure_pa(9.0)) - 100.0).abs() < 1e-9);
        let bad_header = TabulatedWaveform::from_csv("t,p\n0,80\n").unwrap_err();
        assert!(matches!(
            bad_header,
            CouplingError::Waveform { line: 1, .. }
        ));
        let not_increasing =
            TabulatedWaveform::from_csv("time_s,pressure_mmhg\n0,80\n0,90\n").unwrap_err();
        assert!(matches!(
            not_increasing,
            CouplingError::Waveform { line: 3, .. }
        ));
        let nan = TabulatedWaveform::from_csv("time_s,pressure_mmhg\n0,nan\n").unwrap_err();
        assert!(matches!(nan, CouplingError::Waveform { line: 2, .. }));
    }

    /// Constant flow Q from p_C(0) = p0: p_C(t) = Q Rd + (p0 - Q Rd) e^{-t/(Rd C)},
    /// p_Ao = p_C + Rp Q. Second-order convergence in dt.
    #[test]
    fn windkessel_matches_the_analytic_step_response_at_second_order() {
        let p0 = 80.0 * PA_PER_MMHG;
        let q = 300e-6; // 300 mL/s
        let t_end = 0.3;
        let mut errors = Vec::new();
        for steps in [30usize, 60, 120] {
            let mut wk = Windkessel::reference(p0);
            wk.validate().unwrap();
            // a step in flow at t = 0+: the trapezoid sees Q^0 = Q
            wk.last_flow_m3_s = q;
            let dt = t_end / steps as f64;
            let mut p = 0.0;
            for _ in 0..steps {
                p = wk.advance(dt, q);
            }
            let rd = wk.distal_resistance_pa_s_m3;
            let tau = rd * wk.compliance_m3_pa;
            let exact =
                q * rd + (p0 - q * rd) * (-t_end / tau).exp() + wk.proximal_resistance_pa_s_m3 * q;
            errors.push((p - exact).abs() / exact);
        }
        assert!(errors[0] < 1e-4, "{errors:?}");
        for k in 1..errors.len() {
            let order = (errors[k - 1] / errors[k]).log2();
            assert!((order - 2.0).abs() < 0.1, "order {order}, {errors:?}");
        }
        // zero flow: pure decay towards 0 with time constant Rd C = 1.369 s
        let mut wk = Windkessel::reference(p0);
        for _ in 0..1000 {
            wk.advance(1e-3, 0.0);
        }
        let tau = wk.distal_resistance_pa_s_m3 * wk.compliance_m3_pa;
        assert!((tau - 0.889 * 1.54).abs() < 1e-12);
        assert!((wk.pressure_pa() / (p0 * (-1.0 / tau).exp()) - 1.0).abs() < 1e-6);
    }
}
