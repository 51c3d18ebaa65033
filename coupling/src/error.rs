//! Typed errors of the coupling crate.

use thiserror::Error;

/// Bad input or a failure of the coupling, with the parameter or the place.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CouplingError {
    /// A parameter outside its allowed range.
    #[error("{name} = {value}: allowed {allowed}")]
    OutOfRange {
        name: &'static str,
        value: f64,
        allowed: &'static str,
    },
    /// Two buffers that must agree in length do not.
    #[error("{name} has length {found}, expected {expected}")]
    Length {
        name: &'static str,
        found: usize,
        expected: usize,
    },
    /// A Lagrangian marker whose kernel support leaves a non-periodic grid.
    #[error(
        "marker {marker} at {position_m:?} m: its delta-kernel support leaves the grid along axis {axis} (not periodic)"
    )]
    MarkerOutsideGrid {
        marker: usize,
        position_m: [f64; 3],
        axis: usize,
    },
    /// A non-finite value where a number was required.
    #[error("{name} is not finite at index {index}: {value}")]
    NotFinite {
        name: &'static str,
        index: usize,
        value: f64,
    },
    /// A malformed surface mesh.
    #[error("surface mesh: {what}")]
    Mesh { what: String },
    /// A malformed waveform table (CSV).
    #[error("aortic waveform line {line}: {what}")]
    Waveform { line: usize, what: String },
    /// A solver stopped (an LBM fault, an inverted element, bad input).
    #[error("{which}: {what}")]
    Solver { which: &'static str, what: String },
    /// The endocardium moved through the basal cap, where the outlet is.
    #[error(
        "step {step} (t = {time_s:.5} s): the wall crossed the outlet plane: surface node {node} at \
         {position_m:?} m is {distance_m:.3e} m beyond the cap (likely cause: an actuator layout \
         or support that lifts the wall above the base; fix the support or the cap height)"
    )]
    WallCrossedOutlet {
        step: u64,
        time_s: f64,
        node: usize,
        position_m: [f64; 3],
        distance_m: f64,
    },
    /// The wall came so close to a face of the fluid grid that its kernel
    /// would reach the boundary nodes.
    #[error(
        "step {step} (t = {time_s:.5} s): the wall reached the edge of the fluid grid: surface node \
         {node} at {position_m:?} m is {clearance_m:.3e} m from the {face} face, and the delta \
         kernel needs {needed_m:.3e} m (cause: the wall moved further than the room the layout \
         leaves: coupling::systole::layout::APEX_ROOM below the apex, RADIAL_ROOM around the wall, \
         plus fluid.margin_cells; the wall moved {moved_m:.3e} m from its start)"
    )]
    WallNearGridEdge {
        step: u64,
        time_s: f64,
        node: usize,
        position_m: [f64; 3],
        face: &'static str,
        clearance_m: f64,
        needed_m: f64,
        moved_m: f64,
    },
    /// The interface fixed-point iteration did not converge.
    #[error(
        "coupling iteration did not converge in {iterations} iterations at step {step}: residual {residual:.3e} > tolerance {tolerance:.3e}"
    )]
    NotConverged {
        step: u64,
        iterations: usize,
        residual: f64,
        tolerance: f64,
    },
}

/// Check that a finite positive parameter is so.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, CouplingError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(CouplingError::OutOfRange {
            name,
            value,
            allowed: "finite and > 0",
        })
    }
}

/// The interval $t_1 - t_0$ [s] from the last sample to this one, which
/// must be finite and positive (times must increase).
pub(crate) fn sample_interval(
    name: &'static str,
    t0_s: f64,
    t1_s: f64,
) -> Result<f64, CouplingError> {
    let dt = t1_s - t0_s;
    if dt > 0.0 && dt.is_finite() {
        Ok(dt)
    } else {
        Err(CouplingError::OutOfRange {
            name,
            value: dt,
            allowed: "> 0 (times must increase)",
        })
    }
}

/// Check a buffer length.
pub(crate) fn length(
    name: &'static str,
    found: usize,
    expected: usize,
) -> Result<(), CouplingError> {
    if found == expected {
        Ok(())
    } else {
        Err(CouplingError::Length {
            name,
            found,
            expected,
        })
    }
}

/// A failure of the fluid solver, as a coupling error.
pub(crate) fn fluid_error(e: impl std::fmt::Display) -> CouplingError {
    CouplingError::Solver {
        which: "fluid",
        what: e.to_string(),
    }
}

/// A failure of the structural solver, as a coupling error.
pub(crate) fn structure_error(e: impl std::fmt::Display) -> CouplingError {
    CouplingError::Solver {
        which: "structure",
        what: e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sample_interval_must_be_finite_and_positive() {
        assert_eq!(sample_interval("t", 1.0, 1.5).unwrap(), 0.5);
        for t1 in [1.0, 0.5, f64::NAN, f64::INFINITY] {
            let e = sample_interval("wss sample time step (s)", 1.0, t1).unwrap_err();
            let msg = e.to_string();
            assert!(
                msg.contains("wss sample time step") && msg.contains("increase"),
                "{msg}"
            );
        }
    }
}
