//! Schäfer and Turek 1996, benchmark 2D-1 (steady, Re 20), quasi-2D: one
//! periodic node in z.
//!
//! Channel $2.2 \times 0.41$ m, cylinder of diameter $D = 0.1$ m centred at
//! (0.2, 0.2), $\nu = 10^{-3}$ m²/s, $\rho = 1$ kg/m³, parabolic inflow with
//! $U_m = 0.3$ m/s (mean $\bar U = 0.2$), zero pressure at the outlet.
//! $c_D = 2F_x/(\rho\bar U^2 D)$, $c_L = 2F_y/(\rho\bar U^2 D)$ per unit depth,
//! with bounds $c_D \in [5.57, 5.59]$, $c_L \in [0.0104, 0.0110]$.
//!
//! - Channel walls: half-way bounce-back (they lie half-way between nodes,
//!   $0.41/\Delta x$ must be a whole number: `nodes_per_diameter` a multiple of 10).
//! - Cylinder: interpolated bounce-back at the exact wall distance
//!   ([`crate::boundary::interpolated`]), force by its momentum exchange.
//! - Inflow by velocity NEE, outflow by pressure NEE.
//!
//! **Start and steady state.** Started from rest, the inflow must
//! accelerate the whole channel at once, which launches a plane pressure
//! wave of amplitude $\rho c_s \bar U$, about $1/\mathrm{Ma}$ times the dynamic pressure
//! on the cylinder. Between the velocity inlet (a closed end for sound) and
//! the pressure outlet (an open end) it rings as a quarter-wave resonator,
//! period $T_a = 4L/c_s$ ($L$ the channel length in nodes), and viscosity damps
//! it only over $\sim L^2/\nu$ steps: the instantaneous drag never settles. So
//! the flow starts from the inflow profile everywhere (the cylinder only
//! redistributes the flux), and the coefficients are averaged over windows
//! of $T_a$ steps, which removes the resonator's modes (periods $T_a/(2k+1)$).
//! The run is steady when two successive window means of $c_D$ differ by less
//! than [`DRAG_SETTLED`] (relative) and of $c_L$ by less than [`LIFT_SETTLED`]
//! (absolute).
//!
//! **Compressibility.** The lattice Boltzmann steady state carries an error
//! of order $\mathrm{Ma}^2$: the density varies with the pressure, $\delta\rho = \delta p / c_s^2$,
//! and at a fixed grid $\tau - \tfrac12 \propto u$, so the viscosity-dependent wall
//! error of bounce-back scales the same way. At 20 nodes per diameter
//! $c_D$ rises by about $20\,u^2$ ($u$ the lattice peak inflow), 0.9 % at $u = 0.05$.
//! [`benchmark_2d1_extrapolated`] runs $u$ and $u/2$ and removes the
//! $u^2$ term (Richardson): $c(0) = (4\,c(u/2) - c(u))/3$.

use crate::boundary::Face;
use crate::collision::Operator;
use crate::error::{InputError, LbmError};
use crate::fluid::{Fluid, FluidConfig};
use crate::geometry::Shape;
use crate::lattice::CS2;
use crate::units::{LatticeUnits, PhysicalFluid, TimeStep};

pub const DRAG_BOUNDS: (f64, f64) = (5.57, 5.59);
pub const LIFT_BOUNDS: (f64, f64) = (0.0104, 0.0110);
/// The benchmark's reference values (Schäfer and Turek 1996, table 4).
pub const DRAG_REFERENCE: f64 = 5.5795;
pub const LIFT_REFERENCE: f64 = 0.0106;
/// Steady: relative change of the window mean of $c_D$ between windows.
pub const DRAG_SETTLED: f64 = 1e-5;
/// Steady: absolute change of the window mean of $c_L$ between windows.
pub const LIFT_SETTLED: f64 = 1e-6;
/// Give up after this many convective times $D/\bar U$.
pub const MAX_CONVECTIVE_TIMES: f64 = 400.0;

#[derive(Debug, Clone)]
pub struct Coefficients {
    pub nodes_per_diameter: usize,
    /// Mean over the last window of $T_a$ steps.
    pub drag: f64,
    pub lift: f64,
    pub steps: u64,
    /// Whether the steady-state criterion was met before the step cap.
    pub settled: bool,
    /// Relaxation time $\tau = 3\nu + 1/2$ (lattice); NaN for an extrapolation.
    pub tau: f64,
    /// Nodes of the grid.
    pub cells: usize,
}

/// The 2D-1 set-up: the fluid, the cylinder's obstacle id, and the factor
/// from the cylinder's force [N] to the coefficients.
pub fn setup_2d1(
    nodes_per_diameter: usize,
    u_lattice: f64,
    operator: Operator,
) -> Result<(Fluid<f64>, usize, f64), LbmError> {
    if nodes_per_diameter < 10 || !nodes_per_diameter.is_multiple_of(10) {
        return Err(InputError::OutOfRange {
            name: "nodes_per_diameter",
            value: nodes_per_diameter as f64,
            allowed: "a multiple of 10, >= 10 (the walls 0.41 m apart lie half-way between nodes)"
                .into(),
        }
        .into());
    }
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
    let cyl = f.add_curved_obstacle(
        &Shape::Cylinder {
            point: [0.2, 0.2, 0.0],
            axis: [0.0, 0.0, 1.0],
            radius: 0.5 * d,
            half_length: None,
        },
        [0.0; 3],
    )?;
    let inflow = move |p: [f64; 3]| [4.0 * um * p[1] * (h - p[1]) / (h * h), 0.0, 0.0];
    f.add_velocity_boundary(Face::XMin, inflow)?;
    f.add_pressure_boundary(Face::XMax, 0.0)?;
    f.initialise(|p| (1.0, inflow(p)));
    let mean = 2.0 * um / 3.0;
    // per unit depth: one node of depth dx
    let to_coefficient = 2.0 / (mean * mean * d) / dx;
    Ok((f, cyl, to_coefficient))
}

/// [`benchmark_2d1`] at peak inflows `u_lattice` and `u_lattice / 2`, and
/// the coefficients extrapolated to $u \to 0$ (module doc). Returns
/// (extrapolated, run at u, run at u/2); `steps` of the first is the sum.
pub fn benchmark_2d1_extrapolated(
    nodes_per_diameter: usize,
    u_lattice: f64,
    operator: Operator,
) -> Result<(Coefficients, Coefficients, Coefficients), LbmError> {
    let fast = benchmark_2d1(nodes_per_diameter, u_lattice, operator)?;
    let slow = benchmark_2d1(nodes_per_diameter, 0.5 * u_lattice, operator)?;
    let at_zero = |a: f64, b: f64| (4.0 * b - a) / 3.0;
    let zero = Coefficients {
        nodes_per_diameter,
        drag: at_zero(fast.drag, slow.drag),
        lift: at_zero(fast.lift, slow.lift),
        steps: fast.steps + slow.steps,
        settled: fast.settled && slow.settled,
        tau: f64::NAN,
        cells: fast.cells,
    };
    Ok((zero, fast, slow))
}

/// Run 2D-1 with `nodes_per_diameter` and peak inflow `u_lattice` until
/// the window means settle (module doc) or [`MAX_CONVECTIVE_TIMES`] pass.
pub fn benchmark_2d1(
    nodes_per_diameter: usize,
    u_lattice: f64,
    operator: Operator,
) -> Result<Coefficients, LbmError> {
    let (mut f, cyl, k) = setup_2d1(nodes_per_diameter, u_lattice, operator)?;
    let nx = f.dims()[0] as f64;
    // quarter-wave period 4 L / c_s, even (forces update every second step)
    let window = ((4.0 * nx / CS2.sqrt()) as u64).next_multiple_of(2);
    // D / U_mean in steps
    let convective = 0.1 / 0.2 / f.units().dt_s;
    let max_steps = (MAX_CONVECTIVE_TIMES * convective) as u64;
    let mut last: Option<(f64, f64)> = None;
    let (mut drag, mut lift, mut settled) = (0.0, 0.0, false);
    while f.time_step() < max_steps {
        let (mut sd, mut sl) = (0.0, 0.0);
        for _ in 0..window / 2 {
            f.run(2)?;
            let force = f.obstacle_force_n(cyl);
            sd += force[0] * k;
            sl += force[1] * k;
        }
        (drag, lift) = (sd / (window / 2) as f64, sl / (window / 2) as f64);
        if let Some((d0, l0)) = last
            && (drag - d0).abs() < DRAG_SETTLED * drag.abs()
            && (lift - l0).abs() < LIFT_SETTLED
        {
            settled = true;
            break;
        }
        last = Some((drag, lift));
    }
    Ok(Coefficients {
        nodes_per_diameter,
        drag,
        lift,
        steps: f.time_step(),
        settled,
        tau: 3.0 * f.units().nu_lattice + 0.5,
        cells: f.cells(),
    })
}
