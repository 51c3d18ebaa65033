//! Errors of the output writer and of [`summarize`](super::summarize).

use std::path::PathBuf;

/// Everything that can go wrong while writing or reading Systole output.
///
/// Every variant names the file (or run folder) concerned and the cause, so the
/// CLI can print it as is. Bad data handed to the writer is reported before any
/// file is touched.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A file-system operation failed.
    #[error("{path}: {op}: {source}")]
    Io {
        /// File or folder concerned.
        path: PathBuf,
        /// What was being done (`create`, `rename`, `fsync`, ...).
        op: &'static str,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// The HDF5 library reported an error.
    #[error("{path}: HDF5 error while {op}: {source}")]
    Hdf5 {
        /// File concerned.
        path: PathBuf,
        /// What was being done.
        op: String,
        /// The HDF5 error.
        source: hdf5::Error,
    },
    /// A requested path would leave the run folder.
    #[error(
        "{path}: refused, output may only be written inside the run folder {run_dir} \
         (give a relative path without `..`, or a file name without separators)"
    )]
    OutsideRunDir {
        /// The offending path.
        path: PathBuf,
        /// The run folder.
        run_dir: PathBuf,
    },
    /// The run folder already holds Systole output and overwriting was not allowed.
    #[error(
        "{path}: the run folder already holds Systole output ({found}); choose another folder \
         or set `overwrite = true`"
    )]
    RunDirNotEmpty {
        /// The run folder.
        path: PathBuf,
        /// One of the files found.
        found: String,
    },
    /// The data handed to the writer is inconsistent (a length, an index, a name).
    #[error("{path}: invalid output data at `{place}`: {reason}")]
    InvalidData {
        /// The file that would have been written.
        path: PathBuf,
        /// Where in the snapshot, e.g. `solid.node_fields[displacement]`.
        place: String,
        /// What is wrong and what is allowed.
        reason: String,
    },
    /// A value handed to the writer is NaN or infinite.
    #[error("{path}: non-finite value {value} in `{place}` at flat index {index}")]
    NonFinite {
        /// The file that would have been written.
        path: PathBuf,
        /// Field concerned, e.g. `fluid.cell_fields[velocity]`.
        place: String,
        /// Flat index of the first bad value (item * components + component).
        index: usize,
        /// The value itself (NaN or ±inf), as text.
        value: String,
    },
    /// Snapshot times must increase strictly (ParaView orders by time).
    #[error(
        "{path}: snapshot time {time_s} s is not after the previous snapshot's {previous_s} s \
         (snapshot times must increase strictly)"
    )]
    TimeNotIncreasing {
        /// The file that would have been written.
        path: PathBuf,
        /// Time of the previous snapshot, s.
        previous_s: f64,
        /// Time given, s.
        time_s: f64,
    },
    /// An entry of the output selection is not understood.
    #[error("output selection entry `{entry}`: {reason}")]
    BadSelection {
        /// The entry as written in the case file.
        entry: String,
        /// What is allowed.
        reason: String,
    },
    /// The output selection names a field the snapshot does not hold.
    #[error(
        "{path}: the output selection asks for `{entry}`, but the snapshot has no such field \
         (available: {available})"
    )]
    SelectedFieldMissing {
        /// The file that would have been written.
        path: PathBuf,
        /// The selection entry.
        entry: String,
        /// Fields the snapshot does hold.
        available: String,
    },
    /// The file is not an HDF5 file (no HDF5 signature).
    #[error("{path}: not an HDF5 file (no HDF5 signature at offset 0, 512, 1024, ...)")]
    NotHdf5 {
        /// The file.
        path: PathBuf,
    },
    /// The file starts like HDF5 but cannot be read: truncated or damaged.
    #[error("{path}: HDF5 file is truncated or damaged: {cause}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What the HDF5 library said.
        cause: String,
    },
    /// A restart file that cannot be used for this run.
    #[error("{path}: {reason}")]
    Restart {
        /// The restart file.
        path: PathBuf,
        /// Why it cannot be used.
        reason: String,
    },
}

/// Result alias of this module.
pub type Result<T, E = OutputError> = std::result::Result<T, E>;
