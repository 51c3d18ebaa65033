//! Plane Poiseuille flow between half-way bounce-back walls.
//!
//! Walls are the solid rows $y = 0$ and $y = n_y - 1$, so the fluid gap is
//! $H = n_y - 2$ with walls at $y_0 = 1/2$ and $y_1 = n_y - 3/2$. Driven by a
//! body force $F$ or a pressure gradient $G = -\partial_x p$:
//! $u(y) = \frac{G}{2\rho\nu}(y - y_0)(y_1 - y)$, with $G = F$ for the force.
//! Diffusive scaling: $\tau$ and the Reynolds number are fixed while $H$
//! doubles (peak speed $\propto 1/H$, so the Mach number falls with $\Delta x$ too),
//! and the error falls as $H^{-2}$ for a second-order scheme.

use crate::boundary::Face;
use crate::collision::Operator;
use crate::error::LbmError;
use crate::fluid::{Fluid, FluidConfig};
use crate::lattice::CS2;
use crate::real::{Arithmetic, Storage};

/// Drive of the channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Drive {
    BodyForce,
    /// Non-equilibrium-extrapolation pressure boundaries at both ends.
    Pressure,
}

#[derive(Debug, Clone)]
pub struct Channel {
    pub gap: usize,
    pub l2_error: f64,
    pub u_max_lattice: f64,
}

/// Steady channel of gap `gap` nodes with peak speed `u_max` (lattice) at
/// viscosity `nu`.
pub fn channel(
    gap: usize,
    nu: f64,
    u_max: f64,
    operator: Operator,
    drive: Drive,
) -> Result<Channel, LbmError> {
    channel_with::<f64>(gap, nu, u_max, operator, drive, Arithmetic::F64)
}

/// [`channel`] with populations stored as `T`, bulk cells in `arithmetic`.
pub fn channel_with<T: Storage>(
    gap: usize,
    nu: f64,
    u_max: f64,
    operator: Operator,
    drive: Drive,
    arithmetic: Arithmetic,
) -> Result<Channel, LbmError> {
    let ny = gap + 2;
    let nx = match drive {
        Drive::BodyForce => 1,
        Drive::Pressure => 2 * gap + 1,
    };
    let mut cfg = FluidConfig::lattice([nx, ny, 1], nu, operator);
    cfg.periodic = [drive == Drive::BodyForce, false, true];
    cfg.arithmetic = arithmetic;
    let mut f = Fluid::<T>::new(&cfg)?;
    f.close_non_periodic_faces();
    let h = gap as f64;
    let g = 8.0 * nu * u_max / (h * h);
    let (y0, y1) = (0.5, ny as f64 - 1.5);
    let exact = |y: f64| g / (2.0 * nu) * (y - y0) * (y1 - y);
    let length = (nx - 1) as f64;
    match drive {
        Drive::BodyForce => f.set_uniform_force_density([g, 0.0, 0.0]),
        Drive::Pressure => {
            let dp = g * length;
            f.add_pressure_boundary(Face::XMin, 0.5 * dp)?;
            f.add_pressure_boundary(Face::XMax, -0.5 * dp)?;
        }
    }
    f.initialise(|p| {
        let rho = match drive {
            Drive::BodyForce => 1.0,
            Drive::Pressure => 1.0 + (0.5 - p[0] / length) * g * length / CS2,
        };
        (rho, [0.0; 3])
    });
    // run to steady state: the slowest mode decays as exp(-pi^2 nu t / H^2),
    // so 2.5 H^2 / nu leaves a residual near 1e-11
    let viscous = h * h / nu;
    let steps = ((2.5 * viscous).ceil() as u64).next_multiple_of(2);
    f.run(steps)?;
    let x = nx / 2;
    let mut measured = Vec::new();
    let mut reference = Vec::new();
    for y in 1..ny - 1 {
        let c = f.cell_index([x, y, 0]);
        measured.push(f.density_velocity_lattice(c).1[0]);
        reference.push(exact(y as f64));
    }
    Ok(Channel {
        gap,
        l2_error: super::relative_l2(&measured, &reference),
        u_max_lattice: u_max,
    })
}
