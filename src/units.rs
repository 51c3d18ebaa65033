//! Clinical units for reports. Code is SI throughout.

/// 1 mmHg in Pa (conventional millimetre of mercury).
pub const MMHG_PA: f64 = 133.322_387_415;
/// 1 mL in m^3.
pub const ML_M3: f64 = 1e-6;
