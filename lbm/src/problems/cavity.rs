//! Lid-driven cavity (quasi-2D: one periodic node in z), compared with the
//! centreline tables of Ghia, Ghia and Shin 1982 (J. Comput. Phys. 48, 387,
//! tables I and II).
//!
//! The cavity has $L$ fluid nodes per side between half-way walls; the lid
//! is the top solid row (corner nodes belong to the still side walls) and
//! moves at $U$ by moving-wall bounce-back. $\mathrm{Re} = UL/\nu$. Velocities are
//! interpolated linearly to Ghia's points; the error is $|u - u_{Ghia}|/U$ at
//! the tabulated interior points (the two wall values are boundary data).

use crate::collision::Operator;
use crate::error::LbmError;
use crate::fluid::{Fluid, FluidConfig};
use crate::geometry::Shape;

/// Ghia et al.: y on the vertical centreline.
pub const GHIA_Y: [f64; 17] = [
    1.0, 0.9766, 0.9688, 0.9609, 0.9531, 0.8516, 0.7344, 0.6172, 0.5, 0.4531, 0.2813, 0.1719,
    0.1016, 0.0703, 0.0625, 0.0547, 0.0,
];
/// u / U on the vertical centreline, Re 100 and Re 1000.
pub const GHIA_U_100: [f64; 17] = [
    1.0, 0.84123, 0.78871, 0.73722, 0.68717, 0.23151, 0.00332, -0.13641, -0.20581, -0.21090,
    -0.15662, -0.10150, -0.06434, -0.04775, -0.04192, -0.03717, 0.0,
];
pub const GHIA_U_1000: [f64; 17] = [
    1.0, 0.65928, 0.57492, 0.51117, 0.46604, 0.33304, 0.18719, 0.05702, -0.06080, -0.10648,
    -0.27805, -0.38289, -0.29730, -0.22220, -0.20196, -0.18109, 0.0,
];
/// x on the horizontal centreline.
pub const GHIA_X: [f64; 17] = [
    1.0, 0.9688, 0.9609, 0.9531, 0.9453, 0.9063, 0.8594, 0.8047, 0.5, 0.2344, 0.2266, 0.1563,
    0.0938, 0.0781, 0.0703, 0.0625, 0.0,
];
/// v / U on the horizontal centreline, Re 100 and Re 1000.
pub const GHIA_V_100: [f64; 17] = [
    0.0, -0.05906, -0.07391, -0.08864, -0.10313, -0.16914, -0.22445, -0.24533, 0.05454, 0.17527,
    0.17507, 0.16077, 0.12317, 0.10890, 0.10091, 0.09233, 0.0,
];
pub const GHIA_V_1000: [f64; 17] = [
    0.0, -0.21388, -0.27669, -0.33714, -0.39188, -0.51550, -0.42665, -0.31966, 0.02526, 0.32235,
    0.33075, 0.37095, 0.32627, 0.30353, 0.29012, 0.27485, 0.0,
];

#[derive(Debug, Clone)]
pub struct Cavity {
    pub reynolds: f64,
    pub nodes: usize,
    /// max |u - u_Ghia| / U over the interior points of the vertical centreline.
    pub max_error_u: f64,
    /// Same for v on the horizontal centreline.
    pub max_error_v: f64,
    /// Minimum of u / U on the vertical centreline (interpolated on the nodes).
    pub u_min: f64,
    pub steps: u64,
}

/// The cavity at rest: `nodes` fluid nodes per side, lattice viscosity `nu`,
/// the lid (returned obstacle id) moving at `lid`.
pub fn cavity_fluid(
    nodes: usize,
    nu: f64,
    lid: f64,
    operator: Operator,
) -> Result<(Fluid<f64>, usize), LbmError> {
    let n = nodes + 2;
    let mut cfg = FluidConfig::lattice([n, n, 1], nu, operator);
    cfg.periodic = [false, false, true];
    cfg.fault_check_interval = 1000;
    let mut f = Fluid::<f64>::new(&cfg)?;
    f.close_non_periodic_faces();
    let top = (n - 1) as f64;
    let lid_id = f.add_obstacle(
        &Shape::Cuboid {
            min: [0.5, top - 0.5, -1.0],
            max: [top - 0.5, top + 0.5, 1.0],
        },
        [lid, 0.0, 0.0],
    )?;
    f.initialise(|_| (1.0, [0.0; 3]));
    Ok((f, lid_id))
}

/// Run the cavity at `reynolds` (100 or 1000) with `nodes` fluid nodes per
/// side and lid speed `lid` (lattice).
pub fn cavity(
    reynolds: f64,
    nodes: usize,
    lid: f64,
    operator: Operator,
    max_steps: u64,
) -> Result<Cavity, LbmError> {
    let (gu, gv) = if reynolds == 1000.0 {
        (GHIA_U_1000, GHIA_V_1000)
    } else if reynolds == 100.0 {
        (GHIA_U_100, GHIA_V_100)
    } else {
        return Err(crate::error::InputError::OutOfRange {
            name: "cavity reynolds",
            value: reynolds,
            allowed: "100 or 1000 (Ghia's tables)".into(),
        }
        .into());
    };
    let l = nodes as f64;
    let (mut f, _) = cavity_fluid(nodes, lid * l / reynolds, lid, operator)?;
    // sample u(x = 1/2, y) and v(x, y = 1/2): lattice coordinate p = 1/2 + s L
    let sample = |f: &Fluid<f64>, along_y: bool, s: f64| -> f64 {
        let p = 0.5 + s * l;
        let c = 0.5 + 0.5 * l;
        let (i0, t) = (p.floor() as usize, p - p.floor());
        let (j0, r) = (c.floor() as usize, c - c.floor());
        let val = |a: usize, b: usize| {
            let ijk = if along_y { [b, a, 0] } else { [a, b, 0] };
            let u = f.density_velocity_lattice(f.cell_index(ijk)).1;
            if along_y { u[0] } else { u[1] }
        };
        let lerp = |a: usize| (1.0 - r) * val(a, j0) + r * val(a, j0 + 1);
        ((1.0 - t) * lerp(i0) + t * lerp(i0 + 1)) / lid
    };
    let profile = |f: &Fluid<f64>| -> Vec<f64> {
        GHIA_Y[1..16].iter().map(|&s| sample(f, true, s)).collect()
    };
    let chunk = 2 * ((l / lid) as u64 / 2).max(500);
    let mut last = profile(&f);
    loop {
        f.run(chunk)?;
        let now = profile(&f);
        let change = now
            .iter()
            .zip(&last)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        last = now;
        if change < 1e-5 || f.time_step() >= max_steps {
            break;
        }
    }
    let eu = (1..16)
        .map(|k| (sample(&f, true, GHIA_Y[k]) - gu[k]).abs())
        .fold(0.0, f64::max);
    let ev = (1..16)
        .map(|k| (sample(&f, false, GHIA_X[k]) - gv[k]).abs())
        .fold(0.0, f64::max);
    let u_min = (1..=nodes)
        .map(|j| sample(&f, true, (j as f64 - 0.5) / l))
        .fold(f64::INFINITY, f64::min);
    Ok(Cavity {
        reynolds,
        nodes,
        max_error_u: eu,
        max_error_v: ev,
        u_min,
        steps: f.time_step(),
    })
}
