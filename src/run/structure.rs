//! Structural runs: a `physics = "structure"` case mapped onto `fe::Model`
//! and solved quasi-statically, with the result written through the output
//! writer. Every value is converted from the case's units to SI here, once.

use std::time::Instant;

use fe::{
    BoxSpec, Constraint, DogboneSpec, EllipsoidSpec, Load, MaterialSpec, Mesh, Model, Part,
    TubeCaps, TubeSpec,
};

use super::{RunError, RunOptions, RunReport, open_writer};
use crate::case::{Case, CaseFile, GeometryKind, Material, MaterialModel, SolverKind, SupportKind};
use crate::output::{ElementKind, ElementSet, Field, Snapshot, SolidMesh, TimeSeries};

const MM: f64 = 1e-3;
const DEG: f64 = std::f64::consts::PI / 180.0;

/// What the case asks for that this build's structural solver cannot do.
fn missing(what: &'static str) -> RunError {
    RunError::SolverMissing {
        physics: "structure",
        what,
        issue: "the fe myocardium issue",
    }
}

/// Build the mesh from `[geometry]` and `[mesh]` (validated).
pub fn build_mesh(c: &CaseFile) -> Result<(Mesh, Option<f64>), RunError> {
    let g = c
        .geometry
        .as_ref()
        .ok_or_else(|| RunError::Failed("no [geometry]".into()))?;
    let m = c
        .mesh
        .as_ref()
        .ok_or_else(|| RunError::Failed("no [mesh]".into()))?;
    let n = |v: Option<i64>| v.unwrap_or(1).max(1) as usize;
    let v = |x: Option<f64>| x.unwrap_or(0.0) * MM;
    let helix = (
        g.fiber_helix_endo_deg.unwrap_or(0.0) * DEG,
        g.fiber_helix_epi_deg.unwrap_or(0.0) * DEG,
    );
    let fe_err = |e: fe::FeError| RunError::Failed(format!("mesh generation: {e}"));
    match g.kind {
        GeometryKind::IdealizedLv | GeometryKind::TruncatedEllipsoid => {
            // The seeds' ellipsoid: outer radius R, base-to-apex height H and
            // wall t, truncated at its equator (base plane z = 0); the
            // endocardium is the epicardium offset inwards by t on both axes.
            let spec = if g.kind == GeometryKind::IdealizedLv {
                let (r, h, t) = (
                    v(g.outer_radius_mm),
                    v(g.base_to_apex_mm),
                    v(g.wall_thickness_mm),
                );
                EllipsoidSpec {
                    endo_short_radius_m: r - t,
                    endo_long_radius_m: h - t,
                    epi_short_radius_m: r,
                    epi_long_radius_m: h,
                    base_z_m: 0.0,
                    circumferential_divisions: n(m.circumferential),
                    longitudinal_divisions: n(m.longitudinal),
                    transmural_divisions: n(m.transmural),
                    helix_endo_rad: helix.0,
                    helix_epi_rad: helix.1,
                    apex: m.apex.cap(),
                }
            } else {
                EllipsoidSpec {
                    endo_short_radius_m: v(g.endo_short_radius_mm),
                    endo_long_radius_m: v(g.endo_long_radius_mm),
                    epi_short_radius_m: v(g.epi_short_radius_mm),
                    epi_long_radius_m: v(g.epi_long_radius_mm),
                    base_z_m: v(g.base_z_mm),
                    circumferential_divisions: n(m.circumferential),
                    longitudinal_divisions: n(m.longitudinal),
                    transmural_divisions: n(m.transmural),
                    helix_endo_rad: helix.0,
                    helix_epi_rad: helix.1,
                    apex: m.apex.cap(),
                }
            };
            Ok((spec.build().map_err(fe_err)?, Some(spec.base_z_m)))
        }
        GeometryKind::Box => {
            let spec = BoxSpec::new(
                [v(g.length_mm), v(g.width_mm), v(g.height_mm)],
                [n(m.along_length), n(m.along_width), n(m.along_height)],
            );
            Ok((spec.build().map_err(fe_err)?, None))
        }
        GeometryKind::Tube => {
            let (r, t) = (v(g.outer_radius_mm), v(g.wall_thickness_mm));
            let nc = n(m.circumferential);
            let spec = TubeSpec {
                inner_radius_m: r - t,
                outer_radius_m: r,
                length_m: v(g.length_mm),
                circumferential_divisions: nc,
                axial_divisions: n(m.longitudinal),
                radial_divisions: n(m.transmural),
                // discs as thick as the wall, cells about as wide as the
                // wall's circumferential cells at the inner radius
                caps: (g.capped == Some(true)).then(|| TubeCaps {
                    thickness_m: t,
                    radial_divisions: ((nc as f64 / std::f64::consts::TAU).ceil() as usize).max(2),
                }),
            };
            Ok((spec.build().map_err(fe_err)?, None))
        }
        GeometryKind::Dogbone => {
            let spec = DogboneSpec {
                length_m: v(g.length_mm),
                grip_width_m: v(g.width_mm),
                gauge_length_m: v(g.gauge_length_mm),
                gauge_width_m: v(g.gauge_width_mm),
                fillet_radius_m: v(g.fillet_radius_mm),
                thickness_m: v(g.height_mm),
                divisions: [n(m.along_length), n(m.along_width), n(m.along_height)],
            };
            Ok((spec.build().map_err(fe_err)?, None))
        }
    }
}

/// A case material in SI, as the fe crate takes it.
pub fn material_spec(m: &Material) -> Result<MaterialSpec, RunError> {
    let need = |v: Option<f64>| v.unwrap_or(f64::NAN);
    Ok(match m.model {
        MaterialModel::NeoHookean => MaterialSpec::NeoHookeanAbaqus {
            c10_pa: need(m.c10_mpa) * 1e6,
            d1_per_pa: need(m.d1_per_mpa) * 1e-6,
            density_kg_m3: m.density_kg_m3,
        },
        MaterialModel::LinearElastic => MaterialSpec::NeoHookeanFromYoungs {
            youngs_modulus_pa: need(m.youngs_modulus_mpa) * 1e6,
            poisson_ratio: need(m.poisson_ratio),
            density_kg_m3: m.density_kg_m3,
        },
        MaterialModel::Guccione => {
            let c = need(m.c_kpa) * 1e3;
            MaterialSpec::Guccione {
                c_pa: c,
                b_f: need(m.bf),
                b_t: need(m.bt),
                b_fs: need(m.bfs),
                bulk_modulus_pa: m.bulk_modulus_kpa.map(|k| k * 1e3).unwrap_or(1000.0 * c),
                density_kg_m3: m.density_kg_m3,
            }
        }
        MaterialModel::Hgo => return Err(missing("HGO fibre-reinforced material")),
    })
}

/// Map a structure case onto a validated `fe::Model`.
pub fn build_model(c: &CaseFile) -> Result<(Model, Option<f64>), RunError> {
    if !c.actuators.is_empty() {
        return Err(missing("actuators with active strain"));
    }
    if c.restraint.is_some() {
        return Err(missing("restraint layers"));
    }
    if c.cavity.is_some() {
        return Err(missing("fluid cavity modes"));
    }
    let (mesh, base_z) = build_mesh(c)?;
    let g = c.geometry.as_ref().expect("checked by build_mesh");
    let lv = base_z.is_some();
    let mat = c
        .materials
        .iter()
        .find(|m| m.name == g.material)
        .ok_or_else(|| {
            RunError::Failed(format!("geometry.material {:?} not defined", g.material))
        })?;
    let parts = vec![Part {
        element_set: "all".into(),
        material: material_spec(mat)?,
    }];
    let mut loads = Vec::new();
    if let Some(l) = &c.loads {
        if let Some(p) = l.pressure_kpa {
            let tube = g.kind == GeometryKind::Tube;
            let surface = l.pressure_surface.clone().unwrap_or_else(|| {
                if lv {
                    "endo".into()
                } else if tube {
                    "inner".into()
                } else {
                    "z_min".into()
                }
            });
            loads.push(Load::Pressure {
                surface,
                pressure_pa: p * 1e3,
            });
        }
        if let Some(t) = l.active_tension_kpa {
            loads.push(Load::ActiveTension {
                element_set: "all".into(),
                tension_pa: t * 1e3,
            });
        }
        if let Some(b) = l.body_force_n_m3 {
            loads.push(Load::BodyForce {
                element_set: "all".into(),
                force_per_volume_n_m3: b,
            });
        }
    }
    let capped_tube = g.kind == GeometryKind::Tube && g.capped == Some(true);
    let support = c.support.as_ref().map(|s| s.kind).unwrap_or(if lv {
        SupportKind::FixedBase
    } else if capped_tube {
        SupportKind::PinnedAxis
    } else {
        SupportKind::ClampedEnd
    });
    let mut constraints = match support {
        SupportKind::FixedBase => vec![Constraint::fixed("base")],
        // the end at the origin: x = 0 (box, dog-bone), z = 0 (open tube)
        SupportKind::ClampedEnd if g.kind == GeometryKind::Tube => {
            vec![Constraint::fixed("bottom")]
        }
        SupportKind::ClampedEnd => vec![Constraint::fixed("x_min")],
        SupportKind::PinnedAxis => fe::verification::capped_tube_supports(),
        SupportKind::FlexibleBand => return Err(missing("flexible-band support")),
    };
    if let Some(d) = c.loads.as_ref().and_then(|l| l.end_displacement_mm) {
        // the pulled end is clamped too: a grip
        constraints.push(Constraint {
            node_set: "x_max".into(),
            components: [true; 3],
            displacement_m: [d * MM, 0.0, 0.0],
        });
    }
    let model = Model::new(mesh, parts, loads, constraints)
        .map_err(|e| RunError::Failed(format!("model set-up: {e}")))?;
    Ok((model, base_z))
}

pub(crate) fn solid_snapshot(
    model: &Model,
    positions: &[[f64; 3]],
    sol: Option<&fe::Solution>,
) -> SolidMesh {
    let mesh = &model.mesh;
    let elements: Vec<usize> = mesh
        .elements
        .iter()
        .flat_map(|e| e.iter().copied())
        .collect();
    let element_sets = mesh
        .element_sets
        .iter()
        .map(|(name, els)| ElementSet {
            name: name.clone(),
            elements: els.clone(),
        })
        .collect();
    let flat3 = |v: &[[f64; 3]]| {
        v.iter()
            .flat_map(|x| x.iter().copied())
            .collect::<Vec<f64>>()
    };
    let mut node_fields = Vec::new();
    let mut element_fields = Vec::new();
    if let Some(s) = sol {
        node_fields.push(Field::vector("displacement", "m", flat3(&s.displacement)));
        element_fields.push(Field::symmetric_tensor(
            "cauchy_stress",
            "Pa",
            s.cauchy_stress
                .iter()
                .flat_map(|x| x.iter().copied())
                .collect::<Vec<f64>>(),
        ));
        element_fields.push(Field::scalar("von_mises_stress", "Pa", s.von_mises.clone()));
        element_fields.push(Field::vector(
            "principal_stretches",
            "1",
            flat3(&s.principal_stretches),
        ));
        element_fields.push(Field::scalar(
            "volume_ratio",
            "1",
            s.mean_dilatation.clone(),
        ));
    } else {
        node_fields.push(Field::vector(
            "displacement",
            "m",
            vec![0.0; 3 * positions.len()],
        ));
    }
    SolidMesh {
        nodes_m: positions.to_vec(),
        element_kind: ElementKind::Hex8,
        elements,
        element_sets,
        node_fields,
        element_fields,
    }
}

/// Run a structure case: static solve, output, summary figures.
pub fn run(case: &Case, opts: &RunOptions) -> Result<RunReport, RunError> {
    let c = &case.file;
    if let Some(s) = &c.solver
        && s.kind == SolverKind::Explicit
    {
        if super::myocardium::applies(c) {
            let method = super::myocardium::quasi_static_method(c);
            return super::myocardium::run(case, opts, method);
        }
        return Err(missing(
            "explicit-dynamics structural run driver (other than the LV myocardium's quasi-static one)",
        ));
    }
    let mut settings = fe::StaticSettings::default();
    if let Some(s) = &c.solver {
        settings.max_increment = s.max_load_increment.unwrap_or(1.0);
        settings.initial_increment = (1.0 / s.load_steps as f64).min(settings.max_increment);
        settings.max_newton_iterations = s.max_newton_iterations as usize;
        settings.residual_tolerance = s.residual_tolerance;
        settings.stabilization =
            (s.stabilization_energy_fraction > 0.0).then(|| fe::Stabilization {
                dissipated_energy_fraction: s.stabilization_energy_fraction,
                ..Default::default()
            });
    }
    if super::myocardium::applies(c) {
        return super::myocardium::run(
            case,
            opts,
            super::myocardium::StructuralMethod::Static(settings),
        );
    }
    let (model, base_z) = build_model(c)?;
    let mut writer = open_writer(case)?;
    let reference = model.mesh.nodes.clone();
    let snap0 = Snapshot {
        time_s: 0.0,
        solid: Some(solid_snapshot(&model, &reference, None)),
        ..Default::default()
    };
    writer
        .write_snapshot(&snap0)
        .map_err(|e| RunError::Failed(format!("output: {e}")))?;
    if !opts.quiet && !opts.json {
        eprintln!(
            "structure: {} nodes, {} hexahedra, {} load(s); solving quasi-statically",
            model.mesh.nodes.len(),
            model.mesh.elements.len(),
            model.loads.len()
        );
    }
    let start = Instant::now();
    let sol = fe::solve_static(&model, &settings)
        .map_err(|e| RunError::Failed(format!("structural solve: {e}")))?;
    let wall = start.elapsed().as_secs_f64();
    // The load factor plays the role of time in a quasi-static run.
    let snap1 = Snapshot {
        time_s: 1.0,
        solid: Some(solid_snapshot(&model, &sol.position, Some(&sol))),
        ..Default::default()
    };
    writer
        .write_snapshot(&snap1)
        .map_err(|e| RunError::Failed(format!("output: {e}")))?;

    let mut figures: Vec<(String, f64)> = Vec::new();
    let max_u = sol
        .displacement
        .iter()
        .map(|u| (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt())
        .fold(0.0, f64::max);
    figures.push(("max_displacement_mm".into(), max_u / MM));
    let mut series = TimeSeries::new([("load_factor", "1"), ("lv_volume_m3", "m3")]);
    if let Some(zb) = base_z {
        for set in ["apex_endo", "apex_epi"] {
            if let Some(nodes) = sol.node_sets.get(set)
                && let Some(&n) = nodes.first()
            {
                figures.push((format!("{set}_z_mm"), sol.position[n][2] / MM));
            }
        }
        let v0 = model.mesh.cavity_volume("endo", &reference, zb);
        let v1 = model.mesh.cavity_volume("endo", &sol.position, zb);
        if let (Ok(v0), Ok(v1)) = (v0, v1) {
            figures.push(("cavity_volume_initial_ml".into(), v0 / crate::units::ML_M3));
            figures.push(("cavity_volume_final_ml".into(), v1 / crate::units::ML_M3));
            figures.push(("cavity_volume_change_pct".into(), 100.0 * (v1 - v0) / v0));
            let _ = series.push_row(&[0.0, v0]);
            let _ = series.push_row(&[1.0, v1]);
        }
    }
    if base_z.is_none()
        && let Some(g) = &c.geometry
        && g.kind == GeometryKind::Box
    {
        // The far-end probe of a beam: the node nearest (L, W/2, H) in the
        // reference configuration (Land P1's point (10, 0.5, 1) mm).
        let probe = [
            g.length_mm.unwrap_or(0.0) * MM,
            0.5 * g.width_mm.unwrap_or(0.0) * MM,
            g.height_mm.unwrap_or(0.0) * MM,
        ];
        let d2 = |x: &[f64; 3]| (0..3).map(|i| (x[i] - probe[i]).powi(2)).sum::<f64>();
        if let Some((n, _)) = reference
            .iter()
            .enumerate()
            .min_by(|a, b| d2(a.1).total_cmp(&d2(b.1)))
        {
            figures.push(("probe_x_mm".into(), sol.position[n][0] / MM));
            figures.push(("probe_z_mm".into(), sol.position[n][2] / MM));
        }
    }
    if let Some(g) = &c.geometry {
        specimen_figures(g, &model, &sol, &mut figures)?;
    }
    figures.push((
        "newton_iterations".into(),
        sol.stats.newton_iterations as f64,
    ));
    figures.push(("load_steps".into(), sol.stats.load_steps as f64));
    figures.push(("solve_wall_time_s".into(), wall));
    if series.rows() > 0 {
        writer
            .write_time_series(&series)
            .map_err(|e| RunError::Failed(format!("output: {e}")))?;
    }
    Ok(RunReport {
        case: c.case.name.clone(),
        output_dir: writer.run_dir().display().to_string(),
        figures,
    })
}

/// Mean of `f` over the nodes of `set` whose reference coordinate `axis`
/// is the grid line nearest to `at`.
fn mean_on_line(
    model: &Model,
    set: &str,
    axis: usize,
    at: f64,
    f: impl Fn(usize) -> f64,
) -> Option<f64> {
    let nodes = &model.mesh.nodes;
    let set = model.mesh.node_sets.get(set)?;
    let line = set
        .iter()
        .map(|&n| nodes[n][axis])
        .min_by(|a, b| (a - at).abs().total_cmp(&(b - at).abs()))?;
    let on: Vec<usize> = set
        .iter()
        .copied()
        .filter(|&n| (nodes[n][axis] - line).abs() < 1e-12)
        .collect();
    Some(on.iter().map(|&n| f(n)).sum::<f64>() / on.len() as f64)
}

/// Dog-bone: grip force, gauge stretch and nominal stress; tube: radial
/// displacement at mid-length and axial strain of the middle half.
fn specimen_figures(
    g: &crate::case::Geometry,
    model: &Model,
    sol: &fe::Solution,
    figures: &mut Vec<(String, f64)>,
) -> Result<(), RunError> {
    let x = |n: usize, i: usize| sol.position[n][i];
    match g.kind {
        GeometryKind::Dogbone => {
            let (l, lg) = (
                g.length_mm.unwrap_or(0.0) * MM,
                g.gauge_length_mm.unwrap_or(0.0) * MM,
            );
            let mid = |at: f64| mean_on_line(model, "gauge", 0, at, |n| x(n, 0));
            let xa = mean_on_line(model, "gauge", 0, 0.5 * l - 0.25 * lg, |n| {
                model.mesh.nodes[n][0]
            });
            let xb = mean_on_line(model, "gauge", 0, 0.5 * l + 0.25 * lg, |n| {
                model.mesh.nodes[n][0]
            });
            if let (Some(a), Some(b), Some(xa), Some(xb)) =
                (mid(0.5 * l - 0.25 * lg), mid(0.5 * l + 0.25 * lg), xa, xb)
            {
                figures.push(("gauge_stretch".into(), (b - a) / (xb - xa)));
            }
            let f = fe::results::reaction_force(model, &sol.position, "x_max")
                .map_err(|e| RunError::Failed(format!("grip force: {e}")))?[0];
            let area = g.gauge_width_mm.unwrap_or(0.0) * g.height_mm.unwrap_or(0.0) * MM * MM;
            figures.push(("grip_force_n".into(), f));
            figures.push(("gauge_nominal_stress_kpa".into(), f / area / 1e3));
        }
        GeometryKind::Tube => {
            let l = g.length_mm.unwrap_or(0.0) * MM;
            let radial = |n: usize| {
                let (p, u) = (model.mesh.nodes[n], sol.displacement[n]);
                (p[0] * u[0] + p[1] * u[1]) / (p[0] * p[0] + p[1] * p[1]).sqrt()
            };
            for (set, name) in [("inner", "inner"), ("outer", "outer")] {
                // the inner set includes the caps: the wall ring at mid-length
                if let Some(u) = mean_on_line(model, set, 2, 0.5 * l, radial) {
                    figures.push((format!("{name}_radial_displacement_mid_um"), u * 1e6));
                }
            }
            let zs = |at: f64| {
                Some((
                    mean_on_line(model, "outer", 2, at, |n| model.mesh.nodes[n][2])?,
                    mean_on_line(model, "outer", 2, at, |n| sol.displacement[n][2])?,
                ))
            };
            if let (Some((za, ua)), Some((zb, ub))) = (zs(0.25 * l), zs(0.75 * l)) {
                figures.push(("axial_strain_mid".into(), (ub - ua) / (zb - za)));
            }
        }
        _ => {}
    }
    Ok(())
}
