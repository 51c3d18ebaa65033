//! Clinical units and their SI values.

/// 1 mmHg in Pa.
pub const PA_PER_MMHG: f64 = 133.322_387_415;
/// 1 mL in m³.
pub const M3_PER_ML: f64 = 1e-6;
/// 1 mmHg s/mL in Pa s/m³ (a haemodynamic resistance).
pub const PA_S_M3_PER_MMHG_S_ML: f64 = PA_PER_MMHG / M3_PER_ML;
/// 1 mL/mmHg in m³/Pa (a compliance).
pub const M3_PA_PER_ML_MMHG: f64 = M3_PER_ML / PA_PER_MMHG;

pub fn mmhg(p_pa: f64) -> f64 {
    p_pa / PA_PER_MMHG
}
pub fn ml(v_m3: f64) -> f64 {
    v_m3 / M3_PER_ML
}
