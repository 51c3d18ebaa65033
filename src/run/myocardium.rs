//! Myocardium runs: an `idealized_lv` structure case with actuators, a
//! cavity, a restraint or a flexible band, mapped onto
//! [`fe::myocardium::Myocardium`] (units converted to SI here, once), solved
//! quasi-statically, reported as dLVV, dLVP and rotation (mean +- SD), and
//! written through the output writer (HDF5 snapshots, a time series and the
//! markers' CSV).

use fe::actuator::lv::LvPlacement;
use fe::actuator::{ActuatorType, CrossSection, FreeStrain};
use fe::myocardium::{
    ActuatorFamily, BuiltMyocardium, CavityMode as FeCavity, LvMesh, LvShape, Myocardium,
    MyocardiumResult, RestraintLayer, RestraintModel, Support,
};
use fe::quasi_static::{QuasiStaticReport, QuasiStaticSettings};

use super::structure::{material_spec, solid_snapshot};
use super::{RunError, RunOptions, RunReport, open_writer};
use crate::case::{
    ActuatorKind, ActuatorVolumeKey, Case, CaseFile, CavityMode, GeometryKind, Layer,
    RestraintModelKind, SupportKind,
};
use crate::output::{Snapshot, TimeSeries};

const MM: f64 = 1e-3;

/// True if the case needs the myocardium driver.
pub fn applies(c: &CaseFile) -> bool {
    let lv = c
        .geometry
        .as_ref()
        .is_some_and(|g| g.kind == GeometryKind::IdealizedLv);
    let flexible = c
        .support
        .as_ref()
        .is_some_and(|s| s.kind == SupportKind::FlexibleBand);
    lv && (!c.actuators.is_empty() || c.cavity.is_some() || c.restraint.is_some() || flexible)
}

fn fail(what: &str) -> impl Fn(fe::FeError) -> RunError + '_ {
    move |e| RunError::Failed(format!("{what}: {e}"))
}

/// The design of a case, with the cavity mode of its first run.
pub fn design(c: &CaseFile) -> Result<(Myocardium, CavityMode), RunError> {
    let g = c
        .geometry
        .as_ref()
        .ok_or_else(|| RunError::Failed("no [geometry]".into()))?;
    let m = c
        .mesh
        .as_ref()
        .ok_or_else(|| RunError::Failed("no [mesh]".into()))?;
    let n = |v: Option<i64>| v.unwrap_or(1).max(1) as usize;
    let mat = |name: &str| {
        c.materials
            .iter()
            .find(|m| m.name == name)
            .ok_or_else(|| RunError::Failed(format!("material {name:?} not defined")))
            .and_then(material_spec)
    };
    let shape = LvShape {
        outer_radius_m: g.outer_radius_mm.unwrap_or(f64::NAN) * MM,
        base_to_apex_m: g.base_to_apex_mm.unwrap_or(f64::NAN) * MM,
        wall_thickness_m: g.wall_thickness_mm.unwrap_or(f64::NAN) * MM,
    };
    let mut families = Vec::new();
    for a in &c.actuators {
        let cross_section = match a.kind {
            ActuatorKind::Mckibben => CrossSection::Circular {
                diameter_m: a.diameter_mm.unwrap_or(f64::NAN) * MM,
            },
            ActuatorKind::FlatMckibben | ActuatorKind::Fppam => CrossSection::Flat {
                width_m: a.width_mm.unwrap_or(f64::NAN) * MM,
                thickness_m: a.thickness_mm.unwrap_or(f64::NAN) * MM,
            },
        };
        let depth = a.depth.unwrap_or(match a.layer {
            Layer::Endo => 1.0 / 6.0,
            Layer::Mid => 0.5,
            Layer::Epi => 5.0 / 6.0,
        });
        let scales = match &a.scales {
            Some(s) => s.iter().map(|v| v * a.activation_scale).collect(),
            None if a.activation_scale != 1.0 => vec![a.activation_scale; a.count as usize],
            None => vec![],
        };
        families.push(ActuatorFamily {
            name: a.name.clone(),
            kind: ActuatorType {
                name: a.name.clone(),
                material: mat(&a.material)?,
                cross_section,
                free_strain: FreeStrain {
                    axial: a.axial_strain,
                    transverse_1: a.transverse_strain,
                    transverse_2: a.transverse_strain_2.unwrap_or(a.transverse_strain),
                },
            },
            placement: LvPlacement {
                depth,
                helix_angle_rad: a.helix_angle_deg.to_radians(),
                count: a.count as usize,
                s_lo: a.span_apex_fraction.unwrap_or(0.3),
                s_hi: a.span_base_fraction.unwrap_or(0.95),
                phase_rad: a.phase_deg.unwrap_or(0.0).to_radians(),
            },
            scales,
        });
    }
    let restraint = c.restraint.as_ref().map(|r| RestraintLayer {
        thickness_m: r.thickness_mm * MM,
        youngs_modulus_pa: r.youngs_modulus_mpa * 1e6,
        poisson_ratio: r.poisson_ratio,
        model: match r.model {
            RestraintModelKind::Contact => RestraintModel::Contact,
            RestraintModelKind::BondedSolid => RestraintModel::BondedSolid,
        },
    });

    let support = match c.support.as_ref().map(|s| s.kind) {
        None | Some(SupportKind::FixedBase) => Support::FixedBase,
        Some(SupportKind::FlexibleBand) => {
            let s = c.support.as_ref().expect("some");
            Support::FlexibleBand {
                // kPa/mm -> Pa/m
                stiffness_pa_per_m: s.stiffness_kpa_per_mm.unwrap_or(f64::NAN) * 1e6,
                from_base_m: s.band_start_mm.unwrap_or(f64::NAN) * MM,
                to_base_m: s.band_end_mm.unwrap_or(f64::NAN) * MM,
            }
        }
        Some(k @ (SupportKind::ClampedEnd | SupportKind::PinnedAxis)) => {
            return Err(RunError::Failed(format!(
                "support.kind = {k:?} does not apply to an LV (allowed: fixed_base, flexible_band)"
            )));
        }
    };
    let mode = c
        .cavity
        .as_ref()
        .map(|c| c.mode)
        .unwrap_or(CavityMode::NoLoad);
    let metrics = c.metrics.as_ref();
    let h = shape.base_to_apex_m;
    let marker_planes = match metrics {
        Some(mt) if !mt.marker_planes.is_empty() => mt
            .marker_planes
            .iter()
            .map(|p| (p.name.clone(), p.height_fraction * h))
            .collect(),
        Some(mt) => vec![("subapical".to_string(), mt.marker_plane_fraction * h)],
        None => vec![("subapical".to_string(), 0.25 * h)],
    };
    let d = Myocardium {
        shape,
        mesh: LvMesh {
            circumferential: n(m.circumferential),
            longitudinal: n(m.longitudinal),
            transmural: n(m.transmural),
            apex: m.apex.cap(),
        },
        matrix: mat(&g.material)?,
        families,
        restraint,
        support,
        cavity: fe_cavity(c, mode),
        marker_planes,
        marker_phase_rad: metrics.map_or(45.0, |m| m.marker_phase_deg).to_radians(),
        activation: 1.0,
        subsamples: m.actuator_subpoints.map_or(3, |v| v.max(1) as usize),
        actuator_volume: match m.actuator_volume {
            ActuatorVolumeKey::Sampled => fe::actuator::ActuatorVolume::Sampled,
            ActuatorVolumeKey::Nominal => fe::actuator::ActuatorVolume::Nominal,
        },
        self_contact: {
            let spec = fe::contact::SelfContactSpec::default();
            match c
                .solver
                .as_ref()
                .map_or(spec.penalty_factor, |s| s.self_contact_penalty)
            {
                0.0 => None,
                beta => Some(fe::contact::SelfContactSpec {
                    penalty_factor: beta,
                    ..spec
                }),
            }
        },
    };
    Ok((d, mode))
}

/// Bulk modulus [Pa] of a case's blocked cavity fluid (2.4 MPa, seed 1's,
/// unless `cavity.bulk_modulus_mpa` sets it).
pub fn cavity_bulk_modulus_pa(c: &CaseFile) -> f64 {
    c.cavity
        .as_ref()
        .and_then(|c| c.bulk_modulus_mpa)
        .unwrap_or(2.4)
        * 1e6
}

/// The design of a shipped case file's `text` (named `path` in errors) and
/// its cavity fluid's bulk modulus [Pa]: what the benchmarks and validation
/// problems run.
pub fn shipped_design(text: &str, path: &str) -> anyhow::Result<(Myocardium, f64)> {
    let case = crate::case::Case::from_toml(text, path).map_err(|e| anyhow::anyhow!("{e}"))?;
    let (design, _) = design(&case.file).map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok((design, cavity_bulk_modulus_pa(&case.file)))
}

fn fe_cavity(c: &CaseFile, mode: CavityMode) -> FeCavity {
    let k = cavity_bulk_modulus_pa(c);
    match mode {
        CavityMode::NoLoad | CavityMode::NoLoadAndBlocked => FeCavity::NoLoad,
        CavityMode::Blocked => FeCavity::Blocked { bulk_modulus_pa: k },
        CavityMode::Prescribed => FeCavity::Prescribed {
            pressure_pa: c
                .cavity
                .as_ref()
                .and_then(|c| c.pressure_mmhg)
                .unwrap_or(f64::NAN)
                * fe::cavity::PA_PER_MMHG,
        },
    }
}

/// How the structure is solved: Newton on the load path, or the seeds'
/// quasi-static explicit dynamics (`solver.kind = "explicit"`).
#[derive(Debug, Clone, Copy)]
pub enum StructuralMethod {
    Static(fe::StaticSettings),
    QuasiStatic(QuasiStaticSettings),
}

/// The quasi-static settings of an explicit LV case: `time.ramp_time_s`
/// (the activation ramp), `time.end_time_s` (ramp plus the longest hold),
/// `time.dt_s` (the mass-scaling target step) and `solver.damping_per_s`.
pub fn quasi_static_method(c: &CaseFile) -> StructuralMethod {
    let mut q = QuasiStaticSettings::default();
    if let Some(a) = c.solver.as_ref().and_then(|s| s.damping_per_s) {
        q.damping_per_s = a;
    }
    if let Some(t) = &c.time {
        if let Some(r) = t.ramp_time_s {
            q.ramp_time_s = r;
        }
        // validated: end_time_s >= ramp_time_s
        q.hold_time_s = (t.end_time_s - q.ramp_time_s).max(0.0);
        q.target_time_step_s = t.dt_s.or(q.target_time_step_s);
    }
    StructuralMethod::QuasiStatic(q)
}

/// A solve and, for quasi-static runs, its report.
struct Solved {
    built: BuiltMyocardium,
    result: MyocardiumResult,
    quasi_static: Option<QuasiStaticReport>,
}

fn solve_built(built: BuiltMyocardium, method: &StructuralMethod) -> Result<Solved, RunError> {
    let (result, quasi_static) = match method {
        StructuralMethod::Static(s) => (built.solve(s).map_err(fail("structural solve"))?, None),
        StructuralMethod::QuasiStatic(q) => {
            let (r, rep) = built
                .solve_quasi_static(q)
                .map_err(fail("quasi-static structural solve"))?;
            if !rep.at_rest {
                return Err(RunError::Failed(format!(
                    "quasi-static structural solve: not at rest at time.end_time_s ({:.4} s): \
                     out-of-balance force {:.2e} of the activation's force scale (allowed {:.0e}), \
                     kinetic energy {:.2e} of the internal energy (allowed {:.0e}); lengthen \
                     time.end_time_s or time.ramp_time_s, or raise solver.damping_per_s",
                    rep.time_s,
                    rep.out_of_balance_ratio,
                    q.equilibrium_tolerance,
                    rep.final_kinetic_fraction,
                    q.kinetic_tolerance
                )));
            }
            (r, Some(rep))
        }
    };
    Ok(Solved {
        built,
        result,
        quasi_static,
    })
}

fn solve(d: &Myocardium, method: &StructuralMethod) -> Result<Solved, RunError> {
    solve_built(d.build().map_err(fail("model set-up"))?, method)
}

/// The figures of a quasi-static solve (prefix "" or "blocked_").
fn quasi_static_figures(prefix: &str, rep: &QuasiStaticReport, figures: &mut Vec<(String, f64)>) {
    for (k, v) in [
        ("explicit_steps", rep.steps as f64),
        ("explicit_time_s", rep.time_s),
        ("explicit_added_mass_fraction", rep.added_mass_fraction),
        ("explicit_out_of_balance_ratio", rep.out_of_balance_ratio),
        ("explicit_ramp_kinetic_fraction", rep.ramp_kinetic_fraction),
        (
            "explicit_final_kinetic_fraction",
            rep.final_kinetic_fraction,
        ),
        ("explicit_contact_pairs", rep.contact_pairs as f64),
    ] {
        figures.push((format!("{prefix}{k}"), v));
    }
}

/// The stabilization figures of a solve that needed it (none otherwise):
/// the load factor where plain Newton stalled and the dissipated energy as
/// a % of the strain energy; also said on the terminal.
fn stabilization_figures(
    prefix: &str,
    stats: &fe::results::SolveStats,
    opts: &RunOptions,
    figures: &mut Vec<(String, f64)>,
) {
    let Some(from) = stats.stabilized_from else {
        return;
    };
    let pct = 100.0 * stats.stabilization_dissipation / stats.strain_energy.max(f64::MIN_POSITIVE);
    if !opts.quiet && !opts.json {
        eprintln!(
            "myocardium: {}Newton stalled at load factor {from:.4} (a local instability of the wall); viscous stabilization carried it to a verified equilibrium at full load, dissipating {pct:.2} % of the strain energy",
            if prefix.is_empty() {
                ""
            } else {
                "blocked solve: "
            }
        );
    }
    figures.push((format!("{prefix}stabilized_from_load_factor"), from));
    figures.push((format!("{prefix}stabilization_dissipation_pct"), pct));
}

/// The blocked pressure's maximum over the activation ramp
/// (`dlvp_peak_mmhg`, `dlvp_peak_activation`, and the activations of the
/// load steps either side, `dlvp_peak_step_below_activation` and
/// `dlvp_peak_step_above_activation`; where those are evenly spaced, the
/// vertex of the parabola through the three, `dlvp_peak_parabola_mmhg` and
/// `dlvp_peak_parabola_activation`), and a warning where the final
/// pressure lies more than 1 % below it: the state is past a limit point.
fn blocked_peak_figures(
    r: &fe::myocardium::MyocardiumResult,
    activation: f64,
    opts: &RunOptions,
    figures: &mut Vec<(String, f64)>,
) {
    let Some((lambda, peak)) = r.blocked_pressure_peak() else {
        return;
    };
    // The load steps either side of the largest sample bound where the
    // maximum lies; their spacing is the figure's resolution
    // (`solver.max_load_increment` refines it).
    let (below, above) = r
        .blocked_pressure_peak_bracket()
        .map_or((0.0, activation), |(b, a)| (b * activation, a * activation));
    figures.push(("dlvp_peak_mmhg".into(), peak));
    figures.push(("dlvp_peak_activation".into(), lambda * activation));
    figures.push(("dlvp_peak_step_below_activation".into(), below));
    figures.push(("dlvp_peak_step_above_activation".into(), above));
    if let Some((l, p)) = r.blocked_pressure_peak_parabola() {
        figures.push(("dlvp_peak_parabola_mmhg".into(), p));
        figures.push(("dlvp_peak_parabola_activation".into(), l * activation));
    }
    if r.blocked_pressure_passed_maximum().is_some() && !opts.quiet {
        eprintln!(
            "warning: the blocked pressure passed a maximum of {peak:.1} mmHg at activation {:.3} (the largest load-step sample; the steps either side are at {below:.3} and {above:.3}, solver.max_load_increment samples it finer); the final {:.1} mmHg lies on the falling branch, where the wall gives way (cases/README.md, \"The blocked pressure's maximum\")",
            lambda * activation,
            r.dlvp_mmhg
        );
    }
}

/// The endocardium's self-contact (nodes in contact at the end, 0 when the
/// contact is off) and self-penetration: the number of penetrating
/// node-facet pairs and the deepest [mm], with a warning on the terminal
/// when there is any.
fn penetration_figures(
    prefix: &str,
    p: &fe::penetration::Penetration,
    stats: &fe::results::SolveStats,
    contact: bool,
    opts: &RunOptions,
    figures: &mut Vec<(String, f64)>,
) {
    figures.push((
        format!("{prefix}endocardial_contact_nodes"),
        stats.contact_active_pairs as f64,
    ));
    if p.pairs > 0 && !opts.quiet {
        let at = p.deepest_at_m;
        eprintln!(
            "warning: {}the endocardium passes through itself ({} node-facet pairs, deepest {:.3} mm at ({:.1}, {:.1}, {:.1}) mm): {}, so the collapse of the cavity there is not physical",
            if prefix.is_empty() {
                ""
            } else {
                "blocked solve: "
            },
            p.pairs,
            p.max_depth_m / MM,
            at[0] / MM,
            at[1] / MM,
            at[2] / MM,
            if contact {
                "the self-contact's penalty gave way there (raise solver.self_contact_penalty)"
            } else {
                "the self-contact is off (solver.self_contact_penalty = 0)"
            }
        );
    }
    figures.push((
        format!("{prefix}endocardial_penetration_pairs"),
        p.pairs as f64,
    ));
    figures.push((
        format!("{prefix}endocardial_penetration_max_mm"),
        p.max_depth_m / MM,
    ));
}

/// Run a myocardium case.
pub fn run(
    case: &Case,
    opts: &RunOptions,
    method: StructuralMethod,
) -> Result<RunReport, RunError> {
    let c = &case.file;
    let (d, mode) = design(c)?;
    let mut writer = open_writer(case)?;
    let built = d.build().map_err(fail("model set-up"))?;
    let reference = built.model.mesh.nodes.clone();
    let ofail = |e: crate::output::OutputError| RunError::Failed(format!("output: {e}"));
    writer
        .write_snapshot(&Snapshot {
            time_s: 0.0,
            solid: Some(solid_snapshot(&built.model, &reference, None)),
            ..Default::default()
        })
        .map_err(ofail)?;
    if !opts.quiet && !opts.json {
        let cap: f64 = built.embed.captured_volume_m3.iter().sum();
        let nom: f64 = built.embed.nominal_volume_m3.iter().sum();
        eprintln!(
            "myocardium: {} nodes, {} hexahedra, {} actuators (captured volume {:.3} of nominal); solving",
            built.model.mesh.nodes.len(),
            built.model.mesh.elements.len(),
            built.actuators.len(),
            if nom > 0.0 { cap / nom } else { 0.0 },
        );
    }
    let t0 = std::time::Instant::now();
    let Solved {
        built,
        result: r,
        quasi_static,
    } = solve_built(built, &method)?;
    let mut figures: Vec<(String, f64)> = Vec::new();
    if let Some(rep) = &quasi_static {
        quasi_static_figures("", rep, &mut figures);
    }
    figures.push(("cavity_volume_initial_ml".into(), r.cavity_volume0_m3 * 1e6));
    figures.push(("cavity_volume_final_ml".into(), r.cavity_volume_m3 * 1e6));
    figures.push(("dlvv_pct".into(), r.dlvv_percent));
    stabilization_figures("", &r.solution.stats, opts, &mut figures);
    let contact = d.self_contact.is_some();
    penetration_figures(
        "",
        &r.endocardial_penetration,
        &r.solution.stats,
        contact,
        opts,
        &mut figures,
    );
    let mut dlvp = r.dlvp_mmhg;
    if mode == CavityMode::Blocked {
        blocked_peak_figures(&r, d.activation, opts, &mut figures);
    }
    let mut newton = r.solution.stats.newton_iterations;
    if mode == CavityMode::NoLoadAndBlocked {
        let blocked = Myocardium {
            cavity: FeCavity::Blocked {
                bulk_modulus_pa: cavity_bulk_modulus_pa(c),
            },
            ..d.clone()
        };
        let blocked = solve(&blocked, &method)?;
        if let Some(rep) = &blocked.quasi_static {
            quasi_static_figures("blocked_", rep, &mut figures);
        }
        let rb = blocked.result;
        blocked_peak_figures(&rb, d.activation, opts, &mut figures);
        dlvp = rb.dlvp_mmhg;
        newton += rb.solution.stats.newton_iterations;
        figures.push(("blocked_dlvv_pct".into(), rb.dlvv_percent));
        stabilization_figures("blocked_", &rb.solution.stats, opts, &mut figures);
        penetration_figures(
            "blocked_",
            &rb.endocardial_penetration,
            &rb.solution.stats,
            contact,
            opts,
            &mut figures,
        );
    }
    figures.push(("dlvp_mmhg".into(), dlvp));
    for p in &r.rotations {
        figures.push((format!("rotation_{}_mean_deg", p.plane), p.mean_deg));
        figures.push((format!("rotation_{}_sd_deg", p.plane), p.sd_deg));
        for (k, v) in p.per_marker_deg.iter().enumerate() {
            figures.push((format!("rotation_{}_{}_deg", p.plane, k + 1), *v));
        }
        figures.push((format!("marker_plane_{}_z_mm", p.plane), p.height_m / MM));
    }
    if quasi_static.is_none() {
        figures.push(("newton_iterations".into(), newton as f64));
    }
    figures.push(("solve_wall_time_s".into(), t0.elapsed().as_secs_f64()));
    writer
        .write_snapshot(&Snapshot {
            time_s: 1.0,
            solid: Some(solid_snapshot(
                &built.model,
                &r.solution.position,
                Some(&r.solution),
            )),
            ..Default::default()
        })
        .map_err(ofail)?;
    let mut series = TimeSeries::new([
        ("load_factor", "1"),
        ("lv_volume_m3", "m3"),
        ("lv_pressure_pa", "Pa"),
    ]);
    let _ = series.push_row(&[0.0, r.cavity_volume0_m3, 0.0]);
    let _ = series.push_row(&[
        1.0,
        r.cavity_volume_m3,
        r.dlvp_mmhg * fe::cavity::PA_PER_MMHG,
    ]);
    writer.write_time_series(&series).map_err(ofail)?;
    // markers: CSV with units in the header, reference and final state
    let csv = writer.run_dir().join("markers.csv");
    let file = std::fs::File::create(&csv)
        .map_err(|e| RunError::Failed(format!("output {}: {e}", csv.display())))?;
    built
        .markers
        .write_csv(
            &built.model.mesh,
            &[
                (0.0, 0.0, &reference[..]),
                (1.0, d.activation, &r.solution.position[..]),
            ],
            std::io::BufWriter::new(file),
        )
        .map_err(|e| RunError::Failed(format!("output {}: {e}", csv.display())))?;
    if !opts.quiet && !opts.json {
        let rot: Vec<String> = r
            .rotations
            .iter()
            .map(|p| format!("{} {:.2} +- {:.2} deg", p.plane, p.mean_deg, p.sd_deg))
            .collect();
        let dlvp_s = if matches!(mode, CavityMode::NoLoad) {
            "- (no-load run)".to_string()
        } else {
            format!("{dlvp:.1} mmHg")
        };
        eprintln!(
            "dLVV {:.2} %   dLVP {}   rotation (ccw seen from apex > 0): {}",
            r.dlvv_percent,
            dlvp_s,
            rot.join(", ")
        );
    }
    Ok(RunReport {
        case: c.case.name.clone(),
        output_dir: writer.run_dir().display().to_string(),
        figures,
    })
}
