//! Fluid-only runs: a `physics = "fluid"` case mapped onto `lbm::Fluid`,
//! advanced to `time.end_time_s`, with snapshots every `output.interval_s`.
//!
//! Lattice node (i, j, k) sits at `origin + dx (i, j, k)`; the output grid
//! is cell-centred, so its origin is shifted by -dx/2 to put each output
//! cell centre on its lattice node.

use lbm::boundary::open::Face;
use lbm::geometry::Shape;
use lbm::real::Storage;
use lbm::{Fluid, FluidConfig, LatticeUnits, Operator, PhysicalFluid, TimeStep};

use super::{RunError, RunOptions, RunReport, open_writer};
use crate::case::{
    Arithmetic, BoxFace, Case, Collision, FluidBoundaryKind, InitialFlow, InletProfile,
    ObstacleShape, Precision,
};
use crate::output::{Field, Snapshot, TimeSeries, UniformGrid};
use crate::progress::Progress;

const MM: f64 = 1e-3;

/// The lbm operator of a case's `collision` key.
pub fn operator(c: Collision) -> Operator {
    match c {
        Collision::Bgk => Operator::Bgk,
        Collision::Trt => Operator::Trt,
        Collision::RecursiveRegularized => Operator::RecursiveRegularized,
    }
}

/// The case file's `arithmetic` as the solver's.
pub fn arithmetic(a: Arithmetic) -> lbm::Arithmetic {
    match a {
        Arithmetic::F64 => lbm::Arithmetic::F64,
        Arithmetic::F32 => lbm::Arithmetic::F32,
    }
}

fn face(f: BoxFace) -> Face {
    match f {
        BoxFace::XMin => Face::XMin,
        BoxFace::XMax => Face::XMax,
        BoxFace::YMin => Face::YMin,
        BoxFace::YMax => Face::YMax,
        BoxFace::ZMin => Face::ZMin,
        BoxFace::ZMax => Face::ZMax,
    }
}

/// Lattice units of the `[fluid]` section (SI in, lattice out).
pub fn lattice_units(f: &crate::case::Fluid) -> Result<LatticeUnits, lbm::InputError> {
    LatticeUnits::new(&PhysicalFluid {
        dx_m: f.dx_mm * MM,
        time_step: TimeStep::Seconds(f.dt_s),
        density_kg_m3: f.density_kg_m3,
        viscosity_pa_s: f.viscosity_pa_s,
        velocity_scale_m_s: f.velocity_scale_m_s,
    })
}

/// The lattice refusals of a case (tau below the operator's limit, Mach
/// above 0.1, a grid larger than the available memory), with their fixes.
pub fn check(f: &crate::case::Fluid) -> Result<Option<lbm::units::CaseCheck>, lbm::InputError> {
    let units = lattice_units(f)?;
    let Some(cells) = f.cells else {
        return Ok(None);
    };
    let dims = cells.map(|n| n.max(1) as usize);
    let bytes = match f.precision {
        Precision::F32 => 4,
        Precision::F64 => 8,
    };
    let available = lbm::units::available_memory_bytes().unwrap_or(u64::MAX);
    lbm::units::check_case(
        &units,
        operator(f.collision),
        dims,
        bytes,
        f.wale_cw > 0.0,
        false,
        available,
    )
    .map(Some)
}

/// Run a fluid-only case in the precision it asks for.
pub fn run(case: &Case, opts: &RunOptions) -> Result<RunReport, RunError> {
    let f = case
        .file
        .fluid
        .as_ref()
        .ok_or_else(|| RunError::Failed("no [fluid] section".into()))?;
    match f.precision {
        Precision::F32 => run_typed::<f32>(case, opts),
        Precision::F64 => run_typed::<f64>(case, opts),
    }
}

fn lbm_err(e: impl std::fmt::Display) -> RunError {
    RunError::Failed(format!("fluid: {e}"))
}

fn build<T: Storage>(case: &Case) -> Result<(Fluid<T>, Vec<String>), RunError> {
    let f = case.file.fluid.as_ref().expect("checked");
    let units = lattice_units(f).map_err(lbm_err)?;
    let dims = f.cells.expect("validated").map(|n| n as usize);
    let periodic = f.periodic.unwrap_or([false; 3]);
    let cfg = FluidConfig {
        dims,
        periodic,
        operator: operator(f.collision),
        arithmetic: arithmetic(f.arithmetic),
        wale_cw: (f.wale_cw > 0.0).then_some(f.wale_cw),
        units,
        origin_m: f.origin_mm.unwrap_or([0.0; 3]).map(|x| x * MM),
        force_field: false,
        fault_check_interval: f.fault_check_interval as u64,
        runaway_speed_lattice: 0.5,
    };
    let mut fluid = Fluid::<T>::new(&cfg).map_err(lbm_err)?;
    fluid.close_non_periodic_faces();
    // Obstacle 0 is the domain walls; named obstacles follow in case order.
    let mut obstacle_names = vec!["walls".to_string()];
    let dx = units.dx_m;
    let origin = cfg.origin_m;
    let hi = |a: usize| origin[a] + dx * (dims[a] as f64 - 1.0);
    for b in &f.boundaries {
        let fc = face(b.face);
        match b.kind {
            FluidBoundaryKind::VelocityInlet => {
                let u = b.velocity_m_s.expect("validated");
                let (axis, _) = fc.axis_side();
                let parabolic = b.profile == Some(InletProfile::Parabolic);
                // Parabolic over each non-periodic transverse axis, zero on
                // the wall nodes (half-way walls lie half a cell outside the
                // first fluid node, so the profile spans the walls' planes).
                let transverse: Vec<usize> =
                    (0..3).filter(|&a| a != axis && !periodic[a]).collect();
                let profile = move |x: [f64; 3]| {
                    let mut s = 1.0;
                    if parabolic {
                        for &a in &transverse {
                            let lo = origin[a] + 0.5 * dx;
                            let w = hi(a) - 0.5 * dx - lo;
                            let e = ((x[a] - lo) / w).clamp(0.0, 1.0);
                            s *= 4.0 * e * (1.0 - e);
                        }
                    }
                    u.map(|v| v * s)
                };
                fluid.add_velocity_boundary(fc, profile).map_err(lbm_err)?;
            }
            FluidBoundaryKind::PressureOutlet => {
                fluid
                    .add_pressure_boundary(fc, b.pressure_pa.expect("validated"))
                    .map_err(lbm_err)?;
            }
            FluidBoundaryKind::MovingWall => {
                let (axis, high) = fc.axis_side();
                let mut min = [origin[0] - dx, origin[1] - dx, origin[2] - dx];
                let mut max = [hi(0) + dx, hi(1) + dx, hi(2) + dx];
                // The layer of wall nodes on this face.
                if high {
                    min[axis] = hi(axis) - 0.5 * dx;
                } else {
                    max[axis] = origin[axis] + 0.5 * dx;
                }
                let shape = Shape::Cuboid { min, max };
                fluid
                    .add_obstacle(&shape, b.velocity_m_s.expect("validated"))
                    .map_err(lbm_err)?;
                obstacle_names.push(format!("wall_{:?}", b.face).to_lowercase());
            }
        }
    }
    for o in &f.obstacles {
        let mm3 = |v: Option<[f64; 3]>| v.unwrap_or([0.0; 3]).map(|x| x * MM);
        let shape = match o.shape {
            ObstacleShape::Sphere => Shape::Sphere {
                centre: mm3(o.centre_mm),
                radius: o.radius_mm.unwrap_or(0.0) * MM,
            },
            ObstacleShape::Cylinder => Shape::Cylinder {
                point: mm3(o.centre_mm),
                axis: o.axis.unwrap_or([0.0, 0.0, 1.0]),
                radius: o.radius_mm.unwrap_or(0.0) * MM,
                half_length: o.length_mm.map(|l| 0.5 * l * MM),
            },
            ObstacleShape::Box => Shape::Cuboid {
                min: mm3(o.min_mm),
                max: mm3(o.max_mm),
            },
            ObstacleShape::Stl => {
                let path = case
                    .base_dir
                    .join(o.stl_file.as_deref().unwrap_or_default());
                let bytes = std::fs::read(&path).map_err(|e| {
                    RunError::Failed(format!(
                        "obstacle {:?}: cannot read {}: {e}",
                        o.name,
                        path.display()
                    ))
                })?;
                let mesh = super::stl::read_stl(&bytes, MM).map_err(|e| {
                    RunError::Failed(format!("obstacle {:?}: {}: {e}", o.name, path.display()))
                })?;
                Shape::Mesh(mesh)
            }
        };
        fluid
            .add_obstacle(&shape, o.velocity_m_s.unwrap_or([0.0; 3]))
            .map_err(lbm_err)?;
        obstacle_names.push(o.name.clone());
    }
    fluid.finalize_geometry().map_err(lbm_err)?;
    let rho = f.density_kg_m3;
    match f.initial {
        InitialFlow::Rest => fluid.initialise(|_| (1.0, [0.0; 3])),
        InitialFlow::TaylorGreen => {
            // u = U sin(kx) cos(ky), v = -U cos(kx) sin(ky), w = 0,
            // p = rho U^2 / 4 (cos 2kx + cos 2ky), on a box of 2 pi / k.
            let l = [0, 1].map(|a| dims[a] as f64 * dx);
            let amp = f.velocity_scale_m_s;
            let p_scale = units.pressure_pa();
            fluid.initialise(move |x| {
                let (kx, ky) = (
                    2.0 * std::f64::consts::PI / l[0],
                    2.0 * std::f64::consts::PI / l[1],
                );
                let (ax, ay) = ((x[0] - origin[0]) * kx, (x[1] - origin[1]) * ky);
                let u = [amp * ax.sin() * ay.cos(), -amp * ax.cos() * ay.sin(), 0.0];
                let p = 0.25 * rho * amp * amp * ((2.0 * ax).cos() + (2.0 * ay).cos());
                // Lattice density from the pressure: rho = 1 + p / c_s^2.
                (1.0 + 3.0 * p / p_scale, u)
            });
        }
    }
    if let Some(b) = f.body_force_n_m3 {
        fluid.set_uniform_force_density(b);
    }
    Ok((fluid, obstacle_names))
}

/// Cell-centred output fields, item-major, in SI.
fn fluid_snapshot<T: Storage>(fluid: &Fluid<T>, time_s: f64, scratch: &mut Vec<f64>) -> Snapshot {
    let n = fluid.cells();
    let dims = fluid.dims();
    let units = fluid.units();
    let dx = units.dx_m;
    let origin = fluid.position_m([0, 0, 0]).map(|x| x - 0.5 * dx);
    let interleave = |blocks: &[f64], comps: usize, order: &[usize]| -> Vec<f64> {
        let mut out = vec![0.0; n * comps];
        for c in 0..n {
            for (k, &src) in order.iter().enumerate() {
                out[c * comps + k] = blocks[src * n + c];
            }
        }
        out
    };
    scratch.resize(6 * n, 0.0);
    fluid.velocity_field_m_s(&mut scratch[..3 * n]);
    let velocity = interleave(&scratch[..3 * n], 3, &[0, 1, 2]);
    fluid.pressure_field_pa(&mut scratch[..n]);
    let pressure = scratch[..n].to_vec();
    fluid.eddy_viscosity_field_m2_s(&mut scratch[..n]);
    let nu_t = scratch[..n].to_vec();
    // lbm orders the stress xx yy zz xy xz yz; the files use xx yy zz xy yz xz.
    fluid.viscous_stress_field_pa(&mut scratch[..6 * n]);
    let stress = interleave(&scratch[..6 * n], 6, &[0, 1, 2, 3, 5, 4]);
    let solid: Vec<f64> = (0..n)
        .map(|c| if fluid.is_solid(c) { 1.0 } else { 0.0 })
        .collect();
    Snapshot {
        time_s,
        fluid: Some(UniformGrid {
            origin_m: origin,
            spacing_m: [dx; 3],
            cells: dims,
            cell_fields: vec![
                Field::vector("velocity", "m/s", velocity),
                Field::scalar("pressure", "Pa", pressure),
                Field::scalar("eddy_viscosity", "m2/s", nu_t),
                Field::symmetric_tensor("viscous_stress", "Pa", stress),
                Field::scalar("solid", "1", solid),
            ],
        }),
        ..Default::default()
    }
}

/// The state of the last passed fault check (density and velocity only),
/// as a snapshot, or `None` before the first check.
fn last_good_snapshot<T: Storage>(fluid: &Fluid<T>, dt: f64) -> Option<Snapshot> {
    let good = fluid.last_good_snapshot();
    let n = fluid.cells();
    if good.density.len() != n || good.velocity.len() != 3 * n {
        return None;
    }
    let u = fluid.units();
    let (vs, ps) = (u.velocity_m_s(), u.pressure_pa());
    let mut velocity = vec![0.0; 3 * n];
    for c in 0..n {
        for a in 0..3 {
            velocity[3 * c + a] = good.velocity[a * n + c].to_f64() * vs;
        }
    }
    let pressure = good
        .density
        .iter()
        .map(|r| (r.to_f64() - 1.0) / 3.0 * ps)
        .collect::<Vec<f64>>();
    let dx = u.dx_m;
    Some(Snapshot {
        time_s: good.step as f64 * dt,
        fluid: Some(UniformGrid {
            origin_m: fluid.position_m([0, 0, 0]).map(|x| x - 0.5 * dx),
            spacing_m: [dx; 3],
            cells: fluid.dims(),
            cell_fields: vec![
                Field::vector("velocity", "m/s", velocity),
                Field::scalar("pressure", "Pa", pressure),
            ],
        }),
        ..Default::default()
    })
}

/// Largest fluid speed [m/s].
fn max_speed<T: Storage>(fluid: &Fluid<T>) -> f64 {
    let s = fluid.units().velocity_m_s();
    (0..fluid.cells())
        .filter(|&c| !fluid.is_solid(c))
        .map(|c| {
            let u = fluid.density_velocity_lattice(c).1;
            (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt() * s
        })
        .fold(0.0, f64::max)
}

fn run_typed<T: Storage>(case: &Case, opts: &RunOptions) -> Result<RunReport, RunError> {
    let f = case.file.fluid.as_ref().expect("checked");
    let end = case
        .file
        .time
        .as_ref()
        .map(|t| t.end_time_s)
        .expect("validated: fluid needs [time]");
    let dt = f.dt_s;
    let steps = (end / dt).round().max(1.0) as u64;
    let interval = case
        .file
        .output
        .as_ref()
        .map(|o| o.interval_s)
        .unwrap_or(end);
    let every = ((interval / dt).round() as u64).clamp(1, steps);
    let (mut fluid, names) = build::<T>(case)?;
    let mut writer = open_writer(case)?;
    let mut columns: Vec<(String, &str)> = vec![
        ("time_s".into(), "s"),
        ("kinetic_energy_j".into(), "J"),
        ("mass_kg".into(), "kg"),
    ];
    for name in &names {
        for a in ["x", "y", "z"] {
            columns.push((format!("force_{name}_{a}_n"), "N"));
        }
    }
    let mut series = TimeSeries::new(columns.iter().map(|(n, u)| (n.as_str(), *u)));
    let u = *fluid.units();
    let cell_volume = u.dx_m.powi(3);
    let energy_scale = u.density_kg_m3 * cell_volume * (u.dx_m / u.dt_s).powi(2);
    let mass_scale = u.density_kg_m3 * cell_volume;
    let mut row = Vec::with_capacity(3 + 3 * names.len());
    let mut record = |fluid: &Fluid<T>, series: &mut TimeSeries| {
        row.clear();
        row.push(fluid.time_step() as f64 * dt);
        row.push(fluid.kinetic_energy_lattice() * energy_scale);
        row.push(fluid.total_mass_lattice() * mass_scale);
        for id in 0..names.len() {
            row.extend(fluid.obstacle_force_n(id));
        }
        let _ = series.push_row(&row);
    };
    let mut scratch = Vec::new();
    let write = |w: &mut crate::output::OutputWriter, fl: &Fluid<T>, s: &mut Vec<f64>| {
        w.write_snapshot(&fluid_snapshot(fl, fl.time_step() as f64 * dt, s))
            .map(|_| ())
            .map_err(|e| RunError::Failed(format!("output: {e}")))
    };
    write(&mut writer, &fluid, &mut scratch)?;
    record(&fluid, &mut series);
    if !opts.quiet && !opts.json {
        eprintln!(
            "fluid: {} x {} x {} nodes ({} fluid), tau = {:.6}, Ma = {:.4}, {} steps of {:.3e} s",
            fluid.dims()[0],
            fluid.dims()[1],
            fluid.dims()[2],
            fluid.fluid_cells(),
            u.tau(),
            u.mach(),
            steps,
            dt
        );
    }
    let progress = Progress::new(steps, end, !opts.quiet && !opts.json);
    let start = std::time::Instant::now();
    let mut done = 0u64;
    while done < steps {
        let chunk = every.min(steps - done);
        if let Err(e) = fluid.run(chunk) {
            progress.finish();
            // Keep the last state that passed the fault check.
            let good = fluid.last_good_snapshot();
            let on_disk = writer
                .snapshots()
                .last()
                .map(|(t, p)| (t, p.display().to_string()));
            let note = match (last_good_snapshot(&fluid, dt), on_disk) {
                (Some(snap), Some((t, p))) if snap.time_s <= t => {
                    format!("the last good state is the last snapshot on disk, {p}")
                }
                (Some(snap), _) => match writer.write_snapshot(&snap) {
                    Ok(p) => format!(
                        "the last good state (step {}) is in {}",
                        good.step,
                        p.display()
                    ),
                    Err(w) => format!("the last good state could not be written: {w}"),
                },
                (None, _) => "no state passed a fault check before the failure".to_string(),
            };
            let _ = writer.write_time_series(&series);
            return Err(RunError::Failed(format!(
                "fluid run went unstable: {e}. Likely cause: under-resolved flow or tau too close to 1/2 for operator `{}`; refine dx, lower dt or use collision = \"recursive_regularized\". {note}",
                fluid.operator().name()
            )));
        }
        done += chunk;
        record(&fluid, &mut series);
        write(&mut writer, &fluid, &mut scratch)?;
        writer
            .write_time_series(&series)
            .map_err(|e| RunError::Failed(format!("output: {e}")))?;
        progress.update(done, done as f64 * dt);
    }
    progress.finish();
    let wall = start.elapsed().as_secs_f64();
    let mut figures = vec![
        ("steps".to_string(), steps as f64),
        ("wall_time_s".to_string(), wall),
        (
            "mlups".to_string(),
            fluid.fluid_cells() as f64 * steps as f64 / wall.max(1e-9) / 1e6,
        ),
        (
            "kinetic_energy_final_j".to_string(),
            fluid.kinetic_energy_lattice() * energy_scale,
        ),
        ("max_speed_m_s".to_string(), max_speed(&fluid)),
    ];
    for (id, name) in names.iter().enumerate().skip(1) {
        let fo = fluid.obstacle_force_n(id);
        for (a, v) in ["x", "y", "z"].iter().zip(fo) {
            figures.push((format!("force_{name}_{a}_n"), v));
        }
    }
    Ok(RunReport {
        case: case.file.case.name.clone(),
        output_dir: writer.run_dir().display().to_string(),
        figures,
    })
}
