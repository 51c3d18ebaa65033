//! Running the `systole` binary on a shipped case (`cases/`), for the
//! integration tests of `systole run`.
#![allow(dead_code)]

use std::path::Path;
use std::process::Command;

/// `systole --json run cases/FILE` in `dir`: it must exit 0; its figures.
pub fn run_shipped_case_in(file: &str, dir: &Path) -> serde_json::Value {
    let case = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("cases")
        .join(file);
    let out = Command::new(env!("CARGO_BIN_EXE_systole"))
        .args(["--json", "run", case.to_str().unwrap()])
        .current_dir(dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{file}: {stderr}");
    serde_json::from_slice(&out.stdout).unwrap()
}

/// [`run_shipped_case_in`] in a temporary folder (for the figures only).
pub fn run_shipped_case(file: &str) -> serde_json::Value {
    let tmp = tempfile::tempdir().unwrap();
    run_shipped_case_in(file, tmp.path())
}
