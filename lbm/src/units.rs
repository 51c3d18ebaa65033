//! Physical inputs to lattice values, and the checks that refuse a case
//! that is unstable or inaccurate by construction.
//!
//! Lattice units: $\Delta x = \Delta t = 1$, rest density 1, $c_s = 1/\sqrt3$.
//! From the grid spacing $\Delta x$ [m], the time step $\Delta t$ [s], the
//! density $\rho$ [kg/m³] and the dynamic viscosity $\mu$ [Pa s]:
//!
//! - $\nu_{lat} = (\mu/\rho)\,\Delta t/\Delta x^2$, $\tau = 3\nu_{lat} + 1/2$;
//! - velocity $u_{lat} = u\,\Delta t/\Delta x$, Mach number $\mathrm{Ma} = \sqrt3\,u_{lat}$;
//! - pressure and stress $p = \rho\,(\Delta x/\Delta t)^2\,p_{lat}$, with
//!   $p_{lat} - p_{ref} = c_s^2(\rho_{lat} - 1)$;
//! - body-force density $f = \rho\,\Delta x/\Delta t^2\, F_{lat}$ [N/m³].

use crate::collision::Operator;
use crate::error::InputError;

/// How the time step is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeStep {
    /// $\Delta t$ in seconds.
    Seconds(f64),
    /// A target lattice speed $u_{lat}$ at the case's velocity scale:
    /// $\Delta t = u_{lat}\,\Delta x / U$.
    LatticeSpeed(f64),
}

/// Physical description of the fluid and its discretization (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhysicalFluid {
    /// Grid spacing [m].
    pub dx_m: f64,
    pub time_step: TimeStep,
    /// Density [kg/m³].
    pub density_kg_m3: f64,
    /// Dynamic viscosity [Pa s].
    pub viscosity_pa_s: f64,
    /// Characteristic (peak) velocity of the case [m/s], for the Mach check
    /// and for [`TimeStep::LatticeSpeed`].
    pub velocity_scale_m_s: f64,
}

/// Conversion factors between SI and lattice units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeUnits {
    pub dx_m: f64,
    pub dt_s: f64,
    pub density_kg_m3: f64,
    /// Kinematic viscosity [m²/s].
    pub kinematic_viscosity_m2_s: f64,
    /// $\nu$ in lattice units.
    pub nu_lattice: f64,
    /// Velocity scale in lattice units.
    pub velocity_scale_lattice: f64,
}

fn positive(name: &'static str, v: f64) -> Result<f64, InputError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(InputError::OutOfRange {
            name,
            value: v,
            allowed: "a finite value > 0".into(),
        })
    }
}

impl LatticeUnits {
    pub fn new(p: &PhysicalFluid) -> Result<Self, InputError> {
        let dx = positive("dx_m", p.dx_m)?;
        let rho = positive("density_kg_m3", p.density_kg_m3)?;
        let mu = positive("viscosity_pa_s", p.viscosity_pa_s)?;
        let u = p.velocity_scale_m_s;
        if !(u.is_finite() && u >= 0.0) {
            return Err(InputError::OutOfRange {
                name: "velocity_scale_m_s",
                value: u,
                allowed: "a finite value >= 0".into(),
            });
        }
        let dt = match p.time_step {
            TimeStep::Seconds(dt) => positive("dt_s", dt)?,
            TimeStep::LatticeSpeed(ul) => {
                let ul = positive("lattice_speed", ul)?;
                if u <= 0.0 {
                    return Err(InputError::OutOfRange {
                        name: "velocity_scale_m_s",
                        value: u,
                        allowed: "> 0 when the time step is set by a lattice speed".into(),
                    });
                }
                ul * dx / u
            }
        };
        let nu = mu / rho;
        Ok(LatticeUnits {
            dx_m: dx,
            dt_s: dt,
            density_kg_m3: rho,
            kinematic_viscosity_m2_s: nu,
            nu_lattice: nu * dt / (dx * dx),
            velocity_scale_lattice: u * dt / dx,
        })
    }

    /// Lattice-unit description (for problems set up directly in lattice
    /// units): $\Delta x = \Delta t = 1$ m, s and $\rho = 1$ kg/m³.
    pub fn lattice(nu_lattice: f64, velocity_scale_lattice: f64) -> Self {
        LatticeUnits {
            dx_m: 1.0,
            dt_s: 1.0,
            density_kg_m3: 1.0,
            kinematic_viscosity_m2_s: nu_lattice,
            nu_lattice,
            velocity_scale_lattice,
        }
    }

    /// Relaxation time $\tau = 3\nu_{lat} + 1/2$.
    pub fn tau(&self) -> f64 {
        3.0 * self.nu_lattice + 0.5
    }
    pub fn mach(&self) -> f64 {
        self.velocity_scale_lattice * 3f64.sqrt()
    }
    /// [m/s] per lattice velocity.
    pub fn velocity_m_s(&self) -> f64 {
        self.dx_m / self.dt_s
    }
    /// [Pa] per lattice pressure or stress.
    pub fn pressure_pa(&self) -> f64 {
        self.density_kg_m3 * (self.dx_m / self.dt_s).powi(2)
    }
    /// [N/m³] per lattice force density.
    pub fn force_density_n_m3(&self) -> f64 {
        self.density_kg_m3 * self.dx_m / (self.dt_s * self.dt_s)
    }
    /// [N] per lattice force (momentum per step).
    pub fn force_n(&self) -> f64 {
        self.density_kg_m3 * self.dx_m.powi(4) / (self.dt_s * self.dt_s)
    }
    /// [m²/s] per lattice viscosity.
    pub fn viscosity_m2_s(&self) -> f64 {
        self.dx_m * self.dx_m / self.dt_s
    }
}

/// Bytes one cell needs (populations, flags, optional fields).
pub fn bytes_per_cell(storage_bytes: usize, les: bool, force_field: bool) -> usize {
    let mut b = 19 * storage_bytes + 2; // populations + kind + obstacle id
    if les {
        b += 6 * storage_bytes; // two velocity buffers
    }
    if force_field {
        b += 3 * 8;
    }
    b + 4 * storage_bytes // last-good snapshot (rho, u)
}

/// What `systole check` prints for a fluid case.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseCheck {
    pub tau: f64,
    pub nu_lattice: f64,
    pub mach: f64,
    pub cells: usize,
    pub memory_bytes: u64,
    pub operator: Operator,
}

impl std::fmt::Display for CaseCheck {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "operator        {}", self.operator.name())?;
        writeln!(
            f,
            "tau             {:.6} (tau - 1/2 = {:.3e})",
            self.tau,
            self.tau - 0.5
        )?;
        writeln!(f, "nu_lattice      {:.3e}", self.nu_lattice)?;
        writeln!(f, "Mach            {:.4}", self.mach)?;
        writeln!(f, "cells           {}", self.cells)?;
        write!(
            f,
            "memory          {:.3} GiB",
            self.memory_bytes as f64 / (1u64 << 30) as f64
        )
    }
}

/// Refuse a case that is unstable or inaccurate by construction: $\tau$
/// below the operator's limit, $\mathrm{Ma} > 0.1$, or a grid larger than
/// `available_bytes`. Each refusal names a fix.
pub fn check_case(
    units: &LatticeUnits,
    operator: Operator,
    dims: [usize; 3],
    storage_bytes: usize,
    les: bool,
    force_field: bool,
    available_bytes: u64,
) -> Result<CaseCheck, InputError> {
    let tau = units.tau();
    let limit = operator.min_tau_minus_half();
    if tau - 0.5 < limit {
        // dt scales nu_lattice linearly: dt_needed = dt * limit / (tau - 1/2)
        let dt_needed = units.dt_s * limit / (tau - 0.5).max(f64::MIN_POSITIVE);
        let fix = if operator == Operator::RecursiveRegularized {
            format!(
                "raise dt to at least {dt_needed:.3e} s or refine dx (nu_lattice = nu dt / dx^2)"
            )
        } else {
            format!(
                "use the recursive regularized operator (`rr`; in a case file collision = \"recursive_regularized\", limit tau - 1/2 >= {:.0e}), or raise dt to {dt_needed:.3e} s",
                Operator::RecursiveRegularized.min_tau_minus_half()
            )
        };
        return Err(InputError::TauBelowLimit {
            tau,
            excess: tau - 0.5,
            operator: operator.name(),
            limit,
            fix,
        });
    }
    let mach = units.mach();
    if mach > 0.1 {
        let dt_fix = units.dt_s * 0.1 / mach;
        return Err(InputError::MachTooHigh {
            mach,
            fix: format!("lower dt to at most {dt_fix:.3e} s"),
        });
    }
    let cells = dims[0].saturating_mul(dims[1]).saturating_mul(dims[2]);
    let memory_bytes =
        (cells as u64).saturating_mul(bytes_per_cell(storage_bytes, les, force_field) as u64);
    if memory_bytes > available_bytes {
        let factor = (memory_bytes as f64 / available_bytes as f64).cbrt();
        return Err(InputError::GridTooLarge {
            needed_gib: memory_bytes as f64 / (1u64 << 30) as f64,
            available_gib: available_bytes as f64 / (1u64 << 30) as f64,
            fix: format!(
                "coarsen dx to at least {:.3e} m, or store f32 populations",
                units.dx_m * factor * 1.01
            ),
        });
    }
    Ok(CaseCheck {
        tau,
        nu_lattice: units.nu_lattice,
        mach,
        cells,
        memory_bytes,
        operator,
    })
}

/// `MemAvailable` from /proc/meminfo, if readable.
pub fn available_memory_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seed_case() -> PhysicalFluid {
        PhysicalFluid {
            dx_m: 0.8e-3,
            time_step: TimeStep::Seconds(1e-5),
            density_kg_m3: 1050.0,
            viscosity_pa_s: 0.0035,
            velocity_scale_m_s: 2.0,
        }
    }

    #[test]
    fn seed_parameters_give_the_issue_figures() {
        let u = LatticeUnits::new(&seed_case()).unwrap();
        // nu = 3.333e-6 m2/s; nu_lat = nu dt / dx^2 = 5.208e-5; tau - 1/2 = 1.5625e-4
        assert!((u.nu_lattice - 0.0035 / 1050.0 * 1e-5 / 0.64e-6).abs() < 1e-18);
        assert!((u.tau() - 0.5 - 1.5625e-4).abs() < 1e-12);
        assert!((u.mach() - 0.025 * 3f64.sqrt()).abs() < 1e-12);
        let ok = check_case(
            &u,
            Operator::RecursiveRegularized,
            [100, 100, 100],
            8,
            true,
            true,
            1 << 34,
        )
        .unwrap();
        assert!(ok.memory_bytes > 100 * 100 * 100 * 152);
    }

    #[test]
    fn refuses_tau_below_the_operator_limit() {
        let u = LatticeUnits::new(&seed_case()).unwrap();
        let e = check_case(&u, Operator::Bgk, [10, 10, 10], 8, true, false, 1 << 34).unwrap_err();
        match e {
            InputError::TauBelowLimit { operator, fix, .. } => {
                assert_eq!(operator, "bgk");
                assert!(fix.contains("rr"), "{fix}");
            }
            other => panic!("wrong refusal {other:?}"),
        }
    }

    #[test]
    fn refuses_mach_above_a_tenth() {
        let mut p = seed_case();
        p.velocity_scale_m_s = 6.0; // u_lat = 0.075, Ma = 0.13
        let u = LatticeUnits::new(&p).unwrap();
        let e = check_case(
            &u,
            Operator::RecursiveRegularized,
            [10, 10, 10],
            8,
            true,
            false,
            1 << 34,
        )
        .unwrap_err();
        assert!(matches!(e, InputError::MachTooHigh { mach, .. } if mach > 0.1));
    }

    #[test]
    fn refuses_a_grid_too_big_for_memory() {
        let u = LatticeUnits::new(&seed_case()).unwrap();
        let e = check_case(
            &u,
            Operator::RecursiveRegularized,
            [2000, 2000, 2000],
            8,
            true,
            true,
            1 << 34,
        )
        .unwrap_err();
        match e {
            InputError::GridTooLarge {
                needed_gib, fix, ..
            } => {
                assert!(needed_gib > 16.0);
                assert!(fix.contains("dx"));
            }
            other => panic!("wrong refusal {other:?}"),
        }
    }

    #[test]
    fn refuses_non_physical_inputs() {
        let mut p = seed_case();
        p.viscosity_pa_s = -1.0;
        assert!(matches!(
            LatticeUnits::new(&p),
            Err(InputError::OutOfRange {
                name: "viscosity_pa_s",
                ..
            })
        ));
        p = seed_case();
        p.dx_m = f64::NAN;
        assert!(matches!(
            LatticeUnits::new(&p),
            Err(InputError::OutOfRange { name: "dx_m", .. })
        ));
        p = seed_case();
        p.time_step = TimeStep::LatticeSpeed(0.05);
        p.velocity_scale_m_s = 0.0;
        assert!(matches!(
            LatticeUnits::new(&p),
            Err(InputError::OutOfRange {
                name: "velocity_scale_m_s",
                ..
            })
        ));
    }
}
