//! `systole run` on the systolic FSI cases at a CI size: seed 1's optimized
//! and control designs with a 3.2 mm lattice (dt 4e-5 s: the same dx/dt, so
//! the same lattice bulk modulus and Mach number as the 1.6 mm cases), the
//! whole 0.3 s systole; the systolic regression against stored values; and
//! the coupling's fault stop.
//!
//! The stored values and their tolerances are in [`OPTIMIZED`] and
//! [`CONTROL`]; where they come from is said there and in cases/README.md
//! ("Systolic FSI cases").

use std::path::{Path, PathBuf};
use std::process::Command;

/// The case `file` in cases/ with `edits` applied (each must match once).
fn case_text(file: &str, edits: &[(&str, &str)]) -> String {
    let mut text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("cases")
            .join(file),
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

/// The CI size: a 3.2 mm lattice at the 1.6 mm cases' dx/dt, 3000 particles
/// (binomial standard error of a fraction near 0.5: 0.9 points), snapshots
/// every 0.1 s. Everything else is the case file's.
const CI_SIZE: [(&str, &str); 4] = [
    ("dx_mm = 1.6", "dx_mm = 3.2"),
    ("dt_s = 2.0e-5", "dt_s = 4.0e-5"),
    ("count = 20000", "count = 3000"),
    ("interval_s = 0.01", "interval_s = 0.1"),
];

/// A stored figure of the CI-size run: value and allowed absolute change.
struct Stored {
    key: &'static str,
    value: f64,
    tolerance: f64,
}

/// The optimized design at the CI size, as measured by `systole run` on
/// this configuration (2026-12-23, the markers retracted by the kernel's
/// effective wall offset, 0.46 h). Each tolerance is twice the figure's
/// change between dt 4e-5 s and 5e-5 s at 3.2 mm (a time-step study; it
/// also moves the lattice's bulk modulus and Mach number), but at least a
/// floor: EF 1 point, peak LVP 2 mmHg, rotation 0.5 deg, the fractions 2
/// points (three binomial standard errors with 3000 particles). Measured
/// changes (optimized; control): EF_V +0.01; -0.06, peak LVP +4.15; -0.19
/// mmHg, rotation +0.03; -0.02 deg, low-velocity fraction at peak
/// ejection +0.75; +0.23 points. The low-TAWSS area is the boundary-layer
/// model's (`metrics.wss_model = "boundary_layer"`, 2026-12-24): 0.00 and
/// 0.106 % at dt 4e-5 s, 0.00 and 0.107 % at 5e-5 s, so its tolerance
/// is the floor. (With the extrapolated WSS, before: 40.33 and 49.09 %,
/// changes -0.01 and +9.51 points. With the markers on the endocardium,
/// before 2026-12-23: EF_V 52.65 and 19.31 %, peak LVP 126.50 and 115.87
/// mmHg, low-velocity 40.62 and 66.32 %, low-TAWSS 32.68 and 38.62 %.)
const OPTIMIZED: [Stored; 5] = [
    Stored {
        key: "ejection_fraction_volume_pct",
        value: 52.66,
        tolerance: 1.0,
    },
    Stored {
        key: "peak_lv_pressure_mmhg",
        value: 126.75,
        tolerance: 8.3,
    },
    Stored {
        key: "rotation_deg",
        value: 11.18,
        tolerance: 0.5,
    },
    Stored {
        key: "low_velocity_fraction_pct",
        value: 40.07,
        tolerance: 2.0,
    },
    Stored {
        key: "low_tawss_area_pct",
        value: 0.0,
        tolerance: 2.0,
    },
];

/// The control design at the CI size (tolerances as for [`OPTIMIZED`]).
const CONTROL: [Stored; 5] = [
    Stored {
        key: "ejection_fraction_volume_pct",
        value: 19.36,
        tolerance: 1.0,
    },
    Stored {
        key: "peak_lv_pressure_mmhg",
        value: 115.73,
        tolerance: 2.0,
    },
    Stored {
        key: "rotation_deg",
        value: -0.21,
        tolerance: 0.5,
    },
    Stored {
        key: "low_velocity_fraction_pct",
        value: 69.83,
        tolerance: 2.0,
    },
    Stored {
        key: "low_tawss_area_pct",
        value: 0.11,
        tolerance: 2.0,
    },
];

fn figure(v: &serde_json::Value, k: &str) -> f64 {
    v[k].as_f64()
        .unwrap_or_else(|| panic!("{k} missing in {v}"))
}

/// Every stored figure that is off by more than its tolerance.
fn off_stored(name: &str, v: &serde_json::Value, stored: &[Stored]) -> Vec<String> {
    stored
        .iter()
        .filter_map(|s| {
            let x = figure(v, s.key);
            ((x - s.value).abs() > s.tolerance).then(|| {
                format!(
                    "{name}: {} = {x:.3}, stored {:.3} +- {:.3}",
                    s.key, s.value, s.tolerance
                )
            })
        })
        .collect()
}

/// The checks every systole must pass, whatever the design.
fn check_systole(name: &str, v: &serde_json::Value, dir: &Path) {
    let f = |k: &str| figure(v, k);
    assert_eq!(f("valve_openings"), 1.0, "{name}");
    // isovolumetric: the lattice's bulk modulus (2.24 MPa) needs 0.48 % to
    // reach 80 mmHg; the rest is leakage through the diffuse wall
    let iso = f("isovolumetric_volume_change_pct");
    assert!(
        iso > 0.3 && iso < 1.0,
        "{name}: isovolumetric volume change {iso} %"
    );
    // the leakage check: the volume the wall displaced against the volume
    // that left through the valve plus the volume the compressible lattice
    // fluid holds at the end-systolic pressure (V p / K)
    let leak = f("leakage_compression_corrected_pct");
    assert!(leak < 2.0, "{name}: leakage {leak} % (2 % allowed)");
    assert!(f("coupling_iterations_max") <= 20.0, "{name}");
    // the wall kept its distance from the grid's faces (kernel + 1 node)
    assert!(f("grid_clearance_min_mm") > 3.0 * 3.2, "{name}");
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
        assert!(dir.join(file).is_file(), "{name}: {file} missing");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let iters = summary["coupling_iterations_per_step"].as_array().unwrap();
    assert_eq!(iters.len(), 7500, "{name}: one entry per fluid step");
}

/// Both designs over the whole systole at the CI size, side by side (one
/// process each): (name, exit code, figures, stderr, run folder).
fn run_both_designs(
    tmp: &Path,
) -> Vec<(
    &'static str,
    Option<i32>,
    serde_json::Value,
    String,
    PathBuf,
)> {
    let designs = [
        ("optimized", "systolic_optimized"),
        ("control", "systolic_control"),
    ];
    std::thread::scope(|s| {
        let handles: Vec<_> = designs
            .iter()
            .map(|&(name, case)| {
                let dir = tmp.join(name);
                std::fs::create_dir_all(&dir).unwrap();
                let text = case_text(&format!("{case}.toml"), &CI_SIZE);
                s.spawn(move || {
                    let (code, v, stderr) = run(&text, &dir);
                    (name, code, v, stderr, dir.join("runs").join(case))
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    })
}

/// The systolic regression: both designs against the stored figures, the
/// checks every systole must pass, and seed 1's thrombogenicity ranking:
/// the optimized design has the lower low-velocity fraction at peak
/// ejection (the last sample with the valve open: the largest ejected
/// volume, which seed 1's figure 11B calls the end of systole) and the
/// lower low-TAWSS area, and the higher TAWSS quartiles (area-weighted).
#[test]
fn systolic_regression_control_and_optimized() {
    let tmp = tempfile::tempdir().unwrap();
    let results = run_both_designs(tmp.path());
    let mut off = Vec::new();
    for (name, code, v, stderr, dir) in &results {
        assert_eq!(*code, Some(0), "{name}: {stderr}");
        println!("{name}: {v:#}");
        check_systole(name, v, dir);
        let stored: &[Stored] = if *name == "optimized" {
            &OPTIMIZED
        } else {
            &CONTROL
        };
        off.extend(off_stored(name, v, stored));
    }
    assert!(off.is_empty(), "{}", off.join("\n"));
    let (opt, ctl) = (&results[0].2, &results[1].2);
    for k in ["low_tawss_area_pct", "low_velocity_fraction_pct"] {
        assert!(
            figure(opt, k) < figure(ctl, k),
            "{k}: optimized {} not below control {}",
            figure(opt, k),
            figure(ctl, k)
        );
    }
    // with nearly all of both walls above 0.2 Pa, the ranking shows in the
    // distribution: the optimized design's wall is the better washed
    for k in ["tawss_p25_pa", "tawss_median_pa"] {
        assert!(
            figure(opt, k) > figure(ctl, k),
            "{k}: optimized {} not above control {}",
            figure(opt, k),
            figure(ctl, k)
        );
    }
}

/// The strongly coupled scheme over the real solvers (immersed boundary with
/// the warm-started forcing, explicit FE) from wall/blood density ratio 0.5
/// to 2: the optimized design at the CI size with the matrix at 535 and
/// 2100 kg/m^3 (blood 1050) runs the whole systole within the iteration cap
/// and passes every systole's checks, and its ejection fraction, which the
/// wall's inertia barely moves on the systole's time scale, stays within the
/// regression's tolerance of the stored one. Measured (2026-12-15, markers on the endocardium): EF_V
/// 52.67 % and 52.64 % (stored 52.65 % at 1070), coupling passes per step
/// 2.02 and 1.53 (maximum 10 and 7).
#[test]
fn the_coupled_systole_is_stable_from_density_ratio_half_to_two() {
    let tmp = tempfile::tempdir().unwrap();
    std::thread::scope(|s| {
        let handles: Vec<_> = ["535.0", "2100.0"]
            .iter()
            .map(|&rho| {
                let dir = tmp.path().join(rho);
                std::fs::create_dir_all(&dir).unwrap();
                let mut edits = CI_SIZE.to_vec();
                let density = format!("density_kg_m3 = {rho}");
                edits.push(("density_kg_m3 = 1070.0", &density));
                let text = case_text("systolic_optimized.toml", &edits);
                s.spawn(move || {
                    let (code, v, stderr) = run(&text, &dir);
                    assert_eq!(code, Some(0), "matrix density {rho}: {stderr}");
                    let name = format!("matrix density {rho}");
                    check_systole(&name, &v, &dir.join("runs/systolic_optimized"));
                    let ef = figure(&v, "ejection_fraction_volume_pct");
                    let stored = &OPTIMIZED[0];
                    assert_eq!(stored.key, "ejection_fraction_volume_pct");
                    assert!(
                        (ef - stored.value).abs() <= stored.tolerance,
                        "{name}: EF {ef} %, stored {} +- {}",
                        stored.value,
                        stored.tolerance
                    );
                })
            })
            .collect();
        for h in handles {
            h.join().unwrap();
        }
    });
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
    let (code, _, stderr) = run(&case_text("systolic_optimized.toml", &edits), tmp.path());
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("did not converge"), "{stderr}");
    assert!(stderr.contains("last good snapshot"), "{stderr}");
    assert!(
        tmp.path()
            .join("runs/systolic_optimized/snap_000000.h5")
            .is_file()
    );
}
