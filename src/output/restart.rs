//! The restart file of a run, `restart.bin` in its run folder.
//!
//! A long run (the 0.8 mm systolic cases take hours) writes the state it
//! needs to continue every `output.restart_interval_min` of wall-clock
//! time; `systole run CASE --resume` rebuilds the run from the same case
//! file, loads that state and continues. The continuation is the run that
//! never stopped, bit for bit (`coupling/tests/systole_restart.rs`,
//! `tests/restart.rs`).
//!
//! Layout: a [`RestartHeader`] then the solver state, both in the
//! [postcard](https://docs.rs/postcard) serde encoding (little-endian,
//! floats stored bit-exactly). The header holds the case text the run was
//! started from: a resume with a different case file is refused, since the
//! state would not belong to it. The file is written under a temporary
//! name and renamed, so a killed run leaves the previous restart file
//! intact.

use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Deserializer, Serialize, de::DeserializeOwned};

use super::error::{OutputError, Result};
use super::writer::WriterState;

/// File name of the restart file in the run folder.
pub const RESTART_FILE: &str = "restart.bin";
/// `format` of a restart header.
pub const RESTART_FORMAT: &str = "systole-restart";
/// Version of the layout; a file of another version is refused.
/// 2: the time series' samples carry the valve's open area.
pub const RESTART_VERSION: u32 = 2;

/// What a restart file says about itself.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RestartHeader {
    /// [`RESTART_FORMAT`].
    pub format: String,
    /// [`RESTART_VERSION`].
    pub version: u32,
    /// Version of the code that wrote it.
    pub code_version: String,
    /// The case file the run was started from, as read.
    pub case_text: String,
    /// Storage precision of the fluid (`f32`, `f64`).
    pub precision: String,
    /// Simulated time [s] and steps of the state.
    pub time_s: f64,
    pub steps: u64,
    /// Wall-clock seconds the run had taken up to the state.
    pub wall_time_s: f64,
    /// The output folder's snapshots up to the state.
    pub writer: WriterState,
}

fn restart_error(path: &Path, reason: impl Into<String>) -> OutputError {
    OutputError::Restart {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// Writes `header` and `state` to `run_dir/restart.bin` (temporary file,
/// sync, rename). Returns the path.
pub fn write_restart<S: Serialize>(
    run_dir: &Path,
    header: &RestartHeader,
    state: &S,
) -> Result<PathBuf> {
    let target = run_dir.join(RESTART_FILE);
    let temporary = run_dir.join(format!(".{RESTART_FILE}.tmp"));
    let io = |op: &'static str, p: &Path| {
        let path = p.to_path_buf();
        move |source| OutputError::Io { path, op, source }
    };
    let file = fs::File::create(&temporary).map_err(io("create", &temporary))?;
    let mut out = std::io::BufWriter::with_capacity(1 << 20, file);
    let encode = |e: postcard::Error| restart_error(&temporary, format!("encoding failed: {e}"));
    out = postcard::to_io(header, out).map_err(encode)?;
    out = postcard::to_io(state, out).map_err(encode)?;
    out.flush().map_err(io("write", &temporary))?;
    let file = out
        .into_inner()
        .map_err(|e| io("write", &temporary)(e.into_error()))?;
    file.sync_all().map_err(io("fsync", &temporary))?;
    drop(file);
    fs::rename(&temporary, &target).map_err(io("rename", &temporary))?;
    Ok(target)
}

/// A restart file read into memory: its header, and the state still to
/// decode (its type depends on the header's precision).
#[derive(Debug)]
pub struct RestartFile {
    pub path: PathBuf,
    pub header: RestartHeader,
    bytes: Vec<u8>,
    body_start: usize,
}

impl RestartFile {
    /// Reads `run_dir/restart.bin` and checks its header: the format, the
    /// version, and that it was written by a run of `case_text`.
    pub fn read(run_dir: &Path, case_text: &str) -> Result<Self> {
        let path = run_dir.join(RESTART_FILE);
        let bytes = fs::read(&path).map_err(|source| match source.kind() {
            std::io::ErrorKind::NotFound => restart_error(
                &path,
                "no restart file: --resume needs a run of this case that wrote one \
                 (output.restart_interval_min > 0 and at least that long a run)",
            ),
            _ => OutputError::Io {
                path: path.clone(),
                op: "read",
                source,
            },
        })?;
        let (header, rest) = postcard::take_from_bytes::<RestartHeader>(&bytes)
            .map_err(|e| restart_error(&path, format!("not a readable restart file ({e})")))?;
        if header.format != RESTART_FORMAT || header.version != RESTART_VERSION {
            return Err(restart_error(
                &path,
                format!(
                    "format {:?} version {}, expected {RESTART_FORMAT:?} version {RESTART_VERSION}",
                    header.format, header.version
                ),
            ));
        }
        if header.case_text != case_text {
            let line = header
                .case_text
                .lines()
                .zip(case_text.lines())
                .position(|(a, b)| a != b)
                .unwrap_or_else(|| {
                    header
                        .case_text
                        .lines()
                        .count()
                        .min(case_text.lines().count())
                });
            return Err(restart_error(
                &path,
                format!(
                    "written by a run of another case file (they first differ at line {}): a \
                     run resumes only with the case it was started from; run without --resume \
                     to start this case anew",
                    line + 1
                ),
            ));
        }
        let body_start = bytes.len() - rest.len();
        Ok(RestartFile {
            path,
            header,
            bytes,
            body_start,
        })
    }

    /// Decodes the state.
    pub fn state<S: DeserializeOwned>(&self) -> Result<S> {
        postcard::from_bytes(&self.bytes[self.body_start..]).map_err(|e| {
            restart_error(
                &self.path,
                format!("the state does not decode ({e}): the file is damaged or truncated"),
            )
        })
    }
}

/// Deserializes one of the writer's fixed names (XDMF number, attribute,
/// centre and topology types) back into a `&'static str`: each distinct
/// name is kept once for the life of the process.
pub(crate) fn interned<'de, D: Deserializer<'de>>(
    d: D,
) -> std::result::Result<&'static str, D::Error> {
    static NAMES: Mutex<Vec<&'static str>> = Mutex::new(Vec::new());
    let s = String::deserialize(d)?;
    let mut names = NAMES.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(&n) = names.iter().find(|&&n| n == s) {
        return Ok(n);
    }
    let n: &'static str = Box::leak(s.into_boxed_str());
    names.push(n);
    Ok(n)
}
