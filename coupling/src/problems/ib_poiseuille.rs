//! Steady Poiseuille flow in a pipe whose wall is an immersed boundary not
//! aligned with the grid; the wall shear stress against
//! $\tau_w = \frac{R}{2}\left|\frac{dp}{dz}\right|$.
//!
//! Set-up: blood ($\rho = 1050$ kg/m³, $\mu = 0.0035$ Pa s), pipe radius
//! $R = 4$ mm along z, the grid periodic along z (4 nodes) and walled in
//! x and y, the pipe axis offset from the grid by (0.31 h, 0.17 h). The
//! flow is driven by a body force $G = |dp/dz|$ on the nodes inside the
//! pipe; the fluid outside is fictitious and at rest, so the marker force
//! over the wall area is the inner traction (momentum balance). Peskin
//! 4-point kernel, markers at most $h$ apart and retracted into the wall
//! by the kernel's effective wall offset (0.46 h, see
//! [`Kernel::effective_wall_offset_cells`]), 5 multi-direct forcing
//! iterations. The run lasts $1.6\,R^2/\nu$, after which the slowest mode
//! ($e^{-5.78\,\nu t/R^2}$) has decayed below $10^{-4}$.
//!
//! Measured: the WSS at the wall-mesh vertices by two-probe
//! extrapolation ([`crate::wss`]) from the fluid's stress field, its mean
//! and its worst vertex; and the flow rate against
//! $Q = \pi G R^4/(8\mu)$, which shows the effective (hydraulic) radius of
//! the diffuse wall.

use crate::delta::Kernel;
use crate::error::CouplingError;
use crate::grid::Grid;
use crate::ib::ImmersedWall;
use crate::particles::GridVelocity;
use crate::wall_layer::{
    DEFAULT_INTERIOR_NODES, GridFlow, LayerInputs, WallLayer, WallLayerSettings, probe_points,
    sample_outer_flow,
};
use crate::wss::{GridStress, Probes, ShearAccumulator, WssModel, pipe_wall, wall_shear_stress};
use lbm::{Fluid, FluidConfig, LatticeUnits, Operator, PhysicalFluid, TimeStep};

/// Parameters of the problem.
#[derive(Debug, Clone, Copy)]
pub struct PipeSetup {
    /// Radius in lattice spacings, $R/h$.
    pub radius_cells: f64,
    pub operator: Operator,
    pub kernel: Kernel,
    pub forcing_iterations: usize,
    /// Probe distances in lattice spacings (`None`: the default of
    /// [`Probes::outside_kernel`]).
    pub probes_cells: Option<(f64, f64)>,
    /// $\nu$ in lattice units (sets $\Delta t$).
    pub nu_lattice: f64,
    /// Peak velocity in lattice units (sets $G$).
    pub peak_velocity_lattice: f64,
    /// `Some(alpha)`: Womersley flow, $G(t) = G_0\cos\omega t$ with
    /// $\omega = \alpha^2\nu/R^2$, run 4 periods, TAWSS over the last.
    pub womersley_alpha: Option<f64>,
    /// Marker retraction into the wall, in lattice spacings
    /// ([`ImmersedWall::set_marker_retraction_m`]); `None`: the kernel's
    /// [`Kernel::effective_wall_offset_cells`].
    pub retraction_cells: Option<f64>,
    /// How the WSS is read: extrapolated from the two probes, or the
    /// boundary layer solved out to the near probe ([`crate::wall_layer`],
    /// with the pipe's exact curvature $1/R$ and the driving force
    /// $G(t)/\rho$ plus the lattice's pressure gradient).
    pub wss_model: WssModel,
}

impl PipeSetup {
    /// The CI size: $R = 8h$ (1024 steps, about 15 s on a loaded 2-core
    /// machine).
    pub fn quick() -> Self {
        PipeSetup {
            radius_cells: 8.0,
            operator: Operator::Trt,
            kernel: Kernel::Peskin4,
            forcing_iterations: 5,
            probes_cells: None,
            nu_lattice: 0.1,
            peak_velocity_lattice: 0.02,
            womersley_alpha: None,
            retraction_cells: None,
            wss_model: WssModel::Extrapolated,
        }
    }

    /// The Womersley CI case: $\alpha = 4$, $R = 8h$ (Stokes layer
    /// $\sqrt2 R/\alpha = 2.8h$). Measured TAWSS over the 4th period
    /// (`cargo run --release -p coupling --example ib_womersley_resolution
    /// -- 8 12 16 24 32`, Peskin 4-point, markers retracted by the
    /// kernel's 0.46 h), against the analytic wall value (mean, worst
    /// vertex), the mean against what the exact field gives through the
    /// same probes, and the OSI:
    ///
    /// | R | mean | worst vertex | mean vs probed exact field | OSI |
    /// |---|---|---|---|---|
    /// | 8 h | -13.64 % | 14.48 % | -0.62 % | 0.498 |
    /// | 12 h | -5.38 % | 6.14 % | -0.24 % | 0.499 |
    /// | 16 h | -2.48 % | 2.99 % | -0.12 % | 0.499 |
    /// | 24 h | -0.70 % | 1.07 % | -0.05 % | 0.500 |
    /// | 32 h | -0.25 % | 0.61 % | -0.04 % | 0.500 |
    ///
    /// The fluid is right at every radius (last column); what remains is
    /// the linear two-probe extrapolation (probes 2.5 h and 3.5 h from the
    /// wall) of a stress that varies across the Stokes layer as
    /// $J_1(\Lambda r/R)$: 13.1, 5.2, 2.4, 0.65 and 0.20 % low at these
    /// radii. The WSS of a Stokes layer is within 3 % once the layer is
    /// about 6 h thick or more ($R \ge 16h$ here). Without the
    /// retraction (session of 2026-12-23, before it) the means were -2.45,
    /// +2.64, +3.60 and +3.28 % at 8-24 h: the same extrapolation error
    /// plus +10.6, +7.8, +6.0, +3.9 % from a wall 0.40 h inside the
    /// markers, which the 8 h mean passed only by their cancellation.
    pub fn womersley_quick() -> Self {
        PipeSetup {
            womersley_alpha: Some(4.0),
            ..PipeSetup::quick()
        }
    }
}

/// $(a, b)$ as $a + ib$.
type Complex = (f64, f64);

fn cmul(a: Complex, b: Complex) -> Complex {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}

fn cdiv(a: Complex, b: Complex) -> Complex {
    let d = b.0 * b.0 + b.1 * b.1;
    ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
}

/// Bessel $J_n(z)$ of a complex argument by its power series (accurate to
/// round-off for $|z| \lesssim 15$).
fn bessel_j(n: u32, z: Complex) -> Complex {
    let half = (0.5 * z.0, 0.5 * z.1);
    let half2 = cmul(half, half);
    let mut term: Complex = (1.0, 0.0);
    for k in 1..=n {
        term = cmul(term, half);
        term = (term.0 / k as f64, term.1 / k as f64);
    }
    let mut sum = term;
    for k in 1..80 {
        term = cmul(term, half2);
        let d = -((k * (k + n as usize)) as f64);
        term = (term.0 / d, term.1 / d);
        sum = (sum.0 + term.0, sum.1 + term.1);
        if term.0.abs() + term.1.abs() < 1e-17 * (sum.0.abs() + sum.1.abs()) {
            break;
        }
    }
    sum
}

/// Womersley shear-stress amplitude at radius $r$ over the steady wall
/// value $G R/2$, as a complex amplitude:
/// $\frac{2 J_1(\Lambda r/R)}{\Lambda J_0(\Lambda)}$, $\Lambda = \alpha\,i^{3/2}$.
fn womersley_stress_amplitude(alpha: f64, r_over_radius: f64) -> Complex {
    let i32 = (-(0.5f64.sqrt()), 0.5f64.sqrt()); // i^{3/2} = e^{3 i pi / 4}
    let lambda = (alpha * i32.0, alpha * i32.1);
    let inner = (lambda.0 * r_over_radius, lambda.1 * r_over_radius);
    let r = cdiv(bessel_j(1, inner), cmul(lambda, bessel_j(0, lambda)));
    (2.0 * r.0, 2.0 * r.1)
}

/// Womersley wall-shear amplitude over the steady value $G R/2$:
/// $\left|\frac{2 J_1(\Lambda)}{\Lambda J_0(\Lambda)}\right|$, $\Lambda = \alpha\,i^{3/2}$.
pub fn womersley_wss_ratio(alpha: f64) -> f64 {
    let a = womersley_stress_amplitude(alpha, 1.0);
    (a.0 * a.0 + a.1 * a.1).sqrt()
}

/// What the two-probe extrapolation ([`crate::wss`]) reads from the exact
/// Womersley field, over the steady value $G R/2$: the amplitude of
/// $w_1\tau(R - d_1) + w_2\tau(R - d_2)$, $w_1 = d_2/(d_2 - d_1)$,
/// $w_2 = -d_1/(d_2 - d_1)$ (probe distances over $R$). It separates the
/// sampling's error, which the exact field has too, from the fluid's.
pub fn womersley_probed_wss_ratio(alpha: f64, near_over_radius: f64, far_over_radius: f64) -> f64 {
    let (d1, d2) = (near_over_radius, far_over_radius);
    let (w1, w2) = (d2 / (d2 - d1), -d1 / (d2 - d1));
    let a1 = womersley_stress_amplitude(alpha, 1.0 - d1);
    let a2 = womersley_stress_amplitude(alpha, 1.0 - d2);
    let e = (w1 * a1.0 + w2 * a2.0, w1 * a1.1 + w2 * a2.1);
    (e.0 * e.0 + e.1 * e.1).sqrt()
}

/// What the run measured.
#[derive(Debug, Clone, Copy)]
pub struct PipeResult {
    pub radius_m: f64,
    pub dx_m: f64,
    pub steps: u64,
    /// $G R/2$ [Pa].
    pub wss_analytic_pa: f64,
    /// Mean axial WSS over the vertices [Pa].
    pub wss_mean_pa: f64,
    /// Largest |vertex WSS - analytic| / analytic.
    pub wss_worst_vertex_error: f64,
    /// Wall force from the IB markers over the wall area [Pa].
    pub marker_traction_pa: f64,
    /// $G A_{driven}/(2\pi R)$ [Pa], $A_{driven}$ the area of the driven
    /// (staircase) nodes: what the marker traction would be if the wall
    /// took all the drive. It is exceeded: the diffuse wall pushes the
    /// fictitious outer fluid into a counter-flow that the box walls hold,
    /// so the marker force over-estimates the inner traction (by 11 % at
    /// R = 8 h). The stress-probe traction does not have this bias.
    pub marker_traction_balance_pa: f64,
    /// Total drive $G A_{driven} L$ [N], the force of the fluid on the
    /// immersed wall and on the box walls [N] (z).
    pub drive_n: f64,
    pub wall_force_n: f64,
    pub box_force_n: f64,
    pub markers: usize,
    /// The marker retraction used, in lattice spacings.
    pub retraction_cells: f64,
    /// Seconds in the IB stage and in the LBM steps.
    pub ib_time_s: f64,
    pub lbm_time_s: f64,
    /// Flow rate through the pipe cross-section over $\pi G R^4/(8\mu)$.
    pub flow_rate_ratio: f64,
    /// RMS marker slip at the end, over the peak velocity.
    pub slip_relative: f64,
    /// Womersley only: TAWSS over the last period, analytic
    /// $\frac{2}{\pi}|\hat\tau_w|$, the vertex mean, the worst vertex's
    /// relative error, and the mean OSI (0.5 for a pure oscillation).
    pub tawss_analytic_pa: f64,
    /// Womersley only: the TAWSS the exact field gives through the same
    /// probes ([`womersley_probed_wss_ratio`]) [Pa].
    pub tawss_probed_analytic_pa: f64,
    pub tawss_mean_pa: f64,
    pub tawss_worst_vertex_error: f64,
    pub osi_mean: f64,
    pub wall_time_s: f64,
}

/// Run the problem.
pub fn run(setup: PipeSetup) -> Result<PipeResult, CouplingError> {
    let t0 = std::time::Instant::now();
    let (rho, mu) = (1050.0, 0.0035);
    let nu = mu / rho;
    let radius = 0.004;
    let h = radius / setup.radius_cells;
    let dt = setup.nu_lattice * h * h / nu;
    // G from the peak velocity u_max = G R^2 / (4 mu)
    let u_peak = setup.peak_velocity_lattice * h / dt;
    let big_g = 4.0 * mu * u_peak / (radius * radius);
    let margin = 4.0; // kernel support + probes + one wall node
    let nxy = (2.0 * (setup.radius_cells + margin)).ceil() as usize + 2;
    let dims = [nxy, nxy, 4];
    let units = LatticeUnits::new(&PhysicalFluid {
        dx_m: h,
        time_step: TimeStep::Seconds(dt),
        density_kg_m3: rho,
        viscosity_pa_s: mu,
        velocity_scale_m_s: u_peak,
    })
    .map_err(|e| CouplingError::Mesh {
        what: e.to_string(),
    })?;
    let cfg = FluidConfig {
        dims,
        periodic: [false, false, true],
        operator: setup.operator,
        arithmetic: lbm::Arithmetic::F64,
        wale_cw: None,
        units,
        origin_m: [0.0; 3],
        force_field: true,
        fault_check_interval: 200,
        runaway_speed_lattice: 0.5,
    };
    let grid = Grid::of_fluid(&cfg)?;
    let mut fluid: Fluid<f64> = Fluid::new(&cfg).map_err(|e| CouplingError::Mesh {
        what: e.to_string(),
    })?;
    fluid.close_non_periodic_faces();
    let centre = [
        0.5 * (nxy - 1) as f64 * h + 0.31 * h,
        0.5 * (nxy - 1) as f64 * h + 0.17 * h,
    ];
    let n = grid.nodes();
    let mut drive = vec![0.0; 3 * n];
    let g_lattice = big_g / units.force_density_n_m3();
    let mut driven_area = 0.0;
    for j in 0..nxy {
        for i in 0..nxy {
            let x = grid.position_m([i, j, 0]);
            if (x[0] - centre[0]).powi(2) + (x[1] - centre[1]).powi(2) < radius * radius {
                driven_area += h * h;
                for k in 0..dims[2] {
                    drive[2 * n + grid.index([i, j, k])] = g_lattice;
                }
            }
        }
    }
    let lz = dims[2] as f64 * h;
    let n_theta = (2.0 * std::f64::consts::PI * setup.radius_cells).ceil() as usize;
    let (vertices, triangles) = pipe_wall(centre, radius, 0.0, lz, n_theta, dims[2]);
    let zero = vec![[0.0; 3]; vertices.len()];
    let mut wall = ImmersedWall::new(
        grid,
        &vertices,
        &triangles,
        h,
        setup.kernel,
        setup.forcing_iterations,
    )?;
    let retraction_cells = setup
        .retraction_cells
        .unwrap_or(setup.kernel.effective_wall_offset_cells());
    wall.set_marker_retraction_m(retraction_cells * h)?;
    // one ring of vertices (the others repeat it along the periodic axis)
    let ring = &vertices[..n_theta];
    // the seam rings k = 0 and k = nz are open edges: use the exact inward
    // normal of the ring's vertices there
    let ring_normals: Vec<[f64; 3]> = ring
        .iter()
        .map(|x| {
            let (dx, dy) = (x[0] - centre[0], x[1] - centre[1]);
            let l = (dx * dx + dy * dy).sqrt();
            [-dx / l, -dy / l, 0.0]
        })
        .collect();
    let probes = match setup.probes_cells {
        Some((a, b)) => Probes {
            near_m: a * h,
            far_m: b * h,
        },
        None => Probes::outside_kernel(h, setup.kernel.half_width()),
    };
    let (omega, steps, average_from) = match setup.womersley_alpha {
        Some(alpha) => {
            let omega = alpha * alpha * nu / (radius * radius);
            let per_period = (2.0 * std::f64::consts::PI / omega / dt).round() as u64;
            (omega, 4 * per_period, 3 * per_period)
        }
        None => {
            let s =
                (1.6 * setup.radius_cells * setup.radius_cells / setup.nu_lattice).ceil() as u64;
            (0.0, s, s)
        }
    };
    let drive_base = drive.clone();
    let mut stress = vec![0.0; 6 * n];
    let mut pressure = vec![0.0; n];
    let mut wss = vec![[0.0; 3]; ring.len()];
    let mut accumulator = ShearAccumulator::new(ring.len());
    let mut layer = match setup.wss_model {
        WssModel::Extrapolated => None,
        WssModel::BoundaryLayer => Some(WallLayer::new(
            ring.len(),
            WallLayerSettings {
                depth_m: probes.near_m,
                interior_nodes: DEFAULT_INTERIOR_NODES,
                viscosity_pa_s: mu,
                density_kg_m3: rho,
            },
        )?),
    };
    let ring_curvatures = vec![[1.0 / radius, 0.0]; ring.len()];
    let mut ring_probes = vec![[0.0; 3]; ring.len()];
    probe_points(ring, &ring_normals, probes.near_m, &mut ring_probes);
    let mut outer = vec![[0.0; 3]; ring.len()];
    let mut drive_at_probe = vec![[0.0; 3]; ring.len()];
    let mut velocity = vec![0.0; 3 * n];
    let mut report = None;
    let mut lbm_time = 0.0;
    for step in 0..steps {
        if setup.womersley_alpha.is_some() {
            // Guo forcing acts at the middle of the step
            let scale = (omega * (step as f64 + 0.5) * dt).cos();
            for (d, b) in drive[2 * n..].iter_mut().zip(&drive_base[2 * n..]) {
                *d = scale * b;
            }
        }
        report = Some(wall.apply(&mut fluid, &vertices, &zero, Some(&drive))?);
        let tl = std::time::Instant::now();
        fluid.step().map_err(|e| CouplingError::Mesh {
            what: e.to_string(),
        })?;
        lbm_time += tl.elapsed().as_secs_f64();
        if let Some(layer) = layer
            .as_mut()
            .filter(|_| (step + 1) % 2 == 0 || step + 1 == steps)
        {
            // the layers run from the start: they carry their history
            fluid.velocity_field_m_s(&mut velocity);
            fluid.pressure_field_pa(&mut pressure);
            let flow = GridFlow {
                velocity: GridVelocity {
                    grid: &grid,
                    velocity_m_s: &velocity,
                },
                pressure_pa: &pressure,
            };
            let t = (step + 1) as f64 * dt;
            let g = big_g / rho * setup.womersley_alpha.map_or(1.0, |_| (omega * t).cos());
            let missing = sample_outer_flow(
                &flow,
                h,
                rho,
                [0.0, 0.0, g],
                &ring_probes,
                &ring_normals,
                &zero[..ring.len()],
                &mut outer,
                &mut drive_at_probe,
            );
            if missing > 0 {
                return Err(CouplingError::Mesh {
                    what: format!("{missing} wall-layer probes fell outside the grid"),
                });
            }
            let inputs = LayerInputs {
                normals: &ring_normals,
                curvatures_1_m: &ring_curvatures,
                wall_velocity_m_s: &zero[..ring.len()],
                outer_velocity_m_s: &outer,
                drive_m_s2: &drive_at_probe,
            };
            layer.advance(t, &inputs, &mut wss)?;
            if setup.womersley_alpha.is_some() && step + 1 >= average_from {
                accumulator.sample(t, &wss)?;
            }
        } else if layer.is_none()
            && setup.womersley_alpha.is_some()
            && step + 1 >= average_from
            && (step + 1 - average_from) % 2 == 0
        {
            fluid.viscous_stress_field_pa(&mut stress);
            fluid.pressure_field_pa(&mut pressure);
            let sampler = GridStress {
                grid: &grid,
                stress_pa: &stress,
                pressure_pa: &pressure,
            };
            wall_shear_stress(&sampler, probes, ring, &ring_normals, &mut wss)?;
            accumulator.sample((step + 1) as f64 * dt, &wss)?;
        }
    }
    let mut tawss = vec![0.0; ring.len()];
    let mut osi = vec![0.0; ring.len()];
    accumulator.tawss_pa(&mut tawss);
    accumulator.osi(&mut osi);

    // fields after the last step: the force field still holds that step's
    // IB force, so the reported velocity and stress are consistent with it
    fluid.viscous_stress_field_pa(&mut stress);
    fluid.pressure_field_pa(&mut pressure);
    fluid.velocity_field_m_s(&mut velocity);
    let sampler = GridStress {
        grid: &grid,
        stress_pa: &stress,
        pressure_pa: &pressure,
    };
    // the wall layer's output after the last step stands
    let missing = match layer {
        Some(_) => 0,
        None => wall_shear_stress(&sampler, probes, ring, &ring_normals, &mut wss)?,
    };
    if missing > 0 {
        return Err(CouplingError::Mesh {
            what: format!("{missing} WSS probes fell outside the grid"),
        });
    }
    let analytic = big_g * radius / 2.0;
    let tawss_analytic = setup.womersley_alpha.map_or(f64::NAN, |alpha| {
        2.0 / std::f64::consts::PI * analytic * womersley_wss_ratio(alpha)
    });
    let tawss_probed_analytic = setup.womersley_alpha.map_or(f64::NAN, |alpha| {
        2.0 / std::f64::consts::PI
            * analytic
            * womersley_probed_wss_ratio(alpha, probes.near_m / radius, probes.far_m / radius)
    });
    let mean = wss.iter().map(|w| w[2]).sum::<f64>() / wss.len() as f64;
    let worst = wss
        .iter()
        .map(|w| ((w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt() - analytic).abs() / analytic)
        .fold(0.0, f64::max);
    let wall_area = 2.0 * std::f64::consts::PI * radius * lz;
    let marker_traction = wall.total_wall_force_n()[2] / wall_area;
    // the nodal loads for the structure carry the same total force
    let mut loads = vec![[0.0; 3]; vertices.len()];
    wall.vertex_loads_n(&mut loads);
    let nodal_total: f64 = loads.iter().map(|f| f[2]).sum();
    if (nodal_total - wall.total_wall_force_n()[2]).abs() > 1e-9 * nodal_total.abs() {
        return Err(CouplingError::Mesh {
            what: format!(
                "nodal loads {nodal_total:e} N differ from the marker total {:e} N",
                wall.total_wall_force_n()[2]
            ),
        });
    }
    // the staircase of driven nodes covers driven_area, not pi R^2: the
    // momentum balance gives the marker traction G driven_area / (2 pi R)
    let balance = big_g * driven_area / (2.0 * std::f64::consts::PI * radius);
    // flow rate through the plane k = 0 inside the pipe radius
    let mut q = 0.0;
    for j in 0..nxy {
        for i in 0..nxy {
            let x = grid.position_m([i, j, 0]);
            if (x[0] - centre[0]).powi(2) + (x[1] - centre[1]).powi(2) < radius * radius {
                q += velocity[2 * n + grid.index([i, j, 0])] * h * h;
            }
        }
    }
    // global momentum balance: the drive goes into the immersed wall and,
    // through the counter-flow of the fictitious outer fluid, the box walls
    let drive_total_n = big_g * driven_area * lz;
    let box_force_n = fluid.obstacle_force_n(0)[2];
    let wall_force_n = wall.total_wall_force_n()[2];
    let q_exact = std::f64::consts::PI * big_g * radius.powi(4) / (8.0 * mu);
    Ok(PipeResult {
        radius_m: radius,
        dx_m: h,
        steps,
        wss_analytic_pa: analytic,
        wss_mean_pa: mean,
        wss_worst_vertex_error: worst,
        marker_traction_pa: marker_traction,
        marker_traction_balance_pa: balance,
        drive_n: drive_total_n,
        wall_force_n,
        box_force_n,
        markers: wall.markers.len(),
        retraction_cells,
        ib_time_s: wall.ib_time_s,
        lbm_time_s: lbm_time,
        flow_rate_ratio: q / q_exact,
        tawss_analytic_pa: tawss_analytic,
        tawss_probed_analytic_pa: tawss_probed_analytic,
        tawss_mean_pa: tawss.iter().sum::<f64>() / tawss.len() as f64,
        tawss_worst_vertex_error: tawss
            .iter()
            .map(|t| (t / tawss_analytic - 1.0).abs())
            .fold(0.0, f64::max),
        osi_mean: osi.iter().sum::<f64>() / osi.len() as f64,
        slip_relative: report
            .and_then(|r| r.slip_after_m_s)
            .map_or(f64::NAN, |s| s / u_peak),
        wall_time_s: t0.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn womersley_ratio_limits() {
        // steady limit 1; at alpha = 4 the published |2 J1 / (L J0)|
        assert!((womersley_wss_ratio(1e-3) - 1.0).abs() < 1e-6);
        let big = womersley_wss_ratio(30.0);
        // large alpha: |tau| -> G R / alpha (Stokes layer), ratio 2 / alpha
        assert!((big / (2.0 / 30.0) - 1.0).abs() < 0.05, "{big}");
        // the probes 2.5 h and 3.5 h from the wall of R = 8 h and 24 h read
        // the exact field's amplitude 13.10 % and 0.65 % low (scipy.special.jv,
        // computed independently)
        for (r, expected) in [(8.0, -0.1310), (24.0, -0.0065)] {
            let e =
                womersley_probed_wss_ratio(4.0, 2.5 / r, 3.5 / r) / womersley_wss_ratio(4.0) - 1.0;
            assert!((e - expected).abs() < 5e-4, "R = {r} h: {e}");
        }
        // probes at the wall read the wall
        let at_wall = womersley_probed_wss_ratio(4.0, 1e-7, 2e-7);
        assert!((at_wall / womersley_wss_ratio(4.0) - 1.0).abs() < 1e-5);
    }

    /// The wall layer fed the exact Womersley velocity at the probe (2.5 h
    /// of R = 8 h, inside a Stokes layer of 2.8 h) and the drive gives the
    /// exact wall shear: the model, apart from the fluid.
    #[test]
    fn wall_layer_on_the_exact_womersley_field() {
        use crate::wall_layer::{LayerInputs, WallLayer, WallLayerSettings};
        let (rho, mu, radius, alpha, g0) = (1050.0, 0.0035, 0.004, 4.0, 20.0);
        let nu = mu / rho;
        let omega = alpha * alpha * nu / (radius * radius);
        let d = 2.5 / 8.0 * radius;
        let i32 = (-(0.5f64.sqrt()), 0.5f64.sqrt());
        let lambda = (alpha * i32.0, alpha * i32.1);
        // u_hat(r) = G/(i omega rho) (1 - J0(lambda r/R)/J0(lambda))
        let u_hat = |r: f64| {
            let ratio = cdiv(
                bessel_j(0, (lambda.0 * r / radius, lambda.1 * r / radius)),
                bessel_j(0, lambda),
            );
            cdiv(
                (g0 / rho * (1.0 - ratio.0), -g0 / rho * ratio.1),
                (0.0, omega),
            )
        };
        let uh = u_hat(radius - d);
        let tau_hat = womersley_stress_amplitude(alpha, 1.0);
        let mut layer = WallLayer::new(
            1,
            WallLayerSettings {
                depth_m: d,
                interior_nodes: 32,
                viscosity_pa_s: mu,
                density_kg_m3: rho,
            },
        )
        .unwrap();
        let period = 2.0 * std::f64::consts::PI / omega;
        let steps = 500;
        let mut out = [[0.0; 3]];
        let mut worst = 0.0f64;
        for s in 0..=(4 * steps) {
            let t = s as f64 * period / steps as f64;
            let (c, sn) = ((omega * t).cos(), (omega * t).sin());
            let u = uh.0 * c - uh.1 * sn;
            layer
                .advance(
                    t,
                    &LayerInputs {
                        normals: &[[1.0, 0.0, 0.0]],
                        curvatures_1_m: &[[1.0 / radius, 0.0]],
                        wall_velocity_m_s: &[[0.0; 3]],
                        outer_velocity_m_s: &[[0.0, 0.0, u]],
                        drive_m_s2: &[[0.0, 0.0, g0 / rho * c]],
                    },
                    &mut out,
                )
                .unwrap();
            if s >= 3 * steps {
                let exact = g0 * radius / 2.0 * (tau_hat.0 * c - tau_hat.1 * sn);
                worst = worst.max((out[0][2] - exact).abs());
            }
        }
        let amplitude = g0 * radius / 2.0 * womersley_wss_ratio(alpha);
        eprintln!("worst error {:.3e} of the amplitude", worst / amplitude);
        assert!(worst < 2e-3 * amplitude, "{worst:e} of {amplitude:e}");
    }

    /// TAWSS over a Womersley period (alpha = 4) at R = 8 h, where the
    /// Stokes layer ($\sqrt2 R/\alpha = 2.8h$) is as thin as the
    /// kernel's reach plus the probes' distance: the fluid is checked
    /// against what the exact field gives through the same probes (13.1 %
    /// under the wall value), within 1.5 %; the OSI of a pure oscillation
    /// is 1/2.
    #[test]
    fn immersed_pipe_tawss_over_a_womersley_period_at_r_8h() {
        let r = run(PipeSetup::womersley_quick()).unwrap();
        eprintln!("{r:?}");
        let e = r.tawss_mean_pa / r.tawss_probed_analytic_pa - 1.0;
        assert!(e.abs() < 0.015, "{e} {r:?}");
        assert!((r.osi_mean - 0.5).abs() < 0.01, "{r:?}");
    }

    /// A Stokes layer thinner than the probes' distance (alpha = 8, R = 8 h:
    /// 1.4 h against 2.5 h): the two-probe extrapolation reads the TAWSS
    /// about half (measured -48 %), the boundary-layer model within 3 %
    /// (measured +1.1 %, worst vertex 1.3 %; at alpha = 4 -1.4 %, at
    /// alpha = 12 -1.4 %).
    #[test]
    fn wall_layer_tawss_in_a_stokes_layer_thinner_than_the_probes() {
        let thin = PipeSetup {
            womersley_alpha: Some(8.0),
            ..PipeSetup::womersley_quick()
        };
        let extrapolated = run(thin).unwrap();
        let e = extrapolated.tawss_mean_pa / extrapolated.tawss_analytic_pa - 1.0;
        assert!(e < -0.3, "extrapolated: {e} {extrapolated:?}");
        let layer = run(PipeSetup {
            wss_model: WssModel::BoundaryLayer,
            ..thin
        })
        .unwrap();
        let e = layer.tawss_mean_pa / layer.tawss_analytic_pa - 1.0;
        assert!(e.abs() < 0.03, "boundary layer: {e} {layer:?}");
        assert!(layer.tawss_worst_vertex_error < 0.03, "{layer:?}");
        assert!((layer.osi_mean - 0.5).abs() < 0.02, "{layer:?}");
    }

    /// Steady Poiseuille flow through the boundary-layer model: the layer
    /// carries the pressure-driven parabola in the pipe's curvature, G R / 2
    /// within 3 % (measured -1.4 % at R = 8 h, -0.85 % at 16 h).
    #[test]
    fn wall_layer_wall_shear_of_steady_poiseuille_flow() {
        let r = run(PipeSetup {
            wss_model: WssModel::BoundaryLayer,
            ..PipeSetup::quick()
        })
        .unwrap();
        let e = r.wss_mean_pa / r.wss_analytic_pa - 1.0;
        assert!(e.abs() < 0.03, "{e} {r:?}");
        assert!(r.wss_worst_vertex_error < 0.03, "{r:?}");
    }

    /// The TAWSS regression at a resolution that resolves the Stokes layer
    /// (R = 24 h, layer 8.5 h): mean and every vertex within 3 % of the
    /// analytic $\frac2\pi|\hat\tau_w|$.
    #[test]
    fn immersed_pipe_tawss_within_three_percent_at_r_24h() {
        let r = run(PipeSetup {
            radius_cells: 24.0,
            ..PipeSetup::womersley_quick()
        })
        .unwrap();
        eprintln!("{r:?}");
        let e = r.tawss_mean_pa / r.tawss_analytic_pa - 1.0;
        assert!(e.abs() < 0.03, "{e} {r:?}");
        assert!(r.tawss_worst_vertex_error < 0.03, "{r:?}");
        assert!((r.osi_mean - 0.5).abs() < 0.01, "{r:?}");
    }

    /// The CI check: WSS within 3 % of G R / 2 at R = 8 h, on average and
    /// at every vertex; the marker force satisfies the momentum balance;
    /// with the kernel's retraction the flow rate is Poiseuille's within
    /// 1 % (without it, 0.79: the diffuse wall narrows the pipe by 0.46 h).
    #[test]
    fn immersed_pipe_wall_shear_within_three_percent_at_r_8h() {
        let r = run(PipeSetup::quick()).unwrap();
        eprintln!("{r:?}");
        let mean_error = r.wss_mean_pa / r.wss_analytic_pa - 1.0;
        assert!(mean_error.abs() < 0.03, "{r:?}");
        assert!(r.wss_worst_vertex_error < 0.03, "{r:?}");
        assert!((r.flow_rate_ratio - 1.0).abs() < 0.01, "{r:?}");
        // steady state: the drive leaves through the immersed wall and the
        // box walls, and nowhere else
        let momentum = (r.wall_force_n + r.box_force_n) / r.drive_n - 1.0;
        assert!(momentum.abs() < 0.01, "{momentum} {r:?}");
        assert!(r.slip_relative < 0.01, "{r:?}");
    }

    /// Without the retraction the same pipe carries 21 % less flow: the
    /// retraction is what makes the flow rate right, not the set-up.
    #[test]
    fn unretracted_markers_narrow_the_pipe() {
        let r = run(PipeSetup {
            retraction_cells: Some(0.0),
            ..PipeSetup::quick()
        })
        .unwrap();
        let expected = (1.0 - Kernel::Peskin4.effective_wall_offset_cells() / 8.0).powi(4);
        assert!((r.flow_rate_ratio - expected).abs() < 0.01, "{r:?}");
    }
}
