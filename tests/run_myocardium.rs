//! `systole run` on a myocardium case (seed 1's control design on the
//! coarse CI mesh): prints dLVV, dLVP and rotation, writes HDF5, the time
//! series and the markers' CSV.

use std::process::Command;

/// `systole --json run` on the shipped case `name` with its mesh set to the
/// CI mesh (24 x 10 x 3), in `dir`; the printed figures.
fn run_on_ci_mesh(dir: &std::path::Path, name: &str) -> serde_json::Value {
    run_on_ci_mesh_with(dir, name, |t| t)
}

/// As [`run_on_ci_mesh`], with the case text edited by `edit` first.
fn run_on_ci_mesh_with(
    dir: &std::path::Path,
    name: &str,
    edit: impl Fn(String) -> String,
) -> serde_json::Value {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("cases")
            .join(name),
    )
    .unwrap()
    .replace(
        "circumferential = 32\nlongitudinal = 14\ntransmural = 4",
        "circumferential = 24\nlongitudinal = 10\ntransmural = 3",
    );
    assert!(text.contains("circumferential = 24"));
    let text = edit(text);
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_systole"))
        .args(["--json", "run", p.to_str().unwrap()])
        .current_dir(dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{name}: {stderr}");
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn seed1_control_case_runs_both_cavity_modes_and_writes_output() {
    let tmp = tempfile::tempdir().unwrap();
    let v = run_on_ci_mesh(tmp.path(), "seed1_control.toml");
    let dlvv = v["dlvv_pct"].as_f64().unwrap();
    let dlvp = v["dlvp_mmhg"].as_f64().unwrap();
    let rot = v["rotation_subapical_mean_deg"].as_f64().unwrap();
    let sd = v["rotation_subapical_sd_deg"].as_f64().unwrap();
    println!("dLVV {dlvv} %, dLVP {dlvp} mmHg, rotation {rot} +- {sd} deg");
    // the same design as fe's trend tests (s = 0.3 there, 0.3116 here): a
    // unit slip (mm, MPa, mmHg) would move these by orders of magnitude
    assert!(dlvv > 20.0 && dlvv < 60.0, "{dlvv}");
    assert!(dlvp > 50.0 && dlvp < 300.0, "{dlvp}");
    assert!(
        rot.abs() < 1e-6 && sd < 1e-6,
        "axisymmetric design: no rotation"
    );
    // the self-penetration check of the endocardium is reported, for both solves
    assert_eq!(v["endocardial_penetration_pairs"].as_f64(), Some(0.0));
    assert_eq!(
        v["blocked_endocardial_penetration_max_mm"].as_f64(),
        Some(0.0)
    );
    let dir = tmp.path().join("runs/seed1_control");
    for f in [
        "snap_000000.h5",
        "snap_000001.h5",
        "run.xdmf",
        "timeseries.h5",
        "markers.csv",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let csv = std::fs::read_to_string(dir.join("markers.csv")).unwrap();
    assert!(csv.starts_with(
        "time_s,activation,subapical_1_x_m,subapical_1_y_m,subapical_1_z_m,subapical_1_rotation_deg"
    ));
    assert_eq!(csv.lines().count(), 3);
}

/// `solver.kind = "explicit"` on an LV case: the seeds' quasi-static
/// explicit procedure, which must end at the static case's equilibrium
/// (endo + mid on the CI mesh, both cavity modes). The explicit end state
/// is at rest to 1e-3 of the activation's force scale (the run refuses
/// anything else), so 2e-3 relative is allowed; measured 1e-4 (fe's
/// `tests/quasi_static.rs`).
#[test]
fn explicit_lv_case_ends_at_the_static_equilibrium() {
    let tmp = tempfile::tempdir().unwrap();
    let ci = |name| run_on_ci_mesh(tmp.path(), name);
    let st = ci("seed1_endo_mid.toml");
    let ex = ci("seed1_endo_mid_explicit.toml");
    for k in ["dlvv_pct", "dlvp_mmhg", "rotation_subapical_mean_deg"] {
        let (a, b) = (ex[k].as_f64().unwrap(), st[k].as_f64().unwrap());
        println!("{k}: explicit {a}, static {b}");
        assert!(
            (a - b).abs() < 2e-3 * b.abs(),
            "{k}: explicit {a}, static {b}"
        );
    }
    for k in [
        "explicit_out_of_balance_ratio",
        "blocked_explicit_out_of_balance_ratio",
    ] {
        assert!(ex[k].as_f64().unwrap() < 1e-3, "{k}: {}", ex[k]);
    }
    assert!(ex["explicit_ramp_kinetic_fraction"].as_f64().unwrap() < 0.01);
    assert!(ex.get("newton_iterations").is_none());
}

/// `solver.max_load_increment` caps the static solver's increments, so the
/// blocked pressure's maximum is sampled at that spacing: seed 1's
/// optimized design on the CI mesh has its maximum between the load steps
/// at 0.25 and 0.75 of the activation with the default stepping, and
/// between steps at most 2 x 0.05 apart with the cap. Both find the same
/// pressure at the sample 0.5 (the load path is path-independent up to the
/// maximum: 314.67 mmHg, fe's `tests/myocardium_core.rs`), which the
/// capped run's maximum cannot fall below.
#[test]
fn max_load_increment_samples_the_blocked_maximum_finely() {
    let tmp = tempfile::tempdir().unwrap();
    let default = run_on_ci_mesh(tmp.path(), "seed1_optimized.toml");
    let capped = run_on_ci_mesh_with(tmp.path(), "seed1_optimized.toml", |t| {
        assert!(!t.contains("[solver]"));
        t + "\n[solver]\nkind = \"static\"\nmax_load_increment = 0.05\n"
    });
    let width = |v: &serde_json::Value| {
        v["dlvp_peak_step_above_activation"].as_f64().unwrap()
            - v["dlvp_peak_step_below_activation"].as_f64().unwrap()
    };
    let (w_default, w_capped) = (width(&default), width(&capped));
    println!("peak bracket widths: default {w_default}, capped {w_capped}");
    assert!(w_default > 0.2, "{w_default}");
    assert!(w_capped <= 0.1 + 1e-9, "{w_capped}");
    let peak = |v: &serde_json::Value| v["dlvp_peak_mmhg"].as_f64().unwrap();
    assert!(
        peak(&capped) >= peak(&default) - 1e-6,
        "{} {}",
        peak(&capped),
        peak(&default)
    );
}
