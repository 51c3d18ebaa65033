//! Plane Couette flow between a still wall ($y = 0$) and a wall moving at $U$
//! along $x$ ($y = H$), both half-way (moving-wall bounce-back), periodic in
//! $x$ and $z$. With $H$ = `gap` fluid nodes the steady profile is
//! $u(y) = U\,y/H$ exactly on the lattice, whatever the operator, and the
//! shear stress is $\rho\nu U/H$.

use crate::collision::Operator;
use crate::error::LbmError;
use crate::fluid::{Fluid, FluidConfig};
use crate::geometry::Shape;

/// The channel at rest: `nx` nodes along the flow, `gap` fluid nodes across
/// (plus the two wall rows), lattice viscosity `nu`, top wall speed `lid`.
pub fn couette_fluid(
    operator: Operator,
    gap: usize,
    nx: usize,
    nu: f64,
    lid: f64,
) -> Result<Fluid<f64>, LbmError> {
    let n = gap + 2;
    let mut cfg = FluidConfig::lattice([nx, n, 1], nu, operator);
    cfg.periodic = [true, false, true];
    let mut f = Fluid::<f64>::new(&cfg)?;
    f.close_non_periodic_faces();
    let top = (n - 1) as f64;
    f.add_obstacle(
        &Shape::Cuboid {
            min: [-1.0, top - 0.5, -1.0],
            max: [nx as f64 + 1.0, top + 0.5, 1.0],
        },
        [lid, 0.0, 0.0],
    )?;
    f.initialise(|_| (1.0, [0.0; 3]));
    Ok(f)
}

/// $u/U$ at the fluid nodes of the column $x = 0$, bottom to top, and the
/// largest deviation from the exact $y/H$.
pub fn couette_profile(f: &Fluid<f64>, gap: usize, lid: f64) -> (Vec<f64>, f64) {
    let profile: Vec<f64> = (1..=gap)
        .map(|j| f.density_velocity_lattice(f.cell_index([0, j, 0])).1[0] / lid)
        .collect();
    let worst = profile
        .iter()
        .enumerate()
        .map(|(j, u)| (u - (j as f64 + 0.5) / gap as f64).abs())
        .fold(0.0, f64::max);
    (profile, worst)
}
