//! Taylor-Green vortices in periodic boxes.
//!
//! - 2D decay (in $xy$, one node in $z$): $u = U\sin kx\cos ky$, $v = -U\cos kx\sin ky$,
//!   $p = \tfrac{\rho U^2}{4}(\cos 2kx + \cos 2ky)$; the kinetic energy decays as
//!   $E(t) = E_0 e^{-4\nu k^2 t}$, so $\nu = \ln(E_1/E_2) / (4k^2(t_2-t_1))$.
//! - 3D vortex (Brachet et al. 1983): $u = U\sin x\cos y\cos z$,
//!   $v = -U\cos x\sin y\cos z$, $w = 0$, on $[0, 2\pi)^3$ with $N$ nodes,
//!   $\mathrm{Re} = U L/\nu$, $L = N/2\pi$, turnover time $L/U$.

use crate::collision::Operator;
use crate::error::LbmError;
use crate::fluid::{Fluid, FluidConfig};
use crate::real::{Arithmetic, Storage};
use std::f64::consts::PI;

/// Result of the 2D decay.
#[derive(Debug, Clone)]
pub struct Decay {
    pub nu_input: f64,
    pub nu_measured: f64,
    pub relative_error: f64,
}

/// 2D Taylor-Green decay on an `n` x `n` grid, lattice units.
pub fn decay(n: usize, nu: f64, u0: f64, operator: Operator) -> Result<Decay, LbmError> {
    decay_with::<f64>(n, nu, u0, operator, Arithmetic::F64)
}

/// [`decay`] with populations stored as `T`, bulk cells in `arithmetic`.
pub fn decay_with<T: Storage>(
    n: usize,
    nu: f64,
    u0: f64,
    operator: Operator,
    arithmetic: Arithmetic,
) -> Result<Decay, LbmError> {
    let mut cfg = FluidConfig::lattice([n, n, 1], nu, operator);
    cfg.arithmetic = arithmetic;
    let mut f = Fluid::<T>::new(&cfg)?;
    let k = 2.0 * PI / n as f64;
    f.initialise(|p| {
        let (x, y) = (k * p[0], k * p[1]);
        let pr = 0.25 * u0 * u0 * ((2.0 * x).cos() + (2.0 * y).cos());
        (
            1.0 + 3.0 * pr,
            [u0 * x.sin() * y.cos(), -u0 * x.cos() * y.sin(), 0.0],
        )
    });
    // let the initial non-equilibrium transient pass, then measure
    let decay_time = 1.0 / (2.0 * nu * k * k); // velocity e-folding time
    let t0 = (0.1 * decay_time).ceil() as u64 * 2;
    let t1 = t0 + ((0.5 * decay_time).ceil() as u64) * 2;
    f.run(t0)?;
    let e0 = f.kinetic_energy_lattice();
    f.run(t1 - t0)?;
    let e1 = f.kinetic_energy_lattice();
    let nu_measured = (e0 / e1).ln() / (4.0 * k * k * (t1 - t0) as f64);
    Ok(Decay {
        nu_input: nu,
        nu_measured,
        relative_error: (nu_measured - nu).abs() / nu,
    })
}

/// Result of a 3D run.
#[derive(Debug, Clone)]
pub struct Vortex3d {
    pub reynolds: f64,
    pub steps_run: u64,
    pub steps_requested: u64,
    /// Kinetic energy (lattice) at each sample, first one at t = 0.
    pub energy: Vec<f64>,
    /// No NaN or runaway, and every sample finite.
    pub survived: bool,
    /// Energy never rose between samples.
    pub monotone: bool,
    /// Total mass at start and end (lattice).
    pub mass: (f64, f64),
    pub failure: Option<String>,
}

/// 3D Taylor-Green vortex at `reynolds` with lattice speed `u0`, run for
/// `turnovers` turnover times, sampling the energy `samples` times.
pub fn vortex_3d<T: Storage>(
    n: usize,
    reynolds: f64,
    u0: f64,
    operator: Operator,
    wale_cw: Option<f64>,
    turnovers: f64,
    samples: usize,
) -> Result<Vortex3d, LbmError> {
    Vortex3dCase {
        n,
        reynolds,
        u0,
        operator,
        wale_cw,
        arithmetic: Arithmetic::F64,
        turnovers,
        samples,
    }
    .run::<T>()
}

/// The set-up of [`vortex_3d`], with the arithmetic of the bulk cells.
#[derive(Debug, Clone, Copy)]
pub struct Vortex3dCase {
    pub n: usize,
    pub reynolds: f64,
    pub u0: f64,
    pub operator: Operator,
    pub wale_cw: Option<f64>,
    pub arithmetic: Arithmetic,
    pub turnovers: f64,
    pub samples: usize,
}

impl Vortex3dCase {
    /// Run it with populations stored as `T`.
    pub fn run<T: Storage>(&self) -> Result<Vortex3d, LbmError> {
        let Vortex3dCase {
            n,
            reynolds,
            u0,
            operator,
            wale_cw,
            arithmetic,
            turnovers,
            samples,
        } = *self;
        let l = n as f64 / (2.0 * PI);
        let nu = u0 * l / reynolds;
        let mut cfg = FluidConfig::lattice([n, n, n], nu, operator);
        cfg.wale_cw = wale_cw;
        cfg.arithmetic = arithmetic;
        cfg.fault_check_interval = 50;
        let mut f = Fluid::<T>::new(&cfg)?;
        let k = 2.0 * PI / n as f64;
        f.initialise(|p| {
            let (x, y, z) = (k * p[0], k * p[1], k * p[2]);
            let pr = u0 * u0 / 16.0 * ((2.0 * x).cos() + (2.0 * y).cos()) * ((2.0 * z).cos() + 2.0);
            (
                1.0 + 3.0 * pr,
                [
                    u0 * x.sin() * y.cos() * z.cos(),
                    -u0 * x.cos() * y.sin() * z.cos(),
                    0.0,
                ],
            )
        });
        let steps_requested = (turnovers * l / u0).ceil() as u64;
        let per_sample = steps_requested.div_ceil(samples as u64).max(1);
        let mut energy = vec![f.kinetic_energy_lattice()];
        let m0 = f.total_mass_lattice();
        let mut failure = None;
        let mut run = 0;
        while run < steps_requested {
            let k = per_sample.min(steps_requested - run);
            match f.run(k) {
                Ok(()) => {}
                Err(LbmError::Fault(e)) => {
                    failure = Some(e.to_string());
                    run = f.time_step();
                    break;
                }
                Err(e) => return Err(e),
            }
            run += k;
            let e = f.kinetic_energy_lattice();
            energy.push(e);
            if !e.is_finite() {
                failure = Some(format!("kinetic energy {e} at step {run}"));
                break;
            }
        }
        let survived = failure.is_none();
        let monotone = energy.windows(2).all(|w| w[1] <= w[0]);
        Ok(Vortex3d {
            reynolds,
            steps_run: run,
            steps_requested,
            energy,
            survived,
            monotone,
            mass: (m0, f.total_mass_lattice()),
            failure,
        })
    }
}
