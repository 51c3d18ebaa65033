//! Schäfer and Turek 1996, benchmark 2D-1 (steady, Re 20), quasi-2D: one
//! periodic node in z.
//!
//! Channel $2.2 \times 0.41$ m, cylinder of diameter $D = 0.1$ m centred at
//! (0.2, 0.2), $\nu = 10^{-3}$ m²/s, $\rho = 1$ kg/m³, parabolic inflow with
//! $U_m = 0.3$ m/s (mean $\bar U = 0.2$), zero pressure at the outlet.
//! $c_D = 2F_x/(\rho\bar U^2 D)$, $c_L = 2F_y/(\rho\bar U^2 D)$ per unit depth,
//! with bounds $c_D \in [5.57, 5.59]$, $c_L \in [0.0104, 0.0110]$.
//! Walls and cylinder: half-way bounce-back (staircase cylinder), force by
//! momentum exchange; inflow by velocity NEE, outflow by pressure NEE.

use crate::boundary::Face;
use crate::collision::Operator;
use crate::error::LbmError;
use crate::fluid::{Fluid, FluidConfig};
use crate::geometry::Shape;
use crate::units::{LatticeUnits, PhysicalFluid, TimeStep};

pub const DRAG_BOUNDS: (f64, f64) = (5.57, 5.59);
pub const LIFT_BOUNDS: (f64, f64) = (0.0104, 0.0110);

#[derive(Debug, Clone)]
pub struct Coefficients {
    pub nodes_per_diameter: usize,
    pub drag: f64,
    pub lift: f64,
    pub steps: u64,
}

/// Run 2D-1 with `nodes_per_diameter` and peak inflow `u_lattice`.
pub fn benchmark_2d1(
    nodes_per_diameter: usize,
    u_lattice: f64,
    operator: Operator,
) -> Result<Coefficients, LbmError> {
    let d = 0.1;
    let dx = d / nodes_per_diameter as f64;
    let (h, length) = (0.41, 2.2);
    let um = 0.3;
    let units = LatticeUnits::new(&PhysicalFluid {
        dx_m: dx,
        time_step: TimeStep::LatticeSpeed(u_lattice),
        density_kg_m3: 1.0,
        viscosity_pa_s: 1e-3,
        velocity_scale_m_s: um,
    })?;
    let gap = (h / dx).round() as usize;
    let nx = (length / dx).round() as usize + 1;
    let mut cfg = FluidConfig::lattice([nx, gap + 2, 1], units.nu_lattice, operator);
    cfg.units = units;
    cfg.periodic = [false, false, true];
    cfg.origin_m = [0.0, -0.5 * dx, 0.0];
    cfg.fault_check_interval = 1000;
    let mut f = Fluid::<f64>::new(&cfg)?;
    f.close_non_periodic_faces();
    let cyl = f.add_obstacle(
        &Shape::Cylinder {
            point: [0.2, 0.2, 0.0],
            axis: [0.0, 0.0, 1.0],
            radius: 0.5 * d,
            half_length: None,
        },
        [0.0; 3],
    )?;
    let inlet = f.add_velocity_boundary(Face::XMin, |p| {
        [4.0 * um * p[1] * (h - p[1]) / (h * h), 0.0, 0.0]
    })?;
    f.add_pressure_boundary(Face::XMax, 0.0)?;
    f.initialise(|_| (1.0, [0.0; 3]));
    let mean = 2.0 * um / 3.0;
    let coeffs = |f: &Fluid<f64>| {
        let force = f.obstacle_force_n(cyl);
        let per_depth = 1.0 / dx;
        let k = 2.0 / (mean * mean * d) * per_depth;
        (force[0] * k, force[1] * k)
    };
    // smooth start over 2 D/U_mean, then run until the drag settles
    let t_ref = d / mean / f.units().dt_s;
    let ramp = (2.0 * t_ref) as u64;
    for s in 0..ramp {
        let x = s as f64 / ramp as f64;
        f.set_open_boundary_scale(inlet, 0.5 - 0.5 * (std::f64::consts::PI * x).cos())?;
        f.step()?;
    }
    f.set_open_boundary_scale(inlet, 1.0)?;
    let chunk = (t_ref as u64).next_multiple_of(2);
    let mut last = coeffs(&f);
    let max_steps = (200.0 * t_ref) as u64;
    loop {
        f.run(chunk)?;
        let now = coeffs(&f);
        let settled = (now.0 - last.0).abs() < 1e-4 * now.0.abs() && (now.1 - last.1).abs() < 1e-5;
        last = now;
        if settled || f.time_step() > max_steps {
            break;
        }
    }
    Ok(Coefficients {
        nodes_per_diameter,
        drag: last.0,
        lift: last.1,
        steps: f.time_step(),
    })
}
