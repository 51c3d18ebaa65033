//! `systole run` on the systolic FSI case at a CI size: seed 1's optimized
//! design with a 3.2 mm lattice (dt 4e-5 s: the same dx/dt, so the same
//! lattice bulk modulus and Mach number as the 1.6 mm case) through the
//! isovolumetric phase into the ejection; and the coupling's fault stop.

use std::path::Path;
use std::process::Command;

/// The optimized case with `edits` applied (each must match once).
fn case_text(edits: &[(&str, &str)]) -> String {
    let mut text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/systolic_optimized.toml"),
    )
    .unwrap();
    for (from, to) in edits {
        assert_eq!(text.matches(from).count(), 1, "{from}");
        text = text.replace(from, to);
    }
    text
}

fn run(text: &str, dir: &Path) -> (Option<i32>, serde_json::Value, String) {
    let p = dir.join("case.toml");
    std::fs::write(&p, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_systole"))
        .args(["--json", "run", p.to_str().unwrap()])
        .current_dir(dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    let v = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
    (out.status.code(), v, stderr)
}

const CI_SIZE: [(&str, &str); 5] = [
    ("dx_mm = 1.6", "dx_mm = 3.2"),
    ("dt_s = 2.0e-5", "dt_s = 4.0e-5"),
    ("end_time_s = 0.3", "end_time_s = 0.08"),
    ("count = 20000", "count = 3000"),
    ("interval_s = 0.01", "interval_s = 0.04"),
];

#[test]
fn coarse_systole_opens_the_valve_once_and_ejects_what_the_wall_displaces() {
    let tmp = tempfile::tempdir().unwrap();
    let (code, v, stderr) = run(&case_text(&CI_SIZE), tmp.path());
    assert_eq!(code, Some(0), "{stderr}");
    let f = |k: &str| {
        v[k].as_f64()
            .unwrap_or_else(|| panic!("{k} missing in {v}"))
    };
    println!("{v:#}");
    assert_eq!(f("valve_openings"), 1.0);
    // isovolumetric: the lattice's bulk modulus (2.24 MPa) needs 0.48 % to
    // reach 80 mmHg; the rest is leakage through the diffuse wall
    let iso = f("isovolumetric_volume_change_pct");
    assert!(
        iso > 0.3 && iso < 1.0,
        "isovolumetric volume change {iso} %"
    );
    // the pressure that opened the valve is at least the aortic pressure
    assert!(f("peak_lv_pressure_mmhg") > 80.0);
    // the leakage check: ejected through the valve vs displaced by the wall
    let (ef_v, ef_q) = (
        f("ejection_fraction_volume_pct"),
        f("ejection_fraction_outflow_pct"),
    );
    assert!(ef_v > 1.0, "no ejection: EF {ef_v} %");
    assert!(
        (ef_v - ef_q).abs() < 0.1 * ef_v,
        "EF from volume {ef_v} % vs from outflow {ef_q} %"
    );
    assert!(f("coupling_iterations_max") <= 20.0);
    let dir = tmp.path().join("runs/systolic_optimized");
    for file in [
        "snap_000000.h5",
        "run.xdmf",
        "timeseries.h5",
        "summary.json",
        "pressures.png",
        "volume.png",
        "pv_loop.png",
        "tawss_bullseye.png",
    ] {
        assert!(dir.join(file).is_file(), "{file} missing");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let iters = summary["coupling_iterations_per_step"].as_array().unwrap();
    assert_eq!(iters.len(), 2000, "one entry per fluid step");
}

/// A coupling iteration that cannot converge stops the run with its cause
/// (exit 1) and names the last good snapshot.
#[test]
fn a_diverging_coupling_iteration_stops_with_its_cause() {
    let tmp = tempfile::tempdir().unwrap();
    let mut edits = CI_SIZE.to_vec();
    edits.push((
        "interface_tolerance = 1.0e-3",
        "interface_tolerance = 1.0e-12",
    ));
    edits.push(("max_sub_iterations = 20", "max_sub_iterations = 2"));
    let (code, _, stderr) = run(&case_text(&edits), tmp.path());
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("did not converge"), "{stderr}");
    assert!(stderr.contains("last good snapshot"), "{stderr}");
    assert!(
        tmp.path()
            .join("runs/systolic_optimized/snap_000000.h5")
            .is_file()
    );
}
