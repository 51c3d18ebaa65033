//! Typed errors of the `fe` crate.
//!
//! Every error carries the place of the failure: the parameter name, value
//! and allowed range for bad input; the element id, its centroid and the load
//! step for a failed solve.

use thiserror::Error;

/// Why one Newton attempt (one load increment) failed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StepFailure {
    /// An element's volume ratio J = det F fell to zero or below at a
    /// quadrature point (or its mean dilatation did).
    #[error(
        "element {element} inverted (J = {jacobian:.3e}) at centroid ({x:.4e}, {y:.4e}, {z:.4e}) m"
    )]
    InvertedElement {
        element: usize,
        jacobian: f64,
        x: f64,
        y: f64,
        z: f64,
    },
    /// The residual stayed above tolerance after the allowed iterations.
    #[error(
        "Newton did not converge in {iterations} iterations (residual {residual:.3e} N, tolerance {tolerance:.3e} N; largest at node {node}, ({x:.4e}, {y:.4e}, {z:.4e}) m)"
    )]
    NotConverged {
        iterations: usize,
        residual: f64,
        tolerance: f64,
        /// Node with the largest residual component and its current position [m].
        node: usize,
        x: f64,
        y: f64,
        z: f64,
    },
    /// Every Newton solve of the self-contact's active-set loop ended with
    /// new node-facet pairs in contact (see [`crate::contact`]).
    #[error(
        "self-contact did not settle after {rounds} rounds: {new_pairs} new node-facet pairs in contact, e.g. node {node} at ({x:.4e}, {y:.4e}, {z:.4e}) m"
    )]
    ContactNotSettled {
        rounds: usize,
        new_pairs: usize,
        node: usize,
        x: f64,
        y: f64,
        z: f64,
    },
    /// A NaN or infinite value appeared in the residual.
    #[error("non-finite residual at degree of freedom {dof} (node {node})")]
    NonFinite { dof: usize, node: usize },
    /// The sparse factorization failed (singular or indefinite tangent).
    #[error("sparse factorization failed: {reason}")]
    Factorization { reason: String },
    /// Viscous stabilization carried the solve past the load factor where
    /// plain Newton stopped, but no static equilibrium was found at the full
    /// load afterwards: there may be none (a load beyond a limit point).
    #[error(
        "no static equilibrium found with stabilization: plain Newton stopped at load factor {stalled_at:.4} ({first_cause}); the stabilized solve reached load factor {reached:.4} with {relaxation_steps} relaxation steps at full load, last residual {residual:.3e} N (tolerance {tolerance:.3e} N)"
    )]
    NoEquilibriumAfterStabilization {
        stalled_at: f64,
        first_cause: Box<StepFailure>,
        reached: f64,
        relaxation_steps: usize,
        residual: f64,
        tolerance: f64,
    },
}

/// Errors of mesh generation, model set-up and solution.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FeError {
    /// A configuration value outside its allowed range.
    #[error("invalid parameter `{name}` = {value}: must be {allowed}")]
    InvalidParameter {
        name: &'static str,
        value: f64,
        allowed: &'static str,
    },
    /// A node set, surface set or element set that the mesh does not have.
    #[error("unknown {kind} set `{name}`")]
    UnknownSet { kind: &'static str, name: String },
    /// The undeformed mesh has an element with non-positive reference volume.
    #[error(
        "element {element} has non-positive reference Jacobian {jacobian:.3e} at ({x:.4e}, {y:.4e}, {z:.4e}) m"
    )]
    BadReferenceElement {
        element: usize,
        jacobian: f64,
        x: f64,
        y: f64,
        z: f64,
    },
    /// The static solve failed after all cut-backs.
    #[error(
        "static solve failed in load step {load_step} at load factor {load_factor:.4} (increment {increment:.3e}, cut-backs exhausted): {cause}"
    )]
    StaticSolveFailed {
        load_step: usize,
        load_factor: f64,
        increment: f64,
        cause: StepFailure,
    },
    /// The explicit integration became unstable or inverted an element.
    #[error("explicit dynamics failed at step {step} (t = {time:.4e} s): {cause}")]
    ExplicitFailed {
        step: usize,
        time: f64,
        cause: StepFailure,
    },
    /// A quasi-static explicit run ([`crate::quasi_static`]) failed during
    /// its ramp or hold, at activation `activation` (load factor).
    #[error(
        "quasi-static run failed at activation {activation:.4}: {cause}; likely cause: {likely}"
    )]
    QuasiStaticFailed {
        activation: f64,
        cause: Box<FeError>,
        likely: &'static str,
    },
    /// A solver reused with a model whose mesh or constraints differ.
    #[error("solver reused with an incompatible model: {reason}")]
    IncompatibleModel { reason: String },
    /// An input array of the wrong length.
    #[error("`{name}` has length {got}, expected {expected}")]
    WrongLength {
        name: &'static str,
        got: usize,
        expected: usize,
    },
}

/// Checks that `value` is finite and inside `(lo, hi)` (open) or `[lo, hi]`
/// (closed ends where `closed` is set); returns an [`FeError::InvalidParameter`]
/// otherwise.
pub(crate) fn check_range(
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    lo_closed: bool,
    hi_closed: bool,
    allowed: &'static str,
) -> Result<f64, FeError> {
    let ok_lo = if lo_closed { value >= lo } else { value > lo };
    let ok_hi = if hi_closed { value <= hi } else { value < hi };
    if value.is_finite() && ok_lo && ok_hi {
        Ok(value)
    } else {
        Err(FeError::InvalidParameter {
            name,
            value,
            allowed,
        })
    }
}

/// Checks a Poisson ratio: finite and in $(-1, 1/2)$ (the isotropic
/// stability range; 1/2 is the incompressible limit, not allowed).
pub(crate) fn check_poisson_ratio(name: &'static str, value: f64) -> Result<f64, FeError> {
    check_range(name, value, -1.0, 0.5, false, false, "in (-1, 0.5)")
}

/// Checks that `value` is finite (any sign).
pub(crate) fn check_finite(name: &'static str, value: f64) -> Result<f64, FeError> {
    check_range(
        name,
        value,
        f64::NEG_INFINITY,
        f64::INFINITY,
        false,
        false,
        "finite",
    )
}

/// Checks that `value` is finite and > 0.
pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<f64, FeError> {
    check_range(
        name,
        value,
        0.0,
        f64::INFINITY,
        false,
        false,
        "finite and > 0",
    )
}
