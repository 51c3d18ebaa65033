//! The outlet on the basal cap and the unidirectional (aortic) valve.
//!
//! The valve has two states. Closed, the outlet is a wall (no flow either
//! way). It opens when the LV pressure exceeds the aortic pressure,
//! $p_{LV} > p_{Ao}$; open, the outlet carries $p_{Ao}$ as a pressure
//! boundary, and it closes as soon as the outflow reverses ($Q < 0$), so no
//! backflow enters the ventricle. A valve that closes on flow reversal,
//! rather than on $p_{LV} < p_{Ao}$, lets the decelerating jet keep
//! ejecting against a small adverse pressure difference, as a real aortic
//! valve does.
//!
//! The opening takes a finite time $T_{open}$ (case key
//! `outlet.valve_opening_time_ms`, default 0: at once, the seed's ideal
//! "virtual unidirectional valve"): the open area grows as
//! $A(t) = A_{max}\,\min((t - t_{open})/T_{open}, 1)$, the opening's lattice
//! nodes turning from solid to fluid ring by ring from its centre, the
//! innermost ring at once
//! ([`crate::systole::layout::Layout::set_valve_opening`]). A real aortic
//! valve takes tens of milliseconds to open (van Steenhoven et al. 1981,
//! "In vivo cinematographic analysis of behavior of the aortic valve",
//! open-chest dogs: 32 ms, fully open at about 75 % of the peak flow); a
//! slow opening throttles the early ejection and raises the peak LV
//! pressure (`cases/README.md` gives the measured sensitivity). Closing
//! stays instantaneous, on flow reversal (a simplification: the same study
//! saw most of the closure while the flow still decelerated).

use crate::error::{CouplingError, positive};
use crate::surface::{dot, norm, sub};

/// Default time the valve takes to open fully [s] (case key
/// `outlet.valve_opening_time_ms`).
pub const DEFAULT_OPENING_TIME_S: f64 = 0.0;

/// State of the valve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum ValveState {
    #[default]
    Closed,
    Open,
}

/// The unidirectional valve's state machine.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Valve {
    pub state: ValveState,
    /// Number of openings so far (a regression check: one per systole).
    pub openings: usize,
}

impl Valve {
    /// Update from the pressures [Pa] and the outflow [m³/s] (positive out
    /// of the ventricle) at the end of a step.
    pub fn update(&mut self, p_lv_pa: f64, p_ao_pa: f64, outflow_m3_s: f64) -> ValveState {
        self.state = match self.state {
            ValveState::Closed if p_lv_pa > p_ao_pa => {
                self.openings += 1;
                ValveState::Open
            }
            ValveState::Open if outflow_m3_s < 0.0 => ValveState::Closed,
            s => s,
        };
        self.state
    }

    pub fn is_open(&self) -> bool {
        self.state == ValveState::Open
    }
}

/// The ideal valve as a lumped flow law: $Q = (p_{LV} - p_{Ao})/R$ while
/// $p_{LV} > p_{Ao}$, else 0. `resistance_pa_s_m3` > 0.
pub fn ideal_valve_flow(p_lv_pa: f64, p_ao_pa: f64, resistance_pa_s_m3: f64) -> f64 {
    ((p_lv_pa - p_ao_pa) / resistance_pa_s_m3).max(0.0)
}

/// A smooth valve: the open resistance switches on with a tanh of the
/// pressure difference of width `width_pa`,
/// $Q = \tfrac12\left(1 + \tanh\frac{\Delta p}{w}\right)\Delta p / R$ with
/// $\Delta p = p_{LV} - p_{Ao}$. Backflow is at most about $0.28\,w/R$
/// (at $\Delta p \approx -0.64\,w$): small for small $w$.
pub fn smooth_valve_flow(
    p_lv_pa: f64,
    p_ao_pa: f64,
    resistance_pa_s_m3: f64,
    width_pa: f64,
) -> f64 {
    let dp = p_lv_pa - p_ao_pa;
    0.5 * (1.0 + (dp / width_pa).tanh()) * dp / resistance_pa_s_m3
}

/// Which part of the basal cap is the outflow opening.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum OutletShape {
    /// The whole cap (the default, as the seed's "artificial cap at the
    /// basal plane").
    #[default]
    WholeCap,
    /// A circular orifice in the cap plane.
    Orifice {
        /// Centre [m], on the cap plane.
        centre_m: [f64; 3],
        /// Diameter [m].
        diameter_m: f64,
    },
}

/// The basal cap: a plane through `point_m` with unit normal `normal`
/// pointing out of the ventricle, and the opening on it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outlet {
    pub point_m: [f64; 3],
    pub normal: [f64; 3],
    pub shape: OutletShape,
}

impl Outlet {
    /// A checked outlet (the normal is normalised).
    pub fn new(
        point_m: [f64; 3],
        normal: [f64; 3],
        shape: OutletShape,
    ) -> Result<Self, CouplingError> {
        let l = norm(normal);
        if !(l.is_finite() && l > 0.0) {
            return Err(CouplingError::OutOfRange {
                name: "outlet.normal",
                value: l,
                allowed: "a non-zero finite vector",
            });
        }
        if let OutletShape::Orifice {
            diameter_m,
            centre_m,
        } = shape
        {
            positive("outlet.diameter_m", diameter_m)?;
            let off = dot(sub(centre_m, point_m), normal) / l;
            if off.abs() > 1e-9_f64.max(1e-6 * diameter_m) {
                return Err(CouplingError::OutOfRange {
                    name: "outlet.centre_m (distance from the cap plane, m)",
                    value: off,
                    allowed: "0 (the centre lies on the cap plane)",
                });
            }
        }
        Ok(Outlet {
            point_m,
            normal: normal.map(|v| v / l),
            shape,
        })
    }

    /// Signed distance of `x_m` beyond the cap plane [m] (positive outside
    /// the ventricle).
    pub fn distance_beyond_m(&self, x_m: [f64; 3]) -> f64 {
        dot(sub(x_m, self.point_m), self.normal)
    }

    /// Whether the projection of `x_m` on the cap plane lies in the opening.
    pub fn in_opening(&self, x_m: [f64; 3]) -> bool {
        match self.shape {
            OutletShape::WholeCap => true,
            OutletShape::Orifice {
                centre_m,
                diameter_m,
            } => {
                let d = sub(x_m, centre_m);
                let along = dot(d, self.normal);
                let radial2 = dot(d, d) - along * along;
                radial2 <= 0.25 * diameter_m * diameter_m
            }
        }
    }

    /// A point has left through the outlet: beyond the plane, in the opening.
    pub fn has_left(&self, x_m: [f64; 3]) -> bool {
        self.distance_beyond_m(x_m) > 0.0 && self.in_opening(x_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn valve_opens_on_pressure_and_closes_on_reverse_flow() {
        let mut v = Valve::default();
        assert_eq!(v.update(9_000.0, 10_000.0, 0.0), ValveState::Closed);
        assert_eq!(v.update(10_001.0, 10_000.0, 0.0), ValveState::Open);
        // adverse pressure while the jet still ejects: stays open
        assert_eq!(v.update(9_900.0, 10_000.0, 1e-5), ValveState::Open);
        assert_eq!(v.update(9_900.0, 10_000.0, -1e-9), ValveState::Closed);
        assert_eq!(v.openings, 1);
    }

    #[test]
    fn lumped_valves_pass_no_backflow() {
        let r = 1e6;
        assert_eq!(ideal_valve_flow(1.0, 2.0, r), 0.0);
        assert!((ideal_valve_flow(3.0, 2.0, r) - 1e-6).abs() < 1e-18);
        let w = 10.0;
        let worst = (0..10_000)
            .map(|k| smooth_valve_flow(0.0, 0.01 * k as f64, r, w))
            .fold(0.0f64, f64::min);
        assert!(worst < 0.0 && worst > -0.3 * w / r, "{worst}");
    }

    #[test]
    fn orifice_outlet_geometry() {
        let o = Outlet::new(
            [0.0, 0.0, 0.01],
            [0.0, 0.0, 2.0],
            OutletShape::Orifice {
                centre_m: [0.005, 0.0, 0.01],
                diameter_m: 0.02,
            },
        )
        .unwrap();
        assert!(o.has_left([0.01, 0.0, 0.011]));
        assert!(!o.has_left([0.01, 0.0, 0.009]));
        assert!(!o.has_left([0.016, 0.0, 0.011]));
        assert!(
            Outlet::new(
                [0.0; 3],
                [0.0, 0.0, 1.0],
                OutletShape::Orifice {
                    centre_m: [0.0, 0.0, 0.001],
                    diameter_m: 0.01
                }
            )
            .is_err()
        );
        assert!(Outlet::new([0.0; 3], [0.0; 3], OutletShape::WholeCap).is_err());
    }
}
