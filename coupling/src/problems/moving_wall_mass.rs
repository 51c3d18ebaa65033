//! Moving-wall mass check: a prescribed contracting half-ellipsoid (one
//! way, no FE) must eject through its basal opening the volume its wall
//! displaces.
//!
//! Set-up: blood, a half-ellipsoid "ventricle" with its base in the grid
//! plane $z = z_b$, equatorial radius $a$, depth $c = 1.6\,a$, its wall an
//! immersed boundary (Peskin 4-point, 5 forcing iterations, markers
//! retracted by the kernel's effective wall offset as in the systolic
//! cases), the axis
//! offset from the grid by (0.27 h, 0.41 h). The rim stays fixed while the
//! wall contracts: a reference point $\mathbf X$ (relative to the base
//! centre, $Z \le 0$) moves to
//! $\big((1 - \sigma\sin\tfrac{\pi|Z|}{2c})\,X_{xy},\ (1 - \sigma) Z\big)$,
//! $\sigma(t) = \sigma_e\,\tfrac12(1 - \cos\pi t/T)$, $\sigma_e = 0.1$
//! (apex rises by 10 %, the lower wall moves in by up to 10 %).
//!
//! The region outside the cavity is fictitious fluid ([`crate::ib::wall`]).
//! A solid plate in the base plane outside the rim separates the two
//! sides: the cavity drains through the opening to a pressure outlet
//! ($p = 0$) on the top face, and the outer region, which grows by the
//! volume the cavity loses, refills from a pressure boundary ($p = 0$) on
//! the bottom face. What crosses the immersed wall is leakage. After the
//! contraction the run continues $T/2$ with the wall at rest so the jet's
//! inertia settles.
//!
//! Measured: the ejected volume $\int Q\,dt$, $Q = \sum \rho u_z h^2/\rho_0$ over
//! a whole grid plane three nodes above the base (every path out of the
//! cavity crosses it), against the displaced volume $V(0) - V(T)$ of the
//! wall mesh (closed by the base plane).

use crate::delta::Kernel;
use crate::error::CouplingError;
use crate::grid::Grid;
use crate::ib::ImmersedWall;
use crate::surface::{ellipsoid, enclosed_volume};
use lbm::boundary::open::Face;
use lbm::{Fluid, FluidConfig, LatticeUnits, Operator, PhysicalFluid, TimeStep};
use std::f64::consts::PI;

/// Parameters of the problem.
#[derive(Debug, Clone, Copy)]
pub struct ContractionSetup {
    /// Equatorial radius in lattice spacings.
    pub radius_cells: f64,
    /// Contraction time in steps.
    pub contraction_steps: u64,
    pub operator: Operator,
    pub forcing_iterations: usize,
    /// Start each step's forcing from the last step's marker forces
    /// ([`crate::ib::DirectForcing::warm_start`]), as the systolic cases do.
    pub warm_start: bool,
    pub nu_lattice: f64,
    /// Marker retraction into the wall, in lattice spacings
    /// ([`ImmersedWall::set_marker_retraction_m`]); `None`: the kernel's
    /// [`Kernel::effective_wall_offset_cells`], as the systolic cases.
    pub retraction_cells: Option<f64>,
}

impl ContractionSetup {
    /// CI size: $a = 12h$, 600 contraction steps (about 45 s on a loaded
    /// 2-core machine). Measured shortfall of the ejected volume (leakage
    /// through the diffuse wall, first order in h): 1.17 % at $a = 8h$
    /// (0.99 % with 10 forcing iterations), 0.75 % at $a = 12h$ when this
    /// set-up was made; 0.91 % at $a = 12h$ as of 2026-12-15, and 0.54 %
    /// with one warm-started iteration ([`ContractionSetup::quick_warm_started`]),
    /// whose forcing stage costs 0.56 of this one's. With the markers
    /// retracted by 0.46 h (the default since 2026-12-23): 0.78 % and
    /// 0.47 %; retracted without the flux-preserving normal velocity
    /// ([`crate::ib::MarkerSet`]) the ejected volume was 6.7 % and 7.1 %
    /// too large, the offset surface's $r_d\,\Delta A$.
    pub fn quick() -> Self {
        ContractionSetup {
            radius_cells: 12.0,
            contraction_steps: 600,
            operator: Operator::Trt,
            forcing_iterations: 5,
            warm_start: false,
            nu_lattice: 0.05,
            retraction_cells: None,
        }
    }

    /// [`ContractionSetup::quick`] with the systolic cases' forcing: one
    /// warm-started iteration per step.
    pub fn quick_warm_started() -> Self {
        ContractionSetup {
            forcing_iterations: 1,
            warm_start: true,
            ..ContractionSetup::quick()
        }
    }
}

/// What the run measured.
#[derive(Debug, Clone, Copy)]
pub struct ContractionResult {
    pub displaced_volume_m3: f64,
    pub ejected_volume_m3: f64,
    /// ejected / displaced - 1.
    pub relative_error: f64,
    pub initial_volume_m3: f64,
    pub peak_outflow_lattice_speed: f64,
    pub markers: usize,
    pub steps: u64,
    pub ib_time_s: f64,
    pub lbm_time_s: f64,
}

fn lbm_err(e: impl std::fmt::Display) -> CouplingError {
    CouplingError::Mesh {
        what: format!("fluid: {e}"),
    }
}

/// Run the problem.
pub fn run(setup: ContractionSetup) -> Result<ContractionResult, CouplingError> {
    let (rho, mu) = (1050.0, 0.0035);
    let nu = mu / rho;
    let a = 0.02; // 20 mm equatorial radius
    let h = a / setup.radius_cells;
    let c = 1.6 * a;
    let dt = setup.nu_lattice * h * h / nu;
    let sigma_end = 0.1;
    let t_c = setup.contraction_steps as f64 * dt;
    let units = LatticeUnits::new(&PhysicalFluid {
        dx_m: h,
        time_step: TimeStep::Seconds(dt),
        density_kg_m3: rho,
        viscosity_pa_s: mu,
        velocity_scale_m_s: 2.0 * c * sigma_end * PI / (2.0 * t_c),
    })
    .map_err(lbm_err)?;
    let margin = 5.0;
    let nxy = (2.0 * (setup.radius_cells + margin)).ceil() as usize + 2;
    let below = (1.6 * setup.radius_cells + margin).ceil() as usize + 1;
    let above = (1.5 * setup.radius_cells).ceil() as usize + 1;
    let dims = [nxy, nxy, below + above + 1];
    let cfg = FluidConfig {
        dims,
        periodic: [false; 3],
        operator: setup.operator,
        arithmetic: lbm::Arithmetic::F64,
        wale_cw: None,
        units,
        origin_m: [0.0; 3],
        force_field: true,
        fault_check_interval: 100,
        runaway_speed_lattice: 0.5,
    };
    let grid = Grid::of_fluid(&cfg)?;
    let mut fluid: Fluid<f64> = Fluid::new(&cfg).map_err(lbm_err)?;
    fluid.close_non_periodic_faces();
    fluid
        .add_pressure_boundary(Face::ZMax, 0.0)
        .map_err(lbm_err)?;
    fluid
        .add_pressure_boundary(Face::ZMin, 0.0)
        .map_err(lbm_err)?;
    let base = [
        0.5 * (nxy - 1) as f64 * h + 0.27 * h,
        0.5 * (nxy - 1) as f64 * h + 0.41 * h,
        below as f64 * h,
    ];
    // the plate: base-plane nodes outside the rim (one node thick seals
    // every D3Q19 link across the plane)
    for j in 1..nxy - 1 {
        for i in 1..nxy - 1 {
            let x = grid.position_m([i, j, below]);
            if ((x[0] - base[0]).powi(2) + (x[1] - base[1]).powi(2)).sqrt() > a + 0.5 * h {
                fluid.set_solid([i, j, below], 0).map_err(lbm_err)?;
            }
        }
    }
    // lower half of an ellipsoid about the base centre
    let n_lon = (2.0 * PI * setup.radius_cells / 1.2).ceil() as usize;
    let n_lat_full = 2 * (PI * 0.5 * (a + c) / h / 1.2).ceil() as usize;
    let (reference, full_t) = ellipsoid([0.0; 3], [a, a, c], n_lat_full, n_lon);
    // area vectors into the cavity, the fluid side (the retraction's sense)
    let cup_t: Vec<[usize; 3]> = full_t
        .into_iter()
        .filter(|t| t.iter().all(|&v| reference[v][2] <= 1e-12 * c))
        .map(|t| [t[0], t[2], t[1]])
        .collect();
    let radial = |z: f64| (PI * z.abs() / (2.0 * c)).sin();
    let place = |sigma: f64, out: &mut Vec<[f64; 3]>| {
        out.clear();
        out.extend(reference.iter().map(|x| {
            let g = 1.0 - sigma * radial(x[2]);
            [
                base[0] + g * x[0],
                base[1] + g * x[1],
                base[2] + (1.0 - sigma) * x[2],
            ]
        }));
    };
    // cavity volume of the placed mesh: the divergence-theorem sum about
    // the base centre (the base plane contributes x . n = 0)
    let mut vertices = Vec::with_capacity(reference.len());
    let mut volume = |sigma: f64| {
        place(sigma, &mut vertices);
        let rel: Vec<[f64; 3]> = vertices
            .iter()
            .map(|x| [x[0] - base[0], x[1] - base[1], x[2] - base[2]])
            .collect();
        enclosed_volume(&rel, &cup_t).abs()
    };
    let v0 = volume(0.0);
    let displaced = v0 - volume(sigma_end);
    place(0.0, &mut vertices);
    let mut velocities = vec![[0.0; 3]; reference.len()];
    let mut wall = ImmersedWall::new(
        grid,
        &vertices,
        &cup_t,
        h,
        Kernel::Peskin4,
        setup.forcing_iterations,
    )?;
    wall.forcing.warm_start = setup.warm_start;
    wall.set_marker_retraction_m(
        setup
            .retraction_cells
            .unwrap_or(Kernel::Peskin4.effective_wall_offset_cells())
            * h,
    )?;
    let total_steps = setup.contraction_steps + setup.contraction_steps / 2;
    let mut ejected = 0.0;
    let mut peak_u: f64 = 0.0;
    let mut lbm_time = 0.0;
    let k_plane = below + 3;
    for step in 0..total_steps {
        // wall state at the middle of the step
        let t = (step as f64 + 0.5) * dt;
        let (sigma, sigma_dot) = if t < t_c {
            (
                sigma_end * 0.5 * (1.0 - (PI * t / t_c).cos()),
                sigma_end * 0.5 * PI / t_c * (PI * t / t_c).sin(),
            )
        } else {
            (sigma_end, 0.0)
        };
        place(sigma, &mut vertices);
        for (u, x) in velocities.iter_mut().zip(&reference) {
            let gd = -sigma_dot * radial(x[2]);
            *u = [gd * x[0], gd * x[1], -sigma_dot * x[2]];
        }
        wall.apply(&mut fluid, &vertices, &velocities, None)?;
        let tl = std::time::Instant::now();
        fluid.step().map_err(lbm_err)?;
        lbm_time += tl.elapsed().as_secs_f64();
        let mut q = 0.0;
        for j in 0..nxy {
            for i in 0..nxy {
                let cell = grid.index([i, j, k_plane]);
                if fluid.is_solid(cell) {
                    continue;
                }
                let (rho_l, u) = fluid.density_velocity_lattice(cell);
                q += rho_l * u[2] * h * h * units.velocity_m_s();
                peak_u = peak_u.max(u[2]);
            }
        }
        ejected += q * dt;
    }
    Ok(ContractionResult {
        displaced_volume_m3: displaced,
        ejected_volume_m3: ejected,
        relative_error: ejected / displaced - 1.0,
        initial_volume_m3: v0,
        peak_outflow_lattice_speed: peak_u,
        markers: wall.markers.len(),
        steps: total_steps,
        ib_time_s: wall.ib_time_s,
        lbm_time_s: lbm_time,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contracting_cavity_ejects_the_displaced_volume_within_one_percent() {
        let r = run(ContractionSetup::quick()).unwrap();
        eprintln!("{r:?}");
        assert!(r.relative_error.abs() < 0.01, "{r:?}");
    }

    /// The same with the systolic cases' forcing (one warm-started
    /// iteration per step).
    #[test]
    fn warm_started_forcing_ejects_the_displaced_volume_within_one_percent() {
        let r = run(ContractionSetup::quick_warm_started()).unwrap();
        eprintln!("{r:?}");
        assert!(r.relative_error.abs() < 0.01, "{r:?}");
    }

    /// Markers on the surface (no retraction, `coupling.marker_retraction_cells
    /// = 0`): the volume balance holds too.
    #[test]
    fn unretracted_markers_eject_the_displaced_volume_within_one_percent() {
        let r = run(ContractionSetup {
            retraction_cells: Some(0.0),
            ..ContractionSetup::quick_warm_started()
        })
        .unwrap();
        eprintln!("{r:?}");
        assert!(r.relative_error.abs() < 0.01, "{r:?}");
    }
}
