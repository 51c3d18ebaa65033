//! Derived quantities that `systole check` prints, and refusals of cases
//! that are unstable or inaccurate by construction.

use crate::case::Case;

/// One derived quantity, keyed by name and unit.
#[derive(Debug, Clone)]
pub struct Derived {
    pub key: String,
    pub value: f64,
    pub note: String,
}

fn d(key: &str, value: f64, note: &str) -> Derived {
    Derived {
        key: key.to_string(),
        value,
        note: note.to_string(),
    }
}

/// Lattice quantities of the `[fluid]` section, in the standard D3Q19
/// scaling: nu_lb = nu dt / dx^2, tau = 3 nu_lb + 1/2, u_lb = U dt / dx,
/// Ma = u_lb / c_s with c_s = 1/sqrt(3), and the lattice's effective bulk
/// modulus K = rho c_s^2 (dx/dt)^2.
pub fn derived_quantities(case: &Case) -> Vec<Derived> {
    let mut out = Vec::new();
    if let Some(f) = &case.file.fluid {
        let dx = f.dx_mm * 1e-3;
        let dt = f.dt_s;
        let nu = f.viscosity_pa_s / f.density_kg_m3;
        let nu_lb = nu * dt / (dx * dx);
        let tau = 3.0 * nu_lb + 0.5;
        let u_lb = f.velocity_scale_m_s * dt / dx;
        let mach = u_lb * 3f64.sqrt();
        let bulk = f.density_kg_m3 * (dx / dt).powi(2) / 3.0;
        out.push(d("lattice_viscosity", nu_lb, "nu dt/dx^2"));
        out.push(d("lattice_tau", tau, "3 nu_lb + 1/2"));
        out.push(d("lattice_tau_minus_half", tau - 0.5, ""));
        out.push(d("lattice_velocity", u_lb, "U dt/dx"));
        out.push(d("mach_number", mach, "u_lb / c_s"));
        out.push(d(
            "cell_reynolds_number",
            f.velocity_scale_m_s * dx / nu,
            "U dx / nu",
        ));
        out.push(d("lattice_bulk_modulus_pa", bulk, "rho c_s^2 (dx/dt)^2"));
        out.push(d(
            "lattice_bulk_modulus_mmhg",
            bulk / crate::units::MMHG_PA,
            "",
        ));
        if let Some(c) = f.cells {
            let cells = (c[0] * c[1] * c[2]) as f64;
            let bytes = match f.precision {
                crate::case::Precision::F32 => 4.0,
                crate::case::Precision::F64 => 8.0,
            };
            out.push(d("fluid_cells", cells, ""));
            out.push(d(
                "fluid_memory_estimate_mib",
                cells * (19.0 * bytes + 1.0 + 3.0 * bytes) / (1024.0 * 1024.0),
                "19 populations + flag + force field",
            ));
        }
    }
    out
}

/// Reasons a case is refused although each value is in range.
pub fn refusals(case: &Case) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(f) = &case.file.fluid {
        let u_lb = f.velocity_scale_m_s * f.dt_s / (f.dx_mm * 1e-3);
        let mach = u_lb * 3f64.sqrt();
        if mach > 0.1 {
            out.push(format!(
                "fluid: Mach number {mach:.3} at fluid.velocity_scale_m_s = {} exceeds 0.1: compressibility errors grow as Ma^2. Fix: reduce fluid.dt_s below {:.3e} s",
                f.velocity_scale_m_s,
                f.dt_s * 0.1 / mach
            ));
        }
    }
    out
}
