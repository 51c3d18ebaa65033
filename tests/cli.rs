//! The command line: exit codes and messages (0 ok, 1 run failure, 2 bad input).

use std::process::Command;

fn systole(args: &[&str], dir: &std::path::Path) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_systole"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the systole binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn cases_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases")
}

fn write_bad(dir: &std::path::Path, name: &str, from: &str, to: &str) -> std::path::PathBuf {
    let text = systole::case::DEFAULT_CASE.replacen(from, to, 1);
    assert_ne!(
        text,
        systole::case::DEFAULT_CASE,
        "edit {from:?} did not apply"
    );
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn check_accepts_every_shipped_case() {
    let tmp = tempfile::tempdir().unwrap();
    let mut args = vec!["check".to_string()];
    for e in std::fs::read_dir(cases_dir()).unwrap() {
        let p = e.unwrap().path();
        if p.extension().and_then(|x| x.to_str()) == Some("toml") {
            args.push(p.display().to_string());
        }
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, stdout, stderr) = systole(&args, tmp.path());
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    assert!(stdout.contains("valid"));
}

#[test]
fn check_prints_lattice_quantities_as_json() {
    let tmp = tempfile::tempdir().unwrap();
    let p = cases_dir().join("systolic_optimized.toml");
    let (code, stdout, stderr) = systole(&["--json", "check", p.to_str().unwrap()], tmp.path());
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let tau = v[0]["lattice_tau"].as_f64().unwrap();
    // nu = 0.0035/1050 m2/s, dt = 2e-5 s, dx = 1.6 mm: tau = 3 nu dt/dx^2 + 1/2.
    let expect = 3.0 * (0.0035 / 1050.0) * 2e-5 / (1.6e-3f64).powi(2) + 0.5;
    assert!((tau - expect).abs() < 1e-12, "{tau} vs {expect}");
    // the case's 0.46 lattice spacings of 1.6 mm
    let retraction = v[0]["marker_retraction_mm"].as_f64().unwrap();
    assert!((retraction - 0.46 * 1.6).abs() < 1e-12, "{retraction}");
}

#[test]
fn bad_case_exits_2_and_names_the_key() {
    let tmp = tempfile::tempdir().unwrap();
    let bad = [
        (
            "unknown.toml",
            "wall_thickness_mm = 13.4",
            "wall_thickness_mm = 13.4\ncolour = 1",
            "geometry.colour",
        ),
        (
            "unit.toml",
            "wall_thickness_mm = 13.4",
            "wall_thickness_cm = 1.34",
            "wall_thickness_mm",
        ),
        (
            "range.toml",
            "helix_angle_deg = -60.0",
            "helix_angle_deg = -160.0",
            "actuators[0].helix_angle_deg",
        ),
        (
            "section.toml",
            concat!(
                "[outlet]\nkind = \"orifice\"\norifice_diameter_mm = 22.0\n",
                "# time the valve takes to open [ms]: 0 = at once, seed 1's ideal valve (a real aortic valve\n",
                "# opens in about 30 ms: cases/README.md, \"The finite-time valve opening\")\n",
                "valve_opening_time_ms = 0.0\n",
            ),
            "",
            "`outlet`",
        ),
        (
            "opening.toml",
            "valve_opening_time_ms = 0.0",
            "valve_opening_time_ms = 150.0",
            "outlet.valve_opening_time_ms",
        ),
        (
            "retraction.toml",
            "marker_retraction_cells = 0.46",
            "marker_retraction_cells = 1.5",
            "coupling.marker_retraction_cells",
        ),
        ("syntax.toml", "[geometry]", "[geometry", "malformed TOML"),
        ("mach.toml", "dt_s = 2.0e-5", "dt_s = 2.0e-4", "Mach number"),
    ];
    for (name, from, to, needle) in bad {
        let p = write_bad(tmp.path(), name, from, to);
        let (code, _out, err) = systole(&["check", p.to_str().unwrap()], tmp.path());
        assert_eq!(code, 2, "{name}: {err}");
        assert!(err.contains(needle), "{name}: {needle:?} not in: {err}");
        let (code, _out, err) = systole(&["run", p.to_str().unwrap()], tmp.path());
        assert_eq!(code, 2, "run {name}: {err}");
    }
}

#[test]
fn missing_case_file_exits_2() {
    let tmp = tempfile::tempdir().unwrap();
    let (code, _, err) = systole(&["check", "no/such/case.toml"], tmp.path());
    assert_eq!(code, 2);
    assert!(err.contains("cannot read"), "{err}");
}

#[test]
fn bad_arguments_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    assert_eq!(systole(&["frobnicate"], tmp.path()).0, 2);
    assert_eq!(systole(&["validate", "no-such-problem"], tmp.path()).0, 2);
    assert_eq!(systole(&["bench", "no-such-bench"], tmp.path()).0, 2);
}

#[test]
fn run_without_a_case_starts_the_default_systolic_case() {
    use std::io::BufRead as _;
    let tmp = tempfile::tempdir().unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_systole"))
        .arg("run")
        .current_dir(tmp.path())
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    // the whole coarse run takes about an hour: check that it starts, then stop it
    let mut seen = Vec::new();
    for line in std::io::BufReader::new(stderr).lines().take(20) {
        let line = line.unwrap();
        let done = line.starts_with("fsi: fluid");
        seen.push(line);
        if done {
            break;
        }
    }
    let _ = child.kill();
    let _ = child.wait();
    let text = seen.join("\n");
    assert!(text.contains("systolic_optimized"), "{text}");
    assert!(
        text.contains("fsi: fluid") && text.contains("15000 steps"),
        "{text}"
    );
}
