//! `systole run` on a structural case: the case is mapped onto the fe crate
//! in SI units, solved, and written as HDF5 + XDMF.

use std::process::{Command, Output};

mod run_support;
use run_support::run_shipped_case;

/// `systole ARGS` run in `dir`.
fn systole(dir: &std::path::Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_systole"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

#[test]
fn land_p3_case_runs_and_writes_output() {
    let tmp = tempfile::tempdir().unwrap();
    let case =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/land2015_p3_active.toml");
    let out = systole(tmp.path(), &["--json", "run", case.to_str().unwrap()]);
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
    let out = systole(tmp.path(), &["run", p.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("flexible-band support"), "{stderr}");
}

#[test]
fn dogbone_case_gauge_force_matches_uniaxial_neo_hookean() {
    let v = run_shipped_case("dogbone_pull.toml");
    let l = v["gauge_stretch"].as_f64().unwrap();
    let s = v["gauge_nominal_stress_kpa"].as_f64().unwrap();
    // the case's material: C10 = 11.3333 kPa, D1 = 1.96 / MPa (mm, MPa and
    // kPa keys mapped to SI by the run)
    let p1 = fe::verification::neo_hookean_uniaxial_nominal(11_333.3, 1.96e-6, l) / 1e3;
    println!("gauge stretch {l}, nominal stress {s} kPa, analytic {p1} kPa");
    assert!(l > 1.15 && l < 1.4, "gauge stretch {l}");
    // uniaxial stress in the gauge section far from the fillets: the end
    // effects decay over about a width, the middle half is 1.4 widths away
    assert!(((s - p1) / p1).abs() < 1e-3, "{s} kPa vs {p1} kPa");
}

#[test]
fn capped_tube_case_matches_lame_at_mid_length() {
    let v = run_shipped_case("capped_tube_pressure.toml");
    let (mu, k) = (2.0 * 11_333.3, 2.0 / 1.96e-6);
    let e = 9.0 * k * mu / (3.0 * k + mu);
    let nu = (3.0 * k - 2.0 * mu) / (2.0 * (3.0 * k + mu));
    let mut hoop = 0.0;
    for (name, r) in [("inner", 10e-3), ("outer", 13e-3)] {
        let (u, ez) = fe::verification::lame_closed_cylinder(100.0, 10e-3, 13e-3, e, nu, r);
        let fe_u = v[format!("{name}_radial_displacement_mid_um")]
            .as_f64()
            .unwrap()
            * 1e-6;
        println!("{name}: {fe_u} m vs Lame {u} m");
        // polygonal circumference and 2 cells through the wall
        assert!(((fe_u - u) / u).abs() < 0.02, "{name}: {fe_u} vs {u}");
        hoop = f64::max(hoop, u / r);
        // nearly incompressible: the closed-end axial strain A (1 - 2 nu) / E
        // is a small difference (4.7e-5, against 5.5e-3 hoop), of the order
        // of the neglected second-order strains, so it is compared on the
        // hoop-strain scale; an open end would give -2 nu A / E = -2.1e-3
        let fe_ez = v["axial_strain_mid"].as_f64().unwrap();
        assert!(
            (fe_ez - ez).abs() < 0.05 * hoop,
            "axial strain {fe_ez} vs {ez}"
        );
    }
}

/// The capped-tube case with the caps removed (`capped = false`), written to a
/// temporary folder; `support` replaces the case's `[support]` section.
fn open_tube_case(dir: &std::path::Path, support: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/capped_tube_pressure.toml"),
    )
    .unwrap()
    .replace("capped = true", "capped = false")
    .replace("[support]\nkind = \"pinned_axis\"\n", support);
    let p = dir.join("open_tube.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn open_tube_case_runs_with_its_default_support_and_matches_lame() {
    // no [support]: an open tube defaults to clamped_end, its z = 0 end
    let tmp = tempfile::tempdir().unwrap();
    let p = open_tube_case(tmp.path(), "");
    let out = systole(tmp.path(), &["--json", "run", p.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let u_in = v["inner_radial_displacement_mid_um"].as_f64().unwrap() * 1e-6;
    // Lame, open ends (axial stress 0), small strain: E and nu of the
    // neo-Hookean law at the reference state (mu = 2 C10, K = 2 / D1)
    let (mu, k) = (2.0 * 11_333.3, 2.0 / 1.96e-6);
    let e = 9.0 * k * mu / (3.0 * k + mu);
    let nu = (3.0 * k - 2.0 * mu) / (2.0 * (3.0 * k + mu));
    let (a, b, p_in) = (10e-3f64, 13e-3f64, 100.0);
    let lame = p_in * a / (e * (b * b - a * a)) * ((1.0 - nu) * a * a + (1.0 + nu) * b * b);
    // the clamp at z = 0 decays over about sqrt(R t) = 6 mm, mid-length is 30 mm
    // away; 24 sides and 2 cells through the wall as in the capped case (2 %)
    let rel = (u_in - lame) / lame;
    assert!(
        rel.abs() < 0.03,
        "inner {u_in:e} m vs Lame {lame:e} m ({rel:+.4})"
    );
}

#[test]
fn open_tube_with_a_support_it_cannot_have_names_the_key_and_the_allowed_value() {
    let tmp = tempfile::tempdir().unwrap();
    let p = open_tube_case(tmp.path(), "[support]\nkind = \"fixed_base\"\n");
    let out = systole(tmp.path(), &["run", p.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("support.kind")
            && stderr.contains("fixed_base")
            && stderr.contains("clamped_end"),
        "{stderr}"
    );
}
