//! Activation histories $a(t)\in[0,1]$.
//!
//! - `Ramp`: $a = \min(t/T, 1)$, the seeds' linear actuation ramp.
//! - `PressureTable`: the supply pressure ramps linearly to $p_{max}$ over $T$
//!   and $a(p)$ is read from a monotone table (seed 000: most of the PAMs'
//!   contraction happens at low pressure, so the table is concave).
//! - `Explicit`: piecewise-linear $a(t)$ through given points.

use crate::error::{FeError, check_positive, check_range};

#[derive(Debug, Clone, PartialEq)]
pub enum ActivationHistory {
    Ramp {
        end_time_s: f64,
    },
    PressureTable {
        end_time_s: f64,
        max_pressure_pa: f64,
        /// Table abscissae [Pa], strictly increasing, first 0.
        pressure_pa: Vec<f64>,
        /// Activation at each table pressure, in [0, 1].
        activation: Vec<f64>,
    },
    Explicit {
        times_s: Vec<f64>,
        activation: Vec<f64>,
    },
}

fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    if x <= xs[0] {
        return ys[0];
    }
    for i in 1..xs.len() {
        if x <= xs[i] {
            let w = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
            return ys[i - 1] + w * (ys[i] - ys[i - 1]);
        }
    }
    *ys.last().expect("non-empty")
}

fn check_table(name: &'static str, xs: &[f64], ys: &[f64]) -> Result<(), FeError> {
    if xs.len() < 2 || xs.len() != ys.len() {
        return Err(FeError::WrongLength {
            name,
            got: ys.len(),
            expected: xs.len().max(2),
        });
    }
    for w in xs.windows(2) {
        if w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater) {
            return Err(FeError::InvalidParameter {
                name,
                value: w[1],
                allowed: "strictly increasing abscissae",
            });
        }
    }
    for &y in ys {
        check_range(name, y, 0.0, 1.0, true, true, "activation in [0, 1]")?;
    }
    Ok(())
}

impl ActivationHistory {
    pub fn validate(&self) -> Result<(), FeError> {
        match self {
            ActivationHistory::Ramp { end_time_s } => {
                check_positive("end_time_s", *end_time_s).map(|_| ())
            }
            ActivationHistory::PressureTable {
                end_time_s,
                max_pressure_pa,
                pressure_pa,
                activation,
            } => {
                check_positive("end_time_s", *end_time_s)?;
                check_positive("max_pressure_pa", *max_pressure_pa)?;
                check_table("pressure_pa", pressure_pa, activation)
            }
            ActivationHistory::Explicit {
                times_s,
                activation,
            } => check_table("times_s", times_s, activation),
        }
    }

    /// Activation at time `t` [s].
    pub fn at(&self, t: f64) -> f64 {
        match self {
            ActivationHistory::Ramp { end_time_s } => (t / end_time_s).clamp(0.0, 1.0),
            ActivationHistory::PressureTable {
                end_time_s,
                max_pressure_pa,
                pressure_pa,
                activation,
            } => {
                let p = max_pressure_pa * (t / end_time_s).clamp(0.0, 1.0);
                interp(pressure_pa, activation, p)
            }
            ActivationHistory::Explicit {
                times_s,
                activation,
            } => interp(times_s, activation, t),
        }
    }

    /// End of the history [s].
    pub fn end_time(&self) -> f64 {
        match self {
            ActivationHistory::Ramp { end_time_s }
            | ActivationHistory::PressureTable { end_time_s, .. } => *end_time_s,
            ActivationHistory::Explicit { times_s, .. } => *times_s.last().unwrap_or(&0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histories_interpolate_and_validate() {
        let r = ActivationHistory::Ramp { end_time_s: 0.3 };
        assert_eq!(r.at(0.15), 0.5);
        assert_eq!(r.at(1.0), 1.0);
        let p = ActivationHistory::PressureTable {
            end_time_s: 1.0,
            max_pressure_pa: 137.9e3,
            pressure_pa: vec![0.0, 34.5e3, 137.9e3],
            activation: vec![0.0, 0.7, 1.0],
        };
        p.validate().unwrap();
        assert!((p.at(0.25) - 0.7 * (0.25 * 137.9e3) / 34.5e3).abs() < 1e-12);
        assert_eq!(p.at(1.0), 1.0);
        let bad = ActivationHistory::Explicit {
            times_s: vec![0.0, 0.0],
            activation: vec![0.0, 1.0],
        };
        assert!(bad.validate().unwrap_err().to_string().contains("times_s"));
    }
}
