//! Systolic FSI runs: a `physics = "fsi"` case mapped onto
//! [`coupling::systole::Systole`] (units converted to SI here, once),
//! advanced to `time.end_time_s`, with HDF5 snapshots every
//! `output.interval_s`, the time series, the summary and the plots.
//!
//! The myocardium comes from the same mapping as the structural cases
//! ([`super::myocardium::design`]); its cavity condition is the fluid, so
//! the design's cavity mode is ignored.

use coupling::aortic::{AorticLoad, SystolicWaveform, TabulatedWaveform, Windkessel};
use coupling::delta::Kernel;
use coupling::fsi::{Acceleration as Accel, CouplingSettings};
use coupling::systole::{FluidParameters, Systole, SystoleRestart, SystoleSetup};
use coupling::valve::OutletShape;
use fe::myocardium::CavityMode as FeCavity;
use lbm::real::Storage;

use super::{RunError, RunOptions, RunReport, open_writer};
use crate::case::{
    Acceleration, AorticKind, Case, CaseFile, Coupling, DeltaKernel, OutletKind, Precision,
};
use crate::output::restart::{
    RESTART_FILE, RESTART_FORMAT, RESTART_VERSION, RestartFile, RestartHeader, write_restart,
};
use crate::output::{Field, Particles, Snapshot, Surface, TimeSeries, UniformGrid};
use crate::progress::Progress;
use crate::units::{ML_M3, MMHG_PA};

const MM: f64 = 1e-3;
/// Pa s/m^3 per mmHg s/mL.
const PA_S_M3_PER_MMHG_S_ML: f64 = MMHG_PA / ML_M3;

fn missing(key: &str) -> RunError {
    RunError::Failed(format!("fsi case: [{key}] is required"))
}

/// The delta kernel a case names.
pub fn delta_kernel(k: DeltaKernel) -> Kernel {
    match k {
        DeltaKernel::Peskin4 => Kernel::Peskin4,
        DeltaKernel::Roma3 => Kernel::Roma3,
    }
}

/// `coupling.marker_retraction_cells`, or the kernel's effective wall
/// offset when absent [lattice spacings].
pub fn marker_retraction_cells(c: &Coupling) -> f64 {
    c.marker_retraction_cells
        .unwrap_or(delta_kernel(c.kernel).effective_wall_offset_cells())
}

/// The SI set-up of a case.
pub fn setup(case: &Case) -> Result<SystoleSetup, RunError> {
    let c: &CaseFile = &case.file;
    let (mut design, _) = super::myocardium::design(c)?;
    design.cavity = FeCavity::NoLoad;
    let built = design
        .build()
        .map_err(|e| RunError::Failed(format!("myocardium: {e}")))?;
    let f = c.fluid.as_ref().ok_or_else(|| missing("fluid"))?;
    let cp = c.coupling.as_ref().ok_or_else(|| missing("coupling"))?;
    let time = c.time.as_ref().ok_or_else(|| missing("time"))?;
    let shape = design.shape;
    let z_cap = built.z_cap_m;
    let outlet = match c.outlet.as_ref().map(|o| o.kind) {
        None | Some(OutletKind::WholeCap) => OutletShape::WholeCap,
        Some(OutletKind::Orifice) => {
            let o = c.outlet.as_ref().expect("some");
            let off = o.orifice_offset_mm.unwrap_or([0.0, 0.0]);
            OutletShape::Orifice {
                centre_m: [off[0] * MM, off[1] * MM, z_cap],
                diameter_m: o.orifice_diameter_mm.unwrap_or(f64::NAN) * MM,
            }
        }
    };
    let aortic = match c.aortic.as_ref() {
        None => AorticLoad::default(),
        Some(a) => match a.kind {
            AorticKind::Builtin => AorticLoad::Waveform(SystolicWaveform::default()),
            AorticKind::Waveform => {
                let file = a.waveform_csv.as_deref().unwrap_or_default();
                let path = case.base_dir.join(file);
                let text = std::fs::read_to_string(&path).map_err(|e| {
                    RunError::Failed(format!(
                        "aortic.waveform_csv = {file:?}: cannot read {}: {e}",
                        path.display()
                    ))
                })?;
                AorticLoad::Table(TabulatedWaveform::from_csv(&text).map_err(|e| {
                    RunError::Failed(format!("aortic.waveform_csv = {file:?}: {e}"))
                })?)
            }
            AorticKind::Windkessel => {
                let mut w =
                    Windkessel::reference(a.initial_pressure_mmhg.unwrap_or(80.0) * MMHG_PA);
                if let Some(v) = a.proximal_resistance_mmhg_s_per_ml {
                    w.proximal_resistance_pa_s_m3 = v * PA_S_M3_PER_MMHG_S_ML;
                }
                if let Some(v) = a.compliance_ml_per_mmhg {
                    w.compliance_m3_pa = v * ML_M3 / MMHG_PA;
                }
                if let Some(v) = a.distal_resistance_mmhg_s_per_ml {
                    w.distal_resistance_pa_s_m3 = v * PA_S_M3_PER_MMHG_S_ML;
                }
                w.validate()
                    .map_err(|e| RunError::Failed(format!("aortic: {e}")))?;
                AorticLoad::Windkessel(w)
            }
        },
    };
    let acceleration = match cp.acceleration {
        Acceleration::Aitken => Accel::Aitken { omega0: 0.3 },
        Acceleration::IqnIls => Accel::IqnIls {
            columns: 10,
            omega0: 0.5,
        },
    };
    let particles = c.particles.as_ref();
    let dx = f.dx_mm * MM;
    Ok(SystoleSetup {
        structure: built.model,
        markers: built.markers,
        endocardium: "endo".into(),
        z_cap_m: z_cap,
        cavity_radius_m: shape.outer_radius_m - shape.wall_thickness_m,
        cavity_depth_m: shape.base_to_apex_m - shape.wall_thickness_m,
        fluid: FluidParameters {
            dx_m: dx,
            dt_s: f.dt_s,
            density_kg_m3: f.density_kg_m3,
            viscosity_pa_s: f.viscosity_pa_s,
            velocity_scale_m_s: f.velocity_scale_m_s,
            operator: super::fluid::operator(f.collision),
            arithmetic: super::fluid::arithmetic(f.arithmetic),
            wale_cw: (f.wale_cw > 0.0).then_some(f.wale_cw),
        },
        kernel: delta_kernel(cp.kernel),
        marker_retraction_m: marker_retraction_cells(cp) * dx,
        forcing_iterations: cp.multi_direct_iterations.max(1) as usize,
        forcing_warm_start: cp.forcing_warm_start,
        coupling: CouplingSettings {
            acceleration,
            tolerance: cp.interface_tolerance,
            max_iterations: cp.max_sub_iterations.max(1) as usize,
            velocity_scale_m_s: 1e-3,
            extrapolate: true,
        },
        structural_damping_per_s: 0.0,
        wall_mass_rescaling: cp.wall_mass_rescaling,
        outlet,
        aortic,
        particles: particles.map_or(100_000, |p| p.count.max(1) as usize),
        low_velocity_threshold_m_s: particles.map_or(0.2, |p| p.low_velocity_threshold_m_s),
        end_time_s: time.end_time_s,
        ramp_time_s: time.ramp_time_s.unwrap_or(time.end_time_s),
        activation: 1.0,
        tawss_threshold_pa: c.metrics.as_ref().map_or(0.2, |m| m.tawss_threshold_pa),
        wss_model: match c.metrics.as_ref().map(|m| m.wss_model).unwrap_or_default() {
            crate::case::schema::WssModelChoice::BoundaryLayer => {
                coupling::wss::WssModel::BoundaryLayer
            }
            crate::case::schema::WssModelChoice::Extrapolated => {
                coupling::wss::WssModel::Extrapolated
            }
        },
        sample_interval_steps: 10,
        valve_dwell_s: 2e-3,
        valve_opening_time_s: c
            .outlet
            .as_ref()
            .and_then(|o| o.valve_opening_time_ms)
            .map_or(coupling::valve::DEFAULT_OPENING_TIME_S, |t| t * 1e-3),
        exterior_follows_lv: cp.exterior_pressure == crate::case::ExteriorPressure::Lv,
        margin_cells: f.margin_cells.max(0) as usize,
    })
}

/// Run an FSI case in the precision it asks for.
pub fn run(case: &Case, opts: &RunOptions) -> Result<RunReport, RunError> {
    let s = setup(case)?;
    match case.file.fluid.as_ref().map(|f| f.precision) {
        Some(Precision::F32) => run_typed::<f32>(case, s, opts),
        _ => run_typed::<f64>(case, s, opts),
    }
}

fn fail(e: coupling::CouplingError) -> RunError {
    RunError::Failed(e.to_string())
}

fn out_err(e: crate::output::OutputError) -> RunError {
    RunError::Failed(format!("output: {e}"))
}

fn series_of(s: &coupling::metrics::TimeSeries, lvf: &[(f64, f64)]) -> TimeSeries {
    let mut t = TimeSeries::new([
        ("time_s", "s"),
        ("lv_pressure_mmhg", "mmHg"),
        ("aortic_pressure_mmhg", "mmHg"),
        ("lv_volume_ml", "mL"),
        ("outflow_ml_s", "mL/s"),
        ("valve_open", "1"),
        ("valve_open_area", "1"),
        ("rotation_deg", "deg"),
        ("low_velocity_fraction", "1"),
    ]);
    for (k, x) in s.samples.iter().enumerate() {
        // the first sample (t = 0) has no particle sample
        let f = if k == 0 {
            f64::NAN
        } else {
            lvf.get(k - 1).map_or(f64::NAN, |v| v.1)
        };
        let _ = t.push_row(&[
            x.time_s,
            x.lv_pressure_pa / MMHG_PA,
            x.aortic_pressure_pa / MMHG_PA,
            x.lv_volume_m3 / ML_M3,
            x.outflow_m3_s / ML_M3,
            x.valve_open as u8 as f64,
            x.valve_open_area,
            x.rotation_rad.to_degrees(),
            if f.is_finite() { f } else { 0.0 },
        ]);
    }
    t
}

/// A snapshot of the whole state: fluid grid, wall mesh, endocardium, particles.
fn snapshot<T: Storage>(s: &Systole<T>) -> Snapshot {
    let g = s.grid();
    let n = s.fluid.cells();
    let mut u = vec![0.0; 3 * n];
    s.fluid.velocity_field_m_s(&mut u);
    let interleave = |b: &[f64]| -> Vec<f64> {
        let mut v = vec![0.0; b.len()];
        for c in 0..n {
            for a in 0..3 {
                v[3 * c + a] = b[a * n + c];
            }
        }
        v
    };
    let mut p = vec![0.0; n];
    s.fluid.pressure_field_pa(&mut p);
    let mut nut = vec![0.0; n];
    s.fluid.eddy_viscosity_field_m2_s(&mut nut);
    let fluid = UniformGrid {
        origin_m: g.origin_m.map(|o| o - 0.5 * g.dx_m),
        spacing_m: [g.dx_m; 3],
        cells: g.dims,
        cell_fields: vec![
            Field::vector("velocity", "m/s", interleave(&u)),
            Field::scalar("pressure", "Pa", p),
            Field::scalar("eddy_viscosity", "m2/s", nut),
        ],
    };
    let positions = s.structure.positions().to_vec();
    let solid = super::structure::solid_snapshot(&s.structure.model, &positions, None);
    let wss: Vec<f64> = s.wss_pa.iter().flat_map(|w| w.iter().copied()).collect();
    let surface = Surface {
        name: "endocardium".into(),
        vertices_m: s.surface_positions().to_vec(),
        triangles: s.triangles.clone(),
        vertex_fields: vec![
            Field::vector("wss", "Pa", wss),
            Field::scalar("tawss", "Pa", s.tawss_pa()),
            Field::scalar("osi", "1", s.osi()),
        ],
        face_fields: vec![],
    };
    let particles = Particles {
        positions_m: s.tracers.position_m.clone(),
        velocities_m_s: vec![[0.0; 3]; s.tracers.position_m.len()],
        alive: s
            .tracers
            .state
            .iter()
            .map(|st| *st == coupling::particles::ParticleState::Active)
            .collect(),
    };
    Snapshot {
        time_s: s.time_s,
        fluid: Some(fluid),
        solid: Some(solid),
        surfaces: vec![surface],
        particles: Some(particles),
    }
}

fn run_typed<T: Storage>(
    case: &Case,
    setup: SystoleSetup,
    opts: &RunOptions,
) -> Result<RunReport, RunError> {
    let start = std::time::Instant::now();
    let interval = case
        .file
        .output
        .as_ref()
        .map(|o| o.interval_s)
        .unwrap_or(setup.end_time_s);
    // Ctrl-C, SIGTERM or SIGHUP (a shutdown, a job scheduler) end the run at
    // the end of the current step with its restart file written, as
    // --stop-after-min does; a second signal while it is written is ignored
    let interrupt = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    {
        let flag = interrupt.clone();
        if let Err(e) =
            ctrlc::set_handler(move || flag.store(true, std::sync::atomic::Ordering::Relaxed))
            && !opts.quiet
        {
            eprintln!(
                "warning: no signal handler ({e}): an interrupt will not write a restart file"
            );
        }
    }
    let mut sys: Systole<T> = Systole::new(setup).map_err(fail)?;
    let (mut writer, wall_before_s) = if opts.resume {
        resume_from_restart(case, &mut sys)?
    } else {
        let mut w = open_writer(case)?;
        w.write_snapshot(&snapshot(&sys)).map_err(out_err)?;
        (w, 0.0)
    };
    let restart_every_s = 60.0
        * case
            .file
            .output
            .as_ref()
            .map_or(15.0, |o| o.restart_interval_min);
    let mut last_restart = std::time::Instant::now();
    let steps = sys.total_steps();
    let every = ((interval / sys.dt_s()).round() as u64).clamp(1, steps.max(1));
    let talk = !opts.quiet && !opts.json;
    if talk {
        let d = sys.grid().dims;
        let u = sys.layout.units;
        eprintln!(
            "fsi: fluid {} x {} x {} nodes, tau = {:.6}, Ma = {:.4}; wall {} surface nodes, {} \
             markers; structure dt {:.2e} s; {} particles; {} steps of {:.2e} s",
            d[0],
            d[1],
            d[2],
            u.tau(),
            u.mach(),
            sys.surface_nodes.len(),
            sys.wall.markers.len(),
            sys.structure.dt_s,
            sys.tracers.position_m.len(),
            steps,
            sys.dt_s()
        );
    }
    if talk && opts.resume {
        eprintln!(
            "fsi: resumed at step {} (t = {:.5} s) from {}",
            sys.steps,
            sys.time_s,
            writer.run_dir().join(RESTART_FILE).display()
        );
    }
    let progress = Progress::new(steps, sys.setup.end_time_s, talk);
    while sys.steps < steps {
        if let Err(e) = sys.step() {
            progress.finish();
            let _ = writer.write_time_series(&series_of(&sys.series, &sys.low_velocity_series));
            let kept = writer
                .snapshots()
                .last()
                .map_or("none".to_string(), |(t, p)| {
                    format!("{} (t = {t:.4} s)", p.display())
                });
            return Err(RunError::Failed(format!(
                "fsi run stopped at step {} (t = {:.5} s): {e}. The last good snapshot is {kept}.",
                sys.steps + 1,
                sys.time_s,
            )));
        }
        if sys.steps.is_multiple_of(every) || sys.steps == steps {
            writer.write_snapshot(&snapshot(&sys)).map_err(out_err)?;
            writer
                .write_time_series(&series_of(&sys.series, &sys.low_velocity_series))
                .map_err(out_err)?;
        }
        let interrupted = interrupt.load(std::sync::atomic::Ordering::Relaxed);
        if sys.steps < steps
            && (interrupted
                || opts
                    .stop_after_s
                    .is_some_and(|l| start.elapsed().as_secs_f64() >= l))
        {
            progress.finish();
            let wall = wall_before_s + start.elapsed().as_secs_f64();
            let restart = write_restart_file(case, &sys, &writer, wall)?;
            return Err(RunError::Stopped {
                time_s: sys.time_s,
                steps: sys.steps,
                restart: restart.display().to_string(),
            });
        }
        if restart_every_s > 0.0
            && sys.steps < steps
            && last_restart.elapsed().as_secs_f64() >= restart_every_s
        {
            // a failed restart write (a full disk) costs only the ability
            // to resume from here: the run goes on, and says so
            let wall = wall_before_s + start.elapsed().as_secs_f64();
            if let Err(e) = write_restart_file(case, &sys, &writer, wall)
                && !opts.quiet
            {
                eprintln!(
                    "warning: step {}: restart file not written ({e}); the run continues",
                    sys.steps
                );
            }
            last_restart = std::time::Instant::now();
        }
        if let Some(l) = sys.last
            && (sys.steps.is_multiple_of(50) || sys.steps == steps)
        {
            progress.update(sys.steps, l.time_s);
            if talk && std::env::var_os("SYSTOLE_TRACE").is_some() {
                let area: f64 = sys.surface_vertex_areas().iter().sum();
                eprintln!(
                    "t {:.4} it {} res {:.1e} valve {:?} LVP {:.1} AoP {:.1} mmHg V {:.2} mL Q {:.2} mL/s rot {:.2} pext {:.1} mmHg A {:.2} cm2",
                    l.time_s,
                    l.coupling.iterations,
                    l.coupling.residual,
                    l.valve,
                    l.lv_pressure_pa / MMHG_PA,
                    l.aortic_pressure_pa / MMHG_PA,
                    l.lv_volume_m3 / ML_M3,
                    l.outflow_m3_s / ML_M3,
                    sys.rotation_deg().0,
                    sys.exterior_pressure_pa / MMHG_PA,
                    area * 1e4
                );
            }
        }
    }
    progress.finish();
    let wall = wall_before_s + start.elapsed().as_secs_f64();
    remove_restart_file(writer.run_dir())?;
    let summary = sys.series.summary();
    let mut figures: Vec<(String, f64)> = Vec::new();
    if let Some(m) = summary {
        figures.extend([
            (
                "ejection_fraction_volume_pct".into(),
                100.0 * m.ejection_fraction_volume,
            ),
            (
                "ejection_fraction_outflow_pct".into(),
                100.0 * m.ejection_fraction_outflow,
            ),
            ("leakage_relative_pct".into(), 100.0 * m.leakage_relative),
            (
                "ejection_fraction_outflow_sampled_pct".into(),
                100.0 * sampled_ejection_m3(&sys.series) / m.end_diastolic_volume_m3,
            ),
            (
                "end_diastolic_volume_ml".into(),
                m.end_diastolic_volume_m3 / ML_M3,
            ),
            (
                "end_systolic_volume_ml".into(),
                m.end_systolic_volume_m3 / ML_M3,
            ),
            (
                "peak_lv_pressure_mmhg".into(),
                m.peak_lv_pressure_pa / MMHG_PA,
            ),
            (
                "isovolumetric_volume_change_pct".into(),
                100.0 * m.isovolumetric_volume_change,
            ),
        ]);
    }
    if let (Some(m), Some(last)) = (summary, sys.last) {
        // the lattice fluid is compressible (K = rho c_s^2, 2.2 MPa here
        // against blood's 2.2 GPa): at the end it holds V p / K more than
        // at p = 0, volume the wall displaced that did not leave
        let bulk_pa = lbm::lattice::CS2 * sys.layout.units.pressure_pa();
        let stored = last.lv_volume_m3 * last.lv_pressure_pa / bulk_pa;
        let ef_q = m.ejection_fraction_outflow + stored / m.end_diastolic_volume_m3;
        let ef_v = m.ejection_fraction_volume;
        figures.extend([
            ("compression_volume_ml".into(), stored / ML_M3),
            (
                "leakage_compression_corrected_pct".into(),
                100.0 * (ef_v - ef_q).abs() / ef_v,
            ),
        ]);
    }
    let (rot, rot_sd) = sys.rotation_deg();
    let tawss_quartiles = {
        let (tawss, areas) = (sys.tawss_pa(), sys.surface_vertex_areas());
        [0.25, 0.5, 0.75].map(|q| coupling::wss::area_weighted_quantile(&tawss, &areas, q))
    };
    let iters = sys.iterations_total as f64 / sys.steps.max(1) as f64;
    let t = sys.times;
    figures.extend([
        ("rotation_deg".into(), rot),
        ("rotation_sd_deg".into(), rot_sd),
        (
            "low_velocity_fraction_pct".into(),
            100.0 * sys.peak_ejection.low_velocity_fraction,
        ),
        ("peak_ejection_time_s".into(), sys.peak_ejection.time_s),
        (
            "low_velocity_fraction_peak_outflow_pct".into(),
            100.0 * sys.peak_outflow.low_velocity_fraction,
        ),
        ("peak_outflow_time_s".into(), sys.peak_outflow.time_s),
        (
            "low_velocity_fraction_end_pct".into(),
            100.0 * sys.low_velocity_series.last().map_or(f64::NAN, |v| v.1),
        ),
        (
            "low_tawss_area_pct".into(),
            100.0 * sys.low_tawss_area_fraction(),
        ),
        ("tawss_p25_pa".into(), tawss_quartiles[0]),
        ("tawss_median_pa".into(), tawss_quartiles[1]),
        ("tawss_p75_pa".into(), tawss_quartiles[2]),
        ("apex_descent_max_mm".into(), sys.apex_descent_max_m / MM),
        ("wall_radius_max_mm".into(), sys.wall_radius_max_m / MM),
        (
            "grid_clearance_min_mm".into(),
            sys.grid_clearance_min_m / MM,
        ),
        ("coupling_iterations_mean".into(), iters),
        (
            "coupling_iterations_max".into(),
            sys.max_iterations_seen as f64,
        ),
        ("coupling_residual_max".into(), sys.max_residual_seen),
        ("valve_openings".into(), sys.valve.openings as f64),
        ("steps".into(), sys.steps as f64),
        ("wall_time_s".into(), wall),
        ("time_fluid_pass_s".into(), t.fluid_pass_s),
        ("time_ib_s".into(), t.ib_s),
        ("time_structure_s".into(), t.structure_s),
        ("time_coupling_s".into(), t.coupling_s),
        ("time_post_s".into(), t.post_s),
        ("time_checkpoint_s".into(), t.checkpoint_s),
    ]);
    figures.push((
        "structure_added_mass_pct".into(),
        100.0 * sys.structure.added_mass_kg / sys.structure.total_mass_kg.max(1e-300),
    ));
    let dir = writer.run_dir().to_path_buf();
    write_plots(&sys, &dir, &case.file.case.name)?;
    write_summary(&sys, &dir, &figures)?;
    Ok(RunReport {
        case: case.file.case.name.clone(),
        output_dir: dir.display().to_string(),
        figures,
    })
}

/// Write the run's restart file (see [`crate::output::restart`]).
fn write_restart_file<T: Storage>(
    case: &Case,
    sys: &Systole<T>,
    writer: &crate::output::OutputWriter,
    wall_time_s: f64,
) -> Result<std::path::PathBuf, RunError> {
    let header = RestartHeader {
        format: RESTART_FORMAT.into(),
        version: RESTART_VERSION,
        code_version: crate::VERSION.into(),
        case_text: case.text.clone(),
        precision: T::NAME.into(),
        time_s: sys.time_s,
        steps: sys.steps,
        wall_time_s,
        writer: writer.state(),
    };
    write_restart(writer.run_dir(), &header, &sys.restart_state()).map_err(out_err)
}

/// Load the restart file of `case`'s run folder into `sys` (built from the
/// same case) and reopen the folder; returns the writer and the wall time
/// the run had already taken [s].
fn resume_from_restart<T: Storage>(
    case: &Case,
    sys: &mut Systole<T>,
) -> Result<(crate::output::OutputWriter, f64), RunError> {
    let (dir, options) = super::output_folder(case)?;
    let file = RestartFile::read(&dir, &case.text).map_err(out_err)?;
    if file.header.precision != T::NAME {
        return Err(RunError::Failed(format!(
            "{}: written with fluid.precision = \"{}\", the case asks for \"{}\"",
            file.path.display(),
            file.header.precision,
            T::NAME
        )));
    }
    let state: SystoleRestart<T> = file.state().map_err(out_err)?;
    sys.resume(state).map_err(|e| {
        RunError::Failed(format!(
            "{}: the state does not fit the run this case builds: {e}",
            file.path.display()
        ))
    })?;
    let writer = crate::output::OutputWriter::resume(
        &dir,
        &case.text,
        crate::VERSION,
        options,
        file.header.writer.clone(),
    )
    .map_err(out_err)?;
    Ok((writer, file.header.wall_time_s))
}

/// Remove the restart file of a run that completed (a completed run has
/// nothing to resume).
fn remove_restart_file(dir: &std::path::Path) -> Result<(), RunError> {
    let p = dir.join(RESTART_FILE);
    match std::fs::remove_file(&p) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(RunError::Failed(format!("{}: remove: {e}", p.display()))),
    }
}

/// $\int Q\,dt$ [m^3] by the trapezoidal rule over the samples only (the
/// summary's EF_Q sums every step; this is kept to show the difference).
fn sampled_ejection_m3(s: &coupling::metrics::TimeSeries) -> f64 {
    s.samples
        .windows(2)
        .map(|w| 0.5 * (w[0].outflow_m3_s + w[1].outflow_m3_s) * (w[1].time_s - w[0].time_s))
        .sum()
}

/// `summary.json`: the figures, the particle speed histogram at peak
/// ejection and the per-step coupling iterations.
fn write_summary<T: Storage>(
    sys: &Systole<T>,
    dir: &std::path::Path,
    figures: &[(String, f64)],
) -> Result<(), RunError> {
    let mut m = serde_json::Map::new();
    for (k, v) in figures {
        m.insert(k.clone(), serde_json::json!(v));
    }
    m.insert(
        "peak_ejection_speed_histogram".into(),
        serde_json::json!({
            "bin_width_m_s": coupling::systole::HISTOGRAM_BIN_M_S,
            "counts": sys.peak_ejection.speed_histogram,
        }),
    );
    m.insert(
        "peak_outflow_speed_histogram".into(),
        serde_json::json!({
            "bin_width_m_s": coupling::systole::HISTOGRAM_BIN_M_S,
            "counts": sys.peak_outflow.speed_histogram,
        }),
    );
    let hist = sys.coupling_history();
    m.insert(
        "coupling_iterations_per_step".into(),
        serde_json::json!(hist.iter().map(|r| r.iterations).collect::<Vec<_>>()),
    );
    m.insert(
        "coupling_residual_per_step".into(),
        serde_json::json!(hist.iter().map(|r| r.residual).collect::<Vec<_>>()),
    );
    let path = dir.join("summary.json");
    std::fs::write(
        &path,
        serde_json::to_string_pretty(&serde_json::Value::Object(m)).unwrap_or_default(),
    )
    .map_err(|e| RunError::Failed(format!("output: {}: {e}", path.display())))
}

/// The PNG plots: pressures, volume and outflow, PV loop, TAWSS bullseye.
fn write_plots<T: Storage>(
    sys: &Systole<T>,
    dir: &std::path::Path,
    name: &str,
) -> Result<(), RunError> {
    let s = &sys.series.samples;
    let col = |f: &dyn Fn(&coupling::metrics::Sample) -> f64| s.iter().map(f).collect::<Vec<f64>>();
    let t = col(&|x| x.time_s);
    let lvp = col(&|x| x.lv_pressure_pa / MMHG_PA);
    let aop = col(&|x| x.aortic_pressure_pa / MMHG_PA);
    let lvv = col(&|x| x.lv_volume_m3 / ML_M3);
    let q = col(&|x| x.outflow_m3_s / ML_M3);
    let open: Vec<bool> = s.iter().map(|x| x.valve_open).collect();
    let series = crate::plot::SystoleSeries {
        time_s: &t,
        lv_pressure_mmhg: &lvp,
        aortic_pressure_mmhg: &aop,
        lv_volume_ml: &lvv,
        outflow_ml_s: &q,
        valve_open: &open,
    };
    // bullseye coordinates from the reference (undeformed) endocardium
    let reference = &sys.structure.model.mesh.nodes;
    let (z_cap, depth_max) = (sys.setup.z_cap_m, sys.setup.cavity_depth_m);
    let angle: Vec<f64> = sys
        .surface_nodes
        .iter()
        .map(|&n| reference[n][1].atan2(reference[n][0]))
        .collect();
    let depth: Vec<f64> = sys
        .surface_nodes
        .iter()
        .map(|&n| ((z_cap - reference[n][2]) / depth_max).clamp(0.0, 1.0))
        .collect();
    let tawss = sys.tawss_pa();
    let map = crate::plot::EndocardialMap {
        angle_rad: &angle,
        depth: &depth,
        tawss_pa: &tawss,
        threshold_pa: sys.setup.tawss_threshold_pa,
    };
    crate::plot::write_systole_plots(dir, name, &series, Some(&map))
        .map(|_| ())
        .map_err(|e| RunError::Failed(format!("plots: {e}")))
}
