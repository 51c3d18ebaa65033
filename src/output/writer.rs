//! The output writer: snapshot files, XDMF sidecars and the time series, all kill-safe.

use std::fs;
use std::io::Write as _;
use std::path::{Component, Path, PathBuf};

use super::check::{check_snapshot, name_problem};
use super::data::{Snapshot, TimeSeries};
use super::error::{OutputError, Result};
use super::h5::{Provenance, write_snapshot_file, write_time_series_file};
use super::options::OutputOptions;
use super::xdmf::{SnapshotRecord, part_xdmf, run_xdmf};

/// Name of the XDMF file with every part.
pub const RUN_XDMF: &str = "run.xdmf";
/// Name of the time-series file.
pub const TIME_SERIES_FILE: &str = "timeseries.h5";

/// File name of snapshot `index`: `snap_000012.h5`.
pub fn snapshot_file_name(index: usize) -> String {
    format!("snap_{index:06}.h5")
}

/// Temporary name of a file being written: `.snap_000012.h5.tmp`.
fn temporary_name(name: &str) -> String {
    format!(".{name}.tmp")
}

fn io_err(path: &Path, op: &'static str) -> impl FnOnce(std::io::Error) -> OutputError {
    let path = path.to_path_buf();
    move |source| OutputError::Io { path, op, source }
}

/// Whether `name` is a file this writer makes (so `overwrite` may delete it).
fn is_own_file(name: &str) -> bool {
    let base = name
        .strip_prefix('.')
        .and_then(|n| n.strip_suffix(".tmp"))
        .unwrap_or(name);
    (base.starts_with("snap_") && base.ends_with(".h5"))
        || base == RUN_XDMF
        || (base.starts_with("run_") && base.ends_with(".xdmf"))
        || base == TIME_SERIES_FILE
        || base == super::restart::RESTART_FILE
}

/// Resolves `requested` (from a case file) to a folder inside `base`, creating it.
///
/// `requested` must be relative and free of `..`; after creation the
/// canonical path must still lie inside the canonical `base`, which also
/// refuses symbolic links that point elsewhere.
///
/// # Errors
/// [`OutputError::OutsideRunDir`] if the path would leave `base`;
/// [`OutputError::Io`] if a folder cannot be created.
pub fn resolve_run_dir(base: &Path, requested: &Path) -> Result<PathBuf> {
    let outside = || OutputError::OutsideRunDir {
        path: requested.into(),
        run_dir: base.into(),
    };
    if requested
        .components()
        .any(|c| !matches!(c, Component::Normal(_) | Component::CurDir))
    {
        return Err(outside());
    }
    let base_c = fs::canonicalize(base).map_err(io_err(base, "canonicalize"))?;
    let dir = base_c.join(requested);
    // Refuse before creating anything below a symbolic link that leaves `base`.
    let mut probe = base_c.clone();
    for c in requested.components() {
        probe.push(c);
        if let Ok(real) = fs::canonicalize(&probe)
            && !real.starts_with(&base_c)
        {
            return Err(outside());
        }
    }
    fs::create_dir_all(&dir).map_err(io_err(&dir, "create_dir_all"))?;
    let dir_c = fs::canonicalize(&dir).map_err(io_err(&dir, "canonicalize"))?;
    if !dir_c.starts_with(&base_c) {
        return Err(outside());
    }
    Ok(dir_c)
}

/// A snapshot written under its temporary name but not yet renamed or listed.
///
/// Produced by [`OutputWriter::prepare_snapshot`]; [`OutputWriter::commit_snapshot`]
/// publishes it. Dropped without commit, it deletes its temporary file. A kill
/// in between leaves the temporary file, which no reader looks at.
#[must_use = "a prepared snapshot is only published by commit_snapshot"]
#[derive(Debug)]
pub struct PendingSnapshot {
    record: Option<SnapshotRecord>,
    temporary: PathBuf,
    target: PathBuf,
}

impl PendingSnapshot {
    /// The temporary file holding the complete snapshot.
    pub fn temporary_path(&self) -> &Path {
        &self.temporary
    }

    /// The name it will have once committed.
    pub fn final_path(&self) -> &Path {
        &self.target
    }
}

impl Drop for PendingSnapshot {
    fn drop(&mut self) {
        if self.record.is_some() {
            let _ = fs::remove_file(&self.temporary);
        }
    }
}

/// The part of an [`OutputWriter`] a restart file keeps (see [`OutputWriter::state`]).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct WriterState {
    snapshots: Vec<SnapshotRecord>,
    next_index: usize,
    last_time_s: Option<f64>,
}

/// Writes a run's output folder. See the [module documentation](super) for the layout.
#[derive(Debug)]
pub struct OutputWriter {
    run_dir: PathBuf,
    case_text: String,
    code_version: String,
    options: OutputOptions,
    snapshots: Vec<SnapshotRecord>,
    next_index: usize,
    last_time_s: Option<f64>,
}

impl OutputWriter {
    /// Opens `run_dir` for a new run (creating it), and writes an empty `run.xdmf`.
    ///
    /// `case_text` (the case file as read) and `code_version` are stored in every file.
    ///
    /// # Errors
    /// [`OutputError::RunDirNotEmpty`] if the folder holds earlier Systole output and
    /// `options.overwrite` is false; [`OutputError::Io`] for file-system failures.
    pub fn create(
        run_dir: impl AsRef<Path>,
        case_text: &str,
        code_version: &str,
        options: OutputOptions,
    ) -> Result<Self> {
        let run_dir = run_dir.as_ref();
        fs::create_dir_all(run_dir).map_err(io_err(run_dir, "create_dir_all"))?;
        let run_dir = fs::canonicalize(run_dir).map_err(io_err(run_dir, "canonicalize"))?;
        let mut own = Vec::new();
        for entry in fs::read_dir(&run_dir).map_err(io_err(&run_dir, "read_dir"))? {
            let entry = entry.map_err(io_err(&run_dir, "read_dir"))?;
            if let Some(name) = entry.file_name().to_str()
                && is_own_file(name)
            {
                own.push(name.to_owned());
            }
        }
        own.sort();
        if let Some(found) = own.first() {
            if !options.overwrite {
                return Err(OutputError::RunDirNotEmpty {
                    path: run_dir,
                    found: found.clone(),
                });
            }
            for name in &own {
                let p = run_dir.join(name);
                fs::remove_file(&p).map_err(io_err(&p, "remove_file"))?;
            }
        }
        let w = OutputWriter {
            run_dir,
            case_text: case_text.to_owned(),
            code_version: code_version.to_owned(),
            options,
            snapshots: Vec::new(),
            next_index: 0,
            last_time_s: None,
        };
        w.write_xdmf()?;
        Ok(w)
    }

    /// What [`OutputWriter::resume`] needs to continue this folder: the
    /// committed snapshots and the next index.
    pub fn state(&self) -> WriterState {
        WriterState {
            snapshots: self.snapshots.clone(),
            next_index: self.next_index,
            last_time_s: self.last_time_s,
        }
    }

    /// Reopens the run folder of an interrupted run at `state` (from its
    /// restart file): the snapshots it lists are kept and indexed, later
    /// snapshot files (written after the restart state, and to be written
    /// again) and temporary files are removed, and the XDMF files are
    /// rewritten.
    ///
    /// # Errors
    /// [`OutputError::Restart`] if a listed snapshot file is missing;
    /// [`OutputError::Io`] for file-system failures.
    pub fn resume(
        run_dir: impl AsRef<Path>,
        case_text: &str,
        code_version: &str,
        options: OutputOptions,
        state: WriterState,
    ) -> Result<Self> {
        let run_dir = run_dir.as_ref();
        let run_dir = fs::canonicalize(run_dir).map_err(io_err(run_dir, "canonicalize"))?;
        for s in &state.snapshots {
            let p = run_dir.join(&s.file);
            if !p.is_file() {
                return Err(OutputError::Restart {
                    path: run_dir.join(super::restart::RESTART_FILE),
                    reason: format!(
                        "the restart state lists snapshot {} (t = {} s), which is missing: \
                         the run folder was changed after the restart file was written; run \
                         without --resume to start again",
                        s.file, s.time_s
                    ),
                });
            }
        }
        let listed: std::collections::HashSet<&str> =
            state.snapshots.iter().map(|s| s.file.as_str()).collect();
        for entry in fs::read_dir(&run_dir).map_err(io_err(&run_dir, "read_dir"))? {
            let entry = entry.map_err(io_err(&run_dir, "read_dir"))?;
            let Some(name) = entry.file_name().to_str().map(str::to_owned) else {
                continue;
            };
            let stale_snapshot = name.starts_with("snap_") && !listed.contains(name.as_str());
            let temporary = name.starts_with('.') && name.ends_with(".tmp") && is_own_file(&name);
            if is_own_file(&name) && (stale_snapshot || temporary) {
                let p = run_dir.join(&name);
                fs::remove_file(&p).map_err(io_err(&p, "remove_file"))?;
            }
        }
        let w = OutputWriter {
            run_dir,
            case_text: case_text.to_owned(),
            code_version: code_version.to_owned(),
            options,
            snapshots: state.snapshots,
            next_index: state.next_index,
            last_time_s: state.last_time_s,
        };
        w.write_xdmf()?;
        Ok(w)
    }

    /// The (canonical) run folder.
    pub fn run_dir(&self) -> &Path {
        &self.run_dir
    }

    /// Number of complete (committed) snapshots.
    pub fn snapshot_count(&self) -> usize {
        self.snapshots.len()
    }

    /// Times (s) and paths of the complete snapshots, oldest first.
    pub fn snapshots(&self) -> impl Iterator<Item = (f64, PathBuf)> + '_ {
        self.snapshots
            .iter()
            .map(|s| (s.time_s, self.run_dir.join(&s.file)))
    }

    /// The path of file `name` in the run folder; refuses anything but a plain file name.
    pub fn path_in_run_dir(&self, name: &str) -> Result<PathBuf> {
        let mut comps = Path::new(name).components();
        match (comps.next(), comps.next()) {
            (Some(Component::Normal(_)), None) => Ok(self.run_dir.join(name)),
            _ => Err(OutputError::OutsideRunDir {
                path: name.into(),
                run_dir: self.run_dir.clone(),
            }),
        }
    }

    /// Writes a snapshot: [`prepare_snapshot`](Self::prepare_snapshot) then
    /// [`commit_snapshot`](Self::commit_snapshot). Returns the snapshot file's path.
    ///
    /// # Errors
    /// Bad data ([`OutputError::InvalidData`], [`OutputError::NonFinite`],
    /// [`OutputError::TimeNotIncreasing`], [`OutputError::SelectedFieldMissing`])
    /// is reported before anything is written; I/O and HDF5 failures after.
    pub fn write_snapshot(&mut self, snap: &Snapshot) -> Result<PathBuf> {
        let pending = self.prepare_snapshot(snap)?;
        self.commit_snapshot(pending)
    }

    /// Checks `snap` and writes it completely under its temporary name
    /// (`.snap_000012.h5.tmp`), closed and (with `fsync`) synced. Nothing a reader
    /// looks at changes.
    pub fn prepare_snapshot(&mut self, snap: &Snapshot) -> Result<PendingSnapshot> {
        let index = self.next_index;
        let name = snapshot_file_name(index);
        let target = self.path_in_run_dir(&name)?;
        let temporary = self.path_in_run_dir(&temporary_name(&name))?;
        check_snapshot(&target, snap, &self.options.selection)?;
        if let Some(previous_s) = self.last_time_s
            && snap.time_s <= previous_s
        {
            return Err(OutputError::TimeNotIncreasing {
                path: target,
                previous_s,
                time_s: snap.time_s,
            });
        }
        let prov = Provenance {
            case_text: &self.case_text,
            code_version: &self.code_version,
            index,
        };
        let parts = match write_snapshot_file(&temporary, snap, &self.options.selection, &prov) {
            Ok(p) => p,
            Err(e) => {
                let _ = fs::remove_file(&temporary);
                return Err(e);
            }
        };
        let pending = PendingSnapshot {
            record: Some(SnapshotRecord {
                index,
                time_s: snap.time_s,
                file: name,
                parts,
            }),
            temporary,
            target,
        };
        if self.options.fsync {
            sync_file(&pending.temporary)?;
        }
        self.next_index += 1;
        self.last_time_s = Some(snap.time_s);
        Ok(pending)
    }

    /// Renames a prepared snapshot to its final name, then rewrites the XDMF files
    /// (atomically) so that they list it. Returns the snapshot file's path.
    pub fn commit_snapshot(&mut self, mut pending: PendingSnapshot) -> Result<PathBuf> {
        fs::rename(&pending.temporary, &pending.target)
            .map_err(io_err(&pending.temporary, "rename"))?;
        if self.options.fsync {
            sync_dir(&self.run_dir)?;
        }
        let record = pending
            .record
            .take()
            .expect("a pending snapshot holds its record until commit");
        self.snapshots.push(record);
        self.write_xdmf()?;
        Ok(pending.target.clone())
    }

    /// Rewrites `timeseries.h5` with every row of `series` (temporary file, sync, rename).
    ///
    /// Call it as often as losing the rows since the last call is acceptable, at least
    /// at each snapshot and at the end of the run.
    ///
    /// # Errors
    /// [`OutputError::InvalidData`] for bad names or units, unequal column lengths or a
    /// `time_s` column that does not increase strictly,
    /// [`OutputError::NonFinite`] for NaN or infinite values; I/O and HDF5 failures.
    pub fn write_time_series(&self, series: &TimeSeries) -> Result<PathBuf> {
        let target = self.path_in_run_dir(TIME_SERIES_FILE)?;
        let rows = series.rows();
        for (i, c) in series.columns.iter().enumerate() {
            let place = format!("time_series[{}]", c.name);
            let invalid = |reason: String| OutputError::InvalidData {
                path: target.clone(),
                place: place.clone(),
                reason,
            };
            if let Some(r) = name_problem(&c.name) {
                return Err(invalid(format!("name {:?}: {r}", c.name)));
            }
            if c.unit.trim().is_empty() {
                return Err(invalid("unit must be a non-empty SI unit string".into()));
            }
            if series.columns[..i].iter().any(|d| d.name == c.name) {
                return Err(invalid("two columns have this name".into()));
            }
            if c.values.len() != rows {
                return Err(invalid(format!(
                    "{} rows, but the first column has {rows}",
                    c.values.len()
                )));
            }
            if let Some(k) = c.values.iter().position(|v| !v.is_finite()) {
                return Err(OutputError::NonFinite {
                    path: target.clone(),
                    place,
                    index: k,
                    value: c.values[k].to_string(),
                });
            }
            if c.name == "time_s"
                && let Some(k) = c.values.windows(2).position(|w| w[1] <= w[0])
            {
                return Err(invalid(format!(
                    "time must increase strictly: row {} has {} s after {} s",
                    k + 1,
                    c.values[k + 1],
                    c.values[k]
                )));
            }
        }
        let temporary = self.path_in_run_dir(&temporary_name(TIME_SERIES_FILE))?;
        if let Err(e) =
            write_time_series_file(&temporary, series, &self.case_text, &self.code_version)
        {
            let _ = fs::remove_file(&temporary);
            return Err(e);
        }
        self.publish(&temporary, &target)?;
        Ok(target)
    }

    /// Rewrites `run.xdmf` and the per-part `run_<part>.xdmf` files from the complete snapshots.
    fn write_xdmf(&self) -> Result<()> {
        self.write_text_atomically(RUN_XDMF, &run_xdmf(&self.code_version, &self.snapshots))?;
        let mut parts: Vec<&str> = Vec::new();
        for s in &self.snapshots {
            for p in &s.parts {
                if p.name != "fluid" && !parts.contains(&p.name.as_str()) {
                    parts.push(&p.name);
                }
            }
        }
        // The fluid grid is left out: meshio cannot read a 3DRectMesh.
        for p in parts {
            let text = part_xdmf(&self.code_version, p, &self.snapshots);
            self.write_text_atomically(&format!("run_{p}.xdmf"), &text)?;
        }
        Ok(())
    }

    fn write_text_atomically(&self, name: &str, text: &str) -> Result<()> {
        let target = self.path_in_run_dir(name)?;
        let temporary = self.path_in_run_dir(&temporary_name(name))?;
        let mut f = fs::File::create(&temporary).map_err(io_err(&temporary, "create"))?;
        f.write_all(text.as_bytes())
            .map_err(io_err(&temporary, "write"))?;
        drop(f);
        self.publish(&temporary, &target)
    }

    /// fsync (if enabled), rename over `target`, fsync the folder.
    fn publish(&self, temporary: &Path, target: &Path) -> Result<()> {
        if self.options.fsync {
            sync_file(temporary)?;
        }
        fs::rename(temporary, target).map_err(io_err(temporary, "rename"))?;
        if self.options.fsync {
            sync_dir(&self.run_dir)?;
        }
        Ok(())
    }
}

fn sync_file(path: &Path) -> Result<()> {
    fs::File::open(path)
        .and_then(|f| f.sync_all())
        .map_err(io_err(path, "fsync"))
}

fn sync_dir(dir: &Path) -> Result<()> {
    fs::File::open(dir)
        .and_then(|f| f.sync_all())
        .map_err(io_err(dir, "fsync"))
}
