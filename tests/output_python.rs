//! The independent reader: `tests/python/check_output.py` (h5py + meshio) must
//! open the XDMF of a synthetic run and find every array with the right shape
//! and units. A missing Python or package is a failure, never a skip.

mod output_support;

use std::path::Path;
use std::process::{Command, Output};

use output_support as sup;
use systole::output::{ElementKind, OutputOptions, OutputWriter};

const INSTALL: &str = "the output test needs Python 3 with h5py and meshio: run `pip install h5py meshio` \
                       (the README's test command installs them)";

fn check_output(dir: &Path, expect_snapshots: usize) -> Output {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/check_output.py");
    // The reader only reads, so it takes no HDF5 file lock: the tests run in
    // parallel threads, and a Python child spawned by one inherits whatever
    // file descriptors (and their flock) another test's thread holds open at
    // that moment, the likely cause of a reader that could not lock its own
    // file (seen once in a full suite run: "unable to lock file, errno = 11").
    let out = Command::new("python3")
        .env("HDF5_USE_FILE_LOCKING", "FALSE")
        .arg(&script)
        .arg(dir)
        .args(["--expect-snapshots", &expect_snapshots.to_string()])
        .output()
        .unwrap_or_else(|e| panic!("cannot run python3 ({e}); {INSTALL}"));
    if out.status.code() == Some(3) {
        panic!("{}\n{INSTALL}", String::from_utf8_lossy(&out.stderr));
    }
    out
}

fn assert_ok(out: &Output, what: &str) -> String {
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "check_output.py rejected {what}:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

#[test]
fn python_reader_accepts_a_run_of_every_element_kind() {
    for kind in [
        ElementKind::Tet4,
        ElementKind::Tet10,
        ElementKind::Hex8,
        ElementKind::Hex20,
        ElementKind::Hex27,
    ] {
        let dir = tempfile::tempdir().unwrap();
        sup::write_run(dir.path(), 3, kind);
        let stdout = assert_ok(&check_output(dir.path(), 3), &format!("a {kind:?} run"));
        let meshio_type = match kind {
            ElementKind::Tet4 => "tetra cells",
            ElementKind::Tet10 => "tetra10 cells",
            ElementKind::Hex8 => "hexahedron cells",
            ElementKind::Hex20 => "hexahedron20 cells",
            ElementKind::Hex27 => "hexahedron27 cells",
        };
        assert!(
            stdout.contains(meshio_type),
            "meshio did not read the {kind:?} mesh:\n{stdout}"
        );
        assert!(
            stdout.contains("run_particles.xdmf: meshio read 7 points"),
            "{stdout}"
        );
        assert!(
            stdout.contains("81 arrays checked"),
            "3 x 27 DataItems expected:\n{stdout}"
        );
    }
}

#[test]
fn python_reader_accepts_a_killed_run_and_ignores_the_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let mut w = OutputWriter::create(
        dir.path(),
        sup::CASE_TEXT,
        sup::CODE_VERSION,
        OutputOptions::default(),
    )
    .unwrap();
    w.write_snapshot(&sup::snapshot(0.0, ElementKind::Tet4))
        .unwrap();
    w.write_snapshot(&sup::snapshot(1e-3, ElementKind::Tet4))
        .unwrap();
    let pending = w
        .prepare_snapshot(&sup::snapshot(2e-3, ElementKind::Tet4))
        .unwrap();
    // What a kill between the write and the rename leaves: the temporary file stays.
    std::mem::forget(pending);
    assert!(dir.path().join(".snap_000002.h5.tmp").exists());
    // And a half-written temporary file of a later attempt.
    std::fs::write(
        dir.path().join(".snap_000003.h5.tmp"),
        b"\x89HDF\r\n\x1a\n truncated",
    )
    .unwrap();
    assert_ok(&check_output(dir.path(), 2), "a killed run");
}

#[test]
fn python_reader_rejects_damaged_output() {
    // Missing units attribute.
    let dir = tempfile::tempdir().unwrap();
    sup::write_run(dir.path(), 1, ElementKind::Tet4);
    {
        let f = hdf5::File::open_rw(dir.path().join("snap_000000.h5")).unwrap();
        f.dataset("solid/node_fields/displacement")
            .unwrap()
            .delete_attr("units")
            .unwrap();
    }
    let out = check_output(dir.path(), 1);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("/solid/node_fields/displacement has no units"),
        "{err}"
    );

    // XDMF shape that does not match the HDF5 dataset.
    let dir = tempfile::tempdir().unwrap();
    sup::write_run(dir.path(), 1, ElementKind::Tet4);
    let x = dir.path().join("run.xdmf");
    let text = std::fs::read_to_string(&x).unwrap().replacen(
        "Dimensions=\"3 4 5 3\"",
        "Dimensions=\"3 5 4 3\"",
        1,
    );
    std::fs::write(&x, text).unwrap();
    let out = check_output(dir.path(), 1);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("velocity") && err.contains("shape"),
        "{err}"
    );

    // Wrong number of snapshots.
    let dir = tempfile::tempdir().unwrap();
    sup::write_run(dir.path(), 2, ElementKind::Tet4);
    assert!(!check_output(dir.path(), 3).status.success());
}

#[test]
#[ignore = "debugging aid: writes a run to $SYSTOLE_KEEP_RUN (element kind $SYSTOLE_KEEP_KIND, default Hex27)"]
fn keep_a_run_for_inspection() {
    let dir = std::env::var("SYSTOLE_KEEP_RUN").unwrap();
    let kind = match std::env::var("SYSTOLE_KEEP_KIND").as_deref() {
        Ok("Tet4") => ElementKind::Tet4,
        Ok("Tet10") => ElementKind::Tet10,
        Ok("Hex8") => ElementKind::Hex8,
        Ok("Hex20") => ElementKind::Hex20,
        _ => ElementKind::Hex27,
    };
    sup::write_run(Path::new(&dir), 3, kind);
}
