//! `systole run` on a structural case: the case is mapped onto the fe crate
//! in SI units, solved, and written as HDF5 + XDMF.

use std::process::Command;

#[test]
fn land_p3_case_runs_and_writes_output() {
    let tmp = tempfile::tempdir().unwrap();
    let case =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/land2015_p3_active.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_systole"))
        .args(["--json", "run", case.to_str().unwrap()])
        .current_dir(tmp.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let endo = v["apex_endo_z_mm"].as_f64().unwrap();
    let epi = v["apex_epi_z_mm"].as_f64().unwrap();
    // A check of the case-to-SI mapping (kPa, mm, degrees), not of the
    // element: a unit slip moves the apex by orders of magnitude. The coarse
    // mesh of the case (16 x 10 x 2) sits within 10 % of the published
    // centres (Land 2015: endo -12.0 to -12.5, epi -15.2 to -15.5 mm);
    // `systole validate land2015` compares converged meshes with the spread.
    assert!((endo + 12.25).abs() < 0.1 * 12.25, "apex endo z {endo} mm");
    assert!((epi + 15.35).abs() < 0.1 * 15.35, "apex epi z {epi} mm");
    let dir = tmp.path().join("runs/land2015_p3_active");
    for f in [
        "snap_000000.h5",
        "snap_000001.h5",
        "run.xdmf",
        "timeseries.h5",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let info = Command::new(env!("CARGO_BIN_EXE_systole"))
        .args(["info", dir.join("snap_000001.h5").to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&info.stdout);
    assert!(info.status.success());
    assert!(
        text.contains("/solid/node_fields/displacement") && text.contains("cauchy_stress"),
        "{text}"
    );
}

#[test]
fn structural_case_with_a_missing_capability_exits_1() {
    let tmp = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/land2015_p2_inflation.toml"),
    )
    .unwrap()
    .replace("kind = \"fixed_base\"", "kind = \"flexible_band\"\nstiffness_kpa_per_mm = 1.0\nband_start_mm = 5.0\nband_end_mm = 10.0");
    let p = tmp.path().join("band.toml");
    std::fs::write(&p, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_systole"))
        .args(["run", p.to_str().unwrap()])
        .current_dir(tmp.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("flexible-band support"), "{stderr}");
}
