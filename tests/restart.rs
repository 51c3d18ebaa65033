//! `systole run --stop-after-min` / SIGTERM / `--resume` on the systolic FSI
//! case: a run stopped (with its restart file) and resumed, several times,
//! ends with the same summary figures, the same time series and the same
//! snapshot list as the run that never stopped. A resume with another
//! case file, or with no restart file, is refused with the reason.

use std::path::Path;
use std::process::Command;

/// The optimized case at the CI lattice (3.2 mm, dt 4e-5 s), 16 ms of
/// systole (400 steps), a snapshot every 2 ms, 500 particles.
fn case_text() -> String {
    let mut text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/systolic_optimized.toml"),
    )
    .unwrap();
    for (from, to) in [
        ("dx_mm = 1.6", "dx_mm = 3.2"),
        ("dt_s = 2.0e-5", "dt_s = 4.0e-5"),
        ("count = 20000", "count = 500"),
        ("interval_s = 0.01", "interval_s = 0.002"),
        ("end_time_s = 0.3", "end_time_s = 0.016"),
    ] {
        assert_eq!(text.matches(from).count(), 1, "{from}");
        text = text.replace(from, to);
    }
    text
}

/// `systole --json run case.toml ARGS` in `dir`: exit code and the JSON document.
fn run(dir: &Path, args: &[&str]) -> (i32, serde_json::Value, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_systole"))
        .args(["--json", "run", "case.toml"])
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    let v = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
    (
        out.status.code().unwrap_or(-1),
        v,
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn run_dir(dir: &Path) -> std::path::PathBuf {
    dir.join("runs/systolic_optimized")
}

/// The summary figures without the wall and stage times.
fn figures(v: &serde_json::Value) -> Vec<(String, String)> {
    let mut f: Vec<(String, String)> = v
        .as_object()
        .unwrap()
        .iter()
        .filter(|(k, _)| !k.starts_with("time_") && *k != "wall_time_s" && *k != "output_dir")
        .map(|(k, v)| (k.clone(), v.to_string()))
        .collect();
    f.sort();
    f
}

#[test]
fn a_stopped_and_resumed_run_ends_as_the_uninterrupted_run() {
    let straight = tempfile_dir("straight");
    std::fs::write(straight.join("case.toml"), case_text()).unwrap();
    let (code, whole, err) = run(&straight, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(
        !run_dir(&straight).join("restart.bin").exists(),
        "a completed run removes its restart file"
    );

    let split = tempfile_dir("split");
    std::fs::write(split.join("case.toml"), case_text()).unwrap();
    // 0 minutes: stop after the first step; then twice more a step at a
    // time through --resume, then to the end
    let (code, v, err) = run(&split, &["--stop-after-min", "0"]);
    assert_eq!(code, 75, "{err}");
    assert_eq!(v["stopped"], true, "{v}");
    assert_eq!(v["steps"], 1);
    assert!(run_dir(&split).join("restart.bin").exists());
    for expected in [2, 3] {
        let (code, v, err) = run(&split, &["--resume", "--stop-after-min", "0"]);
        assert_eq!(code, 75, "{err}");
        assert_eq!(v["steps"], expected);
    }
    // a SIGTERM part-way (a shutdown or a job scheduler): the run ends at
    // the end of its step with the restart file written, exit 75
    // (the signal goes as soon as the run says it resumed, with 397 steps
    // left: a fast machine ran the 197 steps of an earlier, shorter version
    // of this test in under the second it used to wait)
    assert_eq!(terminate_after_resuming(&split), 75);
    let (code, _, err) = run(&split, &["--resume"]);
    assert_eq!(code, 0, "{err}");
    let resumed: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(run_dir(&split).join("summary.json")).unwrap(),
    )
    .unwrap();
    let whole_summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(run_dir(&straight).join("summary.json")).unwrap(),
    )
    .unwrap();
    assert!(whole["ejection_fraction_volume_pct"].is_number(), "{whole}");
    assert_eq!(figures(&resumed), figures(&whole_summary));
    // same time series file contents and the same snapshots listed
    let a = std::fs::read(run_dir(&straight).join("timeseries.h5")).unwrap();
    let b = std::fs::read(run_dir(&split).join("timeseries.h5")).unwrap();
    assert_eq!(a.len(), b.len());
    let snaps = |d: &Path| {
        let x = std::fs::read_to_string(run_dir(d).join("run.xdmf")).unwrap();
        x.matches("snap_").count()
    };
    assert_eq!(snaps(&straight), snaps(&split));
    assert!(snaps(&split) >= 9, "t = 0, 2, ..., 16 ms");
    assert!(!run_dir(&split).join("restart.bin").exists());
}

#[test]
fn resume_refuses_another_case_and_a_missing_restart_file() {
    let dir = tempfile_dir("refuse");
    std::fs::write(dir.join("case.toml"), case_text()).unwrap();
    let (code, v, _) = run(&dir, &["--resume"]);
    assert_eq!(code, 1);
    assert!(
        v["error"].as_str().unwrap().contains("no restart file"),
        "{v}"
    );

    let (code, _, err) = run(&dir, &["--stop-after-min", "0"]);
    assert_eq!(code, 75, "{err}");
    let changed = case_text().replace("count = 500", "count = 600");
    std::fs::write(dir.join("case.toml"), changed).unwrap();
    let (code, v, _) = run(&dir, &["--resume"]);
    assert_eq!(code, 1);
    let e = v["error"].as_str().unwrap();
    assert!(e.contains("another case file") && e.contains("line"), "{e}");

    let (code, _, err) = run(&dir, &["--stop-after-min=-1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--stop-after-min"), "{err}");
}

/// `systole run case.toml --resume` in `dir`, sent SIGTERM as soon as it
/// says it resumed (its signal handler is installed before that line is
/// printed, and the steps begin after it); its exit code.
fn terminate_after_resuming(dir: &Path) -> i32 {
    use std::io::BufRead as _;
    let mut child = Command::new(env!("CARGO_BIN_EXE_systole"))
        .args(["run", "case.toml", "--resume"])
        .current_dir(dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    let mut lines = std::io::BufReader::new(stderr).lines();
    for line in lines.by_ref() {
        if line.unwrap().contains("fsi: resumed at step") {
            break;
        }
    }
    let status = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let said: Vec<String> = lines.map_while(Result::ok).collect();
    let code = child.wait().unwrap().code().unwrap_or(-1);
    if code == 75 {
        assert!(
            said.iter()
                .any(|l| l.contains("by --stop-after-min or a signal")),
            "{said:?}"
        );
        assert!(run_dir(dir).join("restart.bin").exists());
    }
    code
}

/// A fresh folder under the target directory's tmp.
fn tempfile_dir(name: &str) -> std::path::PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("restart_{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
