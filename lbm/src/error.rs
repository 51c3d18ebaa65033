//! Typed errors of the fluid solver.

use thiserror::Error;

/// Bad input: the parameter, its value, the allowed range and, where one
/// exists, a fix.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum InputError {
    #[error(
        "arithmetic = \"{arithmetic}\" with {storage} storage: f32 arithmetic needs f32 storage (use arithmetic = \"f64\", or f32 storage)"
    )]
    ArithmeticNeedsF32Storage {
        arithmetic: &'static str,
        storage: &'static str,
    },
    #[error("{name} = {value}: allowed {allowed}")]
    OutOfRange {
        name: &'static str,
        value: f64,
        allowed: String,
    },
    #[error(
        "tau = {tau:.6} (tau - 1/2 = {excess:.3e}) is below the limit of operator {operator} (tau - 1/2 >= {limit:.1e}); {fix}"
    )]
    TauBelowLimit {
        tau: f64,
        excess: f64,
        operator: &'static str,
        limit: f64,
        fix: String,
    },
    #[error(
        "Mach number {mach:.3} at the velocity scale exceeds 0.1 (compressibility error ~ Ma^2); {fix}"
    )]
    MachTooHigh { mach: f64, fix: String },
    #[error(
        "grid needs {needed_gib:.2} GiB, more than the {available_gib:.2} GiB available; {fix}"
    )]
    GridTooLarge {
        needed_gib: f64,
        available_gib: f64,
        fix: String,
    },
    #[error("{what}")]
    Geometry { what: String },
}

/// A numerical failure found by the fault check.
#[derive(Debug, Clone, PartialEq, Error)]
#[error(
    "{reason} at step {step}, cell {cell} (i, j, k) = {ijk:?}, position {position_m:?} m: \
     tau = {tau:.6}, u = {velocity_lattice:?} (lattice), rho = {density_lattice:.6} (lattice)"
)]
pub struct Fault {
    pub reason: &'static str,
    pub step: u64,
    pub cell: usize,
    pub ijk: [usize; 3],
    pub position_m: [f64; 3],
    pub tau: f64,
    pub velocity_lattice: [f64; 3],
    pub density_lattice: f64,
}

/// Anything a solver call can fail with.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LbmError {
    #[error(transparent)]
    Input(#[from] InputError),
    #[error(transparent)]
    Fault(#[from] Box<Fault>),
}
