//! Case-file parsing and validation: every shipped case is valid, and every
//! kind of bad input is refused with a message that names the key.

use systole::case::{Case, CaseErrors, DEFAULT_CASE};

fn errors(text: &str) -> CaseErrors {
    match Case::from_toml(text, "test.toml") {
        Ok(_) => panic!("expected the case to be refused:\n{text}"),
        Err(e) => e,
    }
}

/// Replace the first line that starts with `prefix` by `line` (or drop it).
fn edit(text: &str, prefix: &str, line: Option<&str>) -> String {
    let mut done = false;
    let mut out = String::new();
    for l in text.lines() {
        if !done && l.trim_start().starts_with(prefix) {
            done = true;
            if let Some(r) = line {
                out.push_str(r);
                out.push('\n');
            }
        } else {
            out.push_str(l);
            out.push('\n');
        }
    }
    assert!(done, "no line starts with {prefix:?}");
    out
}

#[test]
fn every_shipped_case_is_valid() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().and_then(|e| e.to_str()) == Some("toml") {
            if let Err(e) = Case::load(&p) {
                panic!("{e}");
            }
            n += 1;
        }
    }
    assert!(n >= 1, "no cases found in {}", dir.display());
}

#[test]
fn default_case_is_systolic_optimized() {
    let c = Case::default_case();
    assert_eq!(c.file.case.name, "systolic_optimized");
    assert_eq!(c.file.case.physics, systole::case::Physics::Fsi);
    assert_eq!(c.file.actuators.len(), 2);
}

#[test]
fn unknown_key_is_named_with_its_path() {
    let text = edit(
        DEFAULT_CASE,
        "wall_thickness_mm",
        Some("wall_thickness_mm = 13.4\ncolour = \"red\""),
    );
    let e = errors(&text);
    assert_eq!(e.errors[0].key, "geometry.colour", "{e}");
    assert!(e.to_string().contains("unknown key"), "{e}");
}

#[test]
fn wrong_unit_in_key_points_to_the_right_key() {
    let text = edit(
        DEFAULT_CASE,
        "wall_thickness_mm",
        Some("wall_thickness_cm = 1.34"),
    );
    let e = errors(&text);
    assert_eq!(e.errors[0].key, "geometry.wall_thickness_cm", "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("wrong unit") && msg.contains("wall_thickness_mm"),
        "{msg}"
    );
}

#[test]
fn unit_written_in_the_value_is_refused_with_advice() {
    let text = edit(
        DEFAULT_CASE,
        "wall_thickness_mm",
        Some("wall_thickness_mm = \"13.4 mm\""),
    );
    let e = errors(&text);
    assert_eq!(e.errors[0].key, "geometry.wall_thickness_mm", "{e}");
    assert!(
        e.to_string().contains("unit is part of the key name"),
        "{e}"
    );
    assert!(e.errors[0].line.is_some());
}

#[test]
fn out_of_range_value_names_key_value_and_range() {
    let text = edit(
        DEFAULT_CASE,
        "helix_angle_deg = 0.0",
        Some("helix_angle_deg = 120.0"),
    );
    let e = errors(&text);
    let err = &e.errors[0];
    assert_eq!(err.key, "actuators[1].helix_angle_deg", "{e}");
    assert_eq!(err.value, "120");
    assert!(err.problem.contains("[-90, 90] deg"), "{e}");
}

#[test]
fn all_range_errors_are_reported_at_once() {
    let text = edit(DEFAULT_CASE, "c10_mpa", Some("c10_mpa = -1.0"));
    let text = edit(&text, "d1_per_mpa", Some("d1_per_mpa = 0.0"));
    let text = edit(&text, "dx_mm", Some("dx_mm = -2.0"));
    let e = errors(&text);
    let keys: Vec<&str> = e.errors.iter().map(|x| x.key.as_str()).collect();
    assert!(keys.contains(&"materials[0].c10_mpa"), "{e}");
    assert!(keys.contains(&"materials[0].d1_per_mpa"), "{e}");
    assert!(keys.contains(&"fluid.dx_mm"), "{e}");
}

#[test]
fn poisson_ratio_one_half_is_refused() {
    let text = edit(DEFAULT_CASE, "poisson_ratio", Some("poisson_ratio = 0.5"));
    let e = errors(&text);
    assert_eq!(e.errors[0].key, "materials[1].poisson_ratio", "{e}");
    assert!(e.errors[0].problem.contains("(-1, 0.5)"));
}

#[test]
fn missing_section_is_named() {
    let start = DEFAULT_CASE.find("[fluid]").unwrap();
    let end = DEFAULT_CASE.find("[coupling]").unwrap();
    let text = format!("{}{}", &DEFAULT_CASE[..start], &DEFAULT_CASE[end..]);
    let e = errors(&text);
    assert!(
        e.errors
            .iter()
            .any(|x| x.key == "fluid" && x.problem.contains("missing section")),
        "{e}"
    );
}

#[test]
fn missing_required_key_is_named() {
    let text = edit(DEFAULT_CASE, "physics", None);
    let e = errors(&text);
    assert_eq!(e.errors[0].key, "case.physics", "{e}");
}

#[test]
fn unknown_choice_lists_the_allowed_ones() {
    let text = edit(DEFAULT_CASE, "collision", Some("collision = \"mrt\""));
    let e = errors(&text);
    assert_eq!(e.errors[0].key, "fluid.collision", "{e}");
    assert!(e.to_string().contains("recursive_regularized"), "{e}");
}

/// The default case without its `fluid.arithmetic` line (it sets "f32").
fn without_arithmetic() -> String {
    edit(DEFAULT_CASE, "arithmetic", None)
}

#[test]
fn bad_arithmetic_is_refused_with_the_allowed_values() {
    let text = edit(
        &without_arithmetic(),
        "precision",
        Some("precision = \"f32\"\narithmetic = \"f16\""),
    );
    let e = errors(&text);
    assert_eq!(e.errors[0].key, "fluid.arithmetic", "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("f16") && msg.contains("f32") && msg.contains("f64"),
        "{e}"
    );
}

#[test]
fn f32_arithmetic_needs_f32_storage() {
    let text = edit(
        &without_arithmetic(),
        "precision",
        Some("precision = \"f64\"\narithmetic = \"f32\""),
    );
    let e = errors(&text);
    assert!(
        e.errors
            .iter()
            .any(|x| x.key == "fluid.arithmetic" && x.problem.contains("precision")),
        "{e}"
    );
    let ok = edit(
        &without_arithmetic(),
        "precision",
        Some("precision = \"f32\"\narithmetic = \"f32\""),
    );
    let case = Case::from_toml(&ok, "test.toml").expect("f32 arithmetic on f32 storage");
    assert_eq!(
        case.file.fluid.as_ref().unwrap().arithmetic,
        systole::case::Arithmetic::F32
    );
}

#[test]
fn key_of_another_variant_is_refused() {
    let text = edit(
        DEFAULT_CASE,
        "wall_thickness_mm",
        Some("wall_thickness_mm = 13.4\nbase_z_mm = 5.0"),
    );
    let e = errors(&text);
    assert!(
        e.errors
            .iter()
            .any(|x| x.key == "geometry.base_z_mm" && x.problem.contains("not used")),
        "{e}"
    );
}

#[test]
fn malformed_toml_reports_the_line() {
    let e = errors("[case\nname = 1\n");
    assert!(e.errors[0].problem.starts_with("malformed TOML"), "{e}");
    assert_eq!(e.errors[0].line, Some(1));
}

#[test]
fn output_directory_may_not_escape() {
    for bad in ["../elsewhere", "/tmp/x", "runs/../../x", ""] {
        let text = edit(
            DEFAULT_CASE,
            "interval_s",
            Some(&format!("interval_s = 0.01\ndirectory = {bad:?}")),
        );
        let e = errors(&text);
        assert!(
            e.errors.iter().any(|x| x.key == "output.directory"),
            "{bad}: {e}"
        );
    }
}

#[test]
fn fluid_only_case_refuses_solid_sections() {
    let text = edit(DEFAULT_CASE, "physics", Some("physics = \"fluid\""));
    let e = errors(&text);
    let keys: Vec<&str> = e.errors.iter().map(|x| x.key.as_str()).collect();
    assert!(
        keys.contains(&"geometry") && keys.contains(&"coupling") && keys.contains(&"fluid.cells"),
        "{e}"
    );
}

#[test]
fn max_load_increment_out_of_range_is_named() {
    let text = include_str!("../cases/dogbone_pull.toml");
    for bad in ["0", "1.5"] {
        let text = edit(
            text,
            "load_steps = 4",
            Some(&format!("load_steps = 4\nmax_load_increment = {bad}")),
        );
        let e = errors(&text);
        let err = &e.errors[0];
        assert_eq!(err.key, "solver.max_load_increment", "{e}");
        assert_eq!(err.value, bad);
        assert!(err.problem.contains("[0.0001, 1]"), "{e}");
    }
}

#[test]
fn stabilization_fraction_out_of_range_is_named() {
    let text = include_str!("../cases/dogbone_pull.toml");
    let text = edit(
        text,
        "load_steps = 4",
        Some("load_steps = 4\nstabilization_energy_fraction = 0.5"),
    );
    let e = errors(&text);
    let err = &e.errors[0];
    assert_eq!(err.key, "solver.stabilization_energy_fraction", "{e}");
    assert_eq!(err.value, "0.5");
    assert!(err.problem.contains("[0, 0.1]"), "{e}");
}

#[test]
fn self_contact_penalty_out_of_range_is_named() {
    let text = include_str!("../cases/dogbone_pull.toml");
    let text = edit(
        text,
        "load_steps = 4",
        Some("load_steps = 4\nself_contact_penalty = 0.01"),
    );
    let e = errors(&text);
    let err = &e.errors[0];
    assert_eq!(err.key, "solver.self_contact_penalty", "{e}");
    assert_eq!(err.value, "0.01");
    assert!(err.problem.contains("[0.1, 1000]"), "{e}");
    // exactly 0 switches the contact off and is accepted
    let off = edit(
        include_str!("../cases/dogbone_pull.toml"),
        "load_steps = 4",
        Some("load_steps = 4\nself_contact_penalty = 0"),
    );
    assert!(Case::from_toml(&off, "test.toml").is_ok());
}

#[test]
fn actuator_resolution_keys_are_checked() {
    let base = include_str!("../cases/seed1_endo_mid.toml");
    let with = |lines: &str| {
        edit(
            base,
            "transmural = 4",
            Some(&format!("transmural = 4\n{lines}")),
        )
    };
    let e = errors(&with("actuator_subpoints = 0"));
    let err = &e.errors[0];
    assert_eq!(err.key, "mesh.actuator_subpoints", "{e}");
    assert_eq!(err.value, "0");
    assert!(err.problem.contains("16"), "{e}");
    let e = errors(&with("actuator_volume = \"exact\""));
    let text = e.to_string();
    assert!(text.contains("actuator_volume"), "{e}");
    assert!(text.contains("sampled") && text.contains("nominal"), "{e}");
    let ok = with("actuator_subpoints = 5\nactuator_volume = \"nominal\"");
    let c = Case::from_toml(&ok, "test.toml").unwrap();
    let (d, _) = systole::run::myocardium::design(&c.file).unwrap();
    assert_eq!(d.subsamples, 5);
    assert_eq!(d.actuator_volume, fe::actuator::ActuatorVolume::Nominal);
}

#[test]
fn apex_cap_key_is_checked() {
    let lv = include_str!("../cases/seed1_endo_mid.toml");
    let with = |text: &str, lines: &str| {
        edit(
            text,
            "transmural = ",
            Some(&format!("transmural = 4\n{lines}")),
        )
    };
    // the case mesh (32 x 14 x 4) takes the square core
    let c = Case::from_toml(&with(lv, "apex = \"square\""), "test.toml").unwrap();
    let (d, _) = systole::run::myocardium::design(&c.file).unwrap();
    assert_eq!(d.mesh.apex, fe::mesh::ApexCap::Square);
    let (d, _) =
        systole::run::myocardium::design(&Case::from_toml(lv, "t.toml").unwrap().file).unwrap();
    assert_eq!(d.mesh.apex, fe::mesh::ApexCap::Pole);
    // 30 circumferential divisions: not a multiple of 8
    let odd = edit(lv, "circumferential = ", Some("circumferential = 30"));
    let e = errors(&with(&odd, "apex = \"square\""));
    let err = &e.errors[0];
    assert_eq!(err.key, "mesh.apex", "{e}");
    assert!(
        err.value.contains("30") && err.problem.contains("multiple of 8"),
        "{e}"
    );
    let e = errors(&with(lv, "apex = \"round\""));
    let text = e.to_string();
    assert!(text.contains("pole") && text.contains("square"), "{e}");
    // a tube has no apex to close
    let tube = include_str!("../cases/capped_tube_pressure.toml");
    let e = errors(&with(tube, "apex = \"square\""));
    assert_eq!(e.errors[0].key, "mesh.apex", "{e}");
}

#[test]
fn explicit_lv_keys_are_checked() {
    let base = include_str!("../cases/seed1_endo_mid_explicit.toml");
    // the first error of the case with the line starting `prefix` replaced
    let first =
        |prefix: &str, line: &str| errors(&edit(base, prefix, Some(line))).errors[0].clone();
    let err = first("damping_per_s = 60.0", "damping_per_s = -1.0");
    assert_eq!(err.key, "solver.damping_per_s", "{err:?}");
    assert_eq!(err.value, "-1");
    let err = first(
        "damping_per_s = 60.0",
        "damping_per_s = 60.0\nmass_scaling = 4.0",
    );
    assert_eq!(err.key, "solver.mass_scaling", "{err:?}");
    assert!(err.problem.contains("time.dt_s"), "{err:?}");
    let err = first("end_time_s = 0.6", "end_time_s = 0.2");
    assert_eq!(err.key, "time.end_time_s", "{err:?}");
    assert_eq!(err.value, "0.2");
    assert!(err.problem.contains("ramp_time_s = 0.3"), "{err:?}");
    let c = Case::from_toml(base, "test.toml").unwrap();
    match systole::run::myocardium::quasi_static_method(&c.file) {
        systole::run::myocardium::StructuralMethod::QuasiStatic(q) => {
            assert_eq!(q.ramp_time_s, 0.3);
            assert!((q.hold_time_s - 0.3).abs() < 1e-12);
            assert_eq!(q.target_time_step_s, Some(2e-5));
            assert_eq!(q.damping_per_s, 60.0);
        }
        m => panic!("{m:?}"),
    }
}
