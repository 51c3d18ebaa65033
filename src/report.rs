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

/// Lattice quantities of the `[fluid]` section, from `lbm`'s unit
/// conversion: nu_lb = nu dt / dx^2, tau = 3 nu_lb + 1/2, u_lb = U dt / dx,
/// Ma = sqrt(3) u_lb, and the lattice's effective bulk modulus
/// K = rho c_s^2 (dx/dt)^2, which sets how stiff the "incompressible" fluid
/// is in the isovolumetric phase.
pub fn derived_quantities(case: &Case) -> Vec<Derived> {
    let mut out = Vec::new();
    let Some(f) = &case.file.fluid else {
        return out;
    };
    let Ok(u) = crate::run::fluid::lattice_units(f) else {
        return out;
    };
    let bulk = u.pressure_pa() / 3.0;
    out.push(d("lattice_viscosity", u.nu_lattice, "nu dt/dx^2"));
    out.push(d("lattice_tau", u.tau(), "3 nu_lb + 1/2"));
    out.push(d("lattice_tau_minus_half", u.tau() - 0.5, ""));
    out.push(d(
        "collision_min_tau_minus_half",
        crate::run::fluid::operator(f.collision).min_tau_minus_half(),
        "stability limit of the chosen collision operator",
    ));
    out.push(d("lattice_velocity", u.velocity_scale_lattice, "U dt/dx"));
    out.push(d("mach_number", u.mach(), "sqrt(3) u_lb"));
    out.push(d(
        "cell_reynolds_number",
        f.velocity_scale_m_s * u.dx_m / u.kinematic_viscosity_m2_s,
        "U dx / nu",
    ));
    out.push(d("lattice_bulk_modulus_pa", bulk, "rho c_s^2 (dx/dt)^2"));
    out.push(d(
        "lattice_bulk_modulus_mmhg",
        bulk / crate::units::MMHG_PA,
        "",
    ));
    if case.file.case.physics == crate::case::Physics::Fsi {
        // the lattice alone, before any leakage through the immersed wall:
        // the isovolumetric phase must stay under 1 %
        out.push(d(
            "isovolumetric_volume_change_to_80mmhg_pct",
            100.0 * 80.0 * crate::units::MMHG_PA / bulk,
            "80 mmHg / K: the volume the lattice compresses before the valve opens",
        ));
        if let Some(c) = &case.file.coupling {
            out.push(d(
                "marker_retraction_mm",
                crate::run::fsi::marker_retraction_cells(c) * u.dx_m * 1e3,
                "markers inside the endocardium by the kernel's wall offset (coupling.marker_retraction_cells x dx)",
            ));
        }
    }
    if let Ok(Some(c)) = crate::run::fluid::check(f) {
        out.push(d("fluid_cells", c.cells as f64, ""));
        out.push(d(
            "fluid_memory_mib",
            c.memory_bytes as f64 / (1024.0 * 1024.0),
            "populations, flags, LES buffers, last good state",
        ));
    }
    out
}

/// Reasons a case is refused although each value is in range: the lattice
/// refusals of `lbm::units::check_case` (tau below the collision
/// operator's limit, Mach above 0.1, a grid larger than the free memory),
/// each with its fix.
pub fn refusals(case: &Case) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(f) = &case.file.fluid {
        // An fsi box is sized later, around the solid: check tau and Mach on
        // a single cell, memory once the box is known.
        let mut probe = f.clone();
        if probe.cells.is_none() {
            probe.cells = Some([1, 1, 1]);
        }
        if let Err(e) = crate::run::fluid::check(&probe) {
            out.push(format!("fluid: {e}"));
        }
    }
    out
}
