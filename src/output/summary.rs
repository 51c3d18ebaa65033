//! `systole info FILE.h5`: what an output file holds.

use std::fmt;
use std::io::Read as _;
use std::path::{Path, PathBuf};

use hdf5::types::VarLenUnicode;
use hdf5::{Group as H5Group, Location};

use super::error::{OutputError, Result};

/// The HDF5 format signature.
const HDF5_SIGNATURE: [u8; 8] = [0x89, b'H', b'D', b'F', b'\r', b'\n', 0x1a, b'\n'];

/// One dataset of a file.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DatasetSummary {
    /// Absolute path inside the file.
    pub path: String,
    /// Shape (empty for a scalar).
    pub shape: Vec<usize>,
    /// Element type as HDF5 describes it (`float64`, `int64`, `varlen unicode`, ...).
    pub dtype: String,
    /// The `units` attribute, if any.
    pub units: Option<String>,
}

/// What [`summarize`] found in a file.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Summary {
    /// The file.
    pub path: PathBuf,
    /// The root's `format` attribute (`systole-snapshot`, `systole-time-series`), if any.
    pub format: Option<String>,
    /// The root's `format_version` attribute.
    pub format_version: Option<u32>,
    /// The code version that wrote the file.
    pub code_version: Option<String>,
    /// Simulated time of a snapshot, s.
    pub time_s: Option<f64>,
    /// Index of a snapshot.
    pub snapshot_index: Option<u64>,
    /// Length of the stored case file text, bytes.
    pub case_toml_bytes: Option<usize>,
    /// Every group, depth first.
    pub groups: Vec<String>,
    /// Every dataset, depth first.
    pub datasets: Vec<DatasetSummary>,
}

impl Summary {
    /// Datasets without a `units` attribute (none in files Systole writes).
    pub fn datasets_without_units(&self) -> impl Iterator<Item = &DatasetSummary> {
        self.datasets.iter().filter(|d| d.units.is_none())
    }
}

fn has_hdf5_signature(path: &Path) -> Result<bool> {
    let io = |op| {
        let path = path.to_path_buf();
        move |source| OutputError::Io { path, op, source }
    };
    let mut f = std::fs::File::open(path).map_err(io("open"))?;
    let len = f.metadata().map_err(io("metadata"))?.len();
    // The superblock is at 0, 512, 1024, 2048, ... (after an optional user block).
    let mut offset = 0u64;
    let mut buf = [0u8; 8];
    while offset + 8 <= len {
        use std::io::Seek as _;
        f.seek(std::io::SeekFrom::Start(offset))
            .map_err(io("seek"))?;
        f.read_exact(&mut buf).map_err(io("read"))?;
        if buf == HDF5_SIGNATURE {
            return Ok(true);
        }
        offset = if offset == 0 { 512 } else { offset * 2 };
    }
    Ok(false)
}

fn str_attr(loc: &Location, name: &str) -> Option<String> {
    let a = loc.attr(name).ok()?;
    a.read_scalar::<VarLenUnicode>()
        .ok()
        .map(|s| s.as_str().to_owned())
}

fn walk(
    path: &Path,
    g: &H5Group,
    groups: &mut Vec<String>,
    datasets: &mut Vec<DatasetSummary>,
) -> Result<()> {
    let corrupt = |e: hdf5::Error| OutputError::Corrupt {
        path: path.into(),
        cause: e.to_string(),
    };
    let mut ds = g.datasets().map_err(corrupt)?;
    ds.sort_by_key(|d| d.name());
    for d in ds {
        let dtype = d
            .dtype()
            .and_then(|t| t.to_descriptor())
            .map(|t| t.to_string())
            .unwrap_or_else(|e| format!("unknown ({e})"));
        datasets.push(DatasetSummary {
            path: d.name(),
            shape: d.shape(),
            dtype,
            units: str_attr(&d, "units"),
        });
    }
    let mut gs = g.groups().map_err(corrupt)?;
    gs.sort_by_key(|g| g.name());
    for sub in gs {
        groups.push(sub.name());
        walk(path, &sub, groups, datasets)?;
    }
    Ok(())
}

/// Reads the structure of an HDF5 file: groups, datasets with shapes and units,
/// time, code version.
///
/// # Errors
/// [`OutputError::NotHdf5`] for a file without the HDF5 signature,
/// [`OutputError::Corrupt`] for one the library cannot read (truncated),
/// [`OutputError::Io`] if it cannot be opened at all.
pub fn summarize(path: impl AsRef<Path>) -> Result<Summary> {
    let path = path.as_ref();
    if !has_hdf5_signature(path)? {
        return Err(OutputError::NotHdf5 { path: path.into() });
    }
    let file = hdf5::File::open(path).map_err(|e| OutputError::Corrupt {
        path: path.into(),
        cause: e.to_string(),
    })?;
    let mut groups = Vec::new();
    let mut datasets = Vec::new();
    walk(path, &file, &mut groups, &mut datasets)?;
    let case_toml_bytes = file
        .dataset("case_toml")
        .ok()
        .and_then(|d| d.read_scalar::<VarLenUnicode>().ok())
        .map(|s| s.len());
    // A truncated file is caught by `File::open`: HDF5 compares the end-of-file
    // address in the superblock with the file's size. The data are not read, so
    // that `systole info` stays instant on multi-gigabyte snapshots.
    Ok(Summary {
        path: path.into(),
        format: str_attr(&file, "format"),
        format_version: file
            .attr("format_version")
            .ok()
            .and_then(|a| a.read_scalar::<u32>().ok()),
        code_version: str_attr(&file, "code_version"),
        time_s: file
            .attr("time_s")
            .ok()
            .and_then(|a| a.read_scalar::<f64>().ok()),
        snapshot_index: file
            .attr("snapshot_index")
            .ok()
            .and_then(|a| a.read_scalar::<u64>().ok()),
        case_toml_bytes,
        groups,
        datasets,
    })
}

impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "file      {}", self.path.display())?;
        match (&self.format, self.format_version) {
            (Some(k), Some(v)) => writeln!(f, "format    {k}, version {v}")?,
            (Some(k), None) => writeln!(f, "format    {k}")?,
            _ => writeln!(f, "format    HDF5 (not written by Systole)")?,
        }
        if let Some(v) = &self.code_version {
            writeln!(f, "code      systole {v}")?;
        }
        match (self.time_s, self.snapshot_index) {
            (Some(t), Some(i)) => writeln!(f, "time      {t:e} s (snapshot {i})")?,
            (Some(t), None) => writeln!(f, "time      {t:e} s")?,
            _ => {}
        }
        if let Some(n) = self.case_toml_bytes {
            writeln!(f, "case      {n} bytes of case file text in /case_toml")?;
        }
        writeln!(
            f,
            "groups    {}",
            if self.groups.is_empty() {
                "(none)".into()
            } else {
                self.groups.join(" ")
            }
        )?;
        writeln!(f, "datasets  {}", self.datasets.len())?;
        let w = self
            .datasets
            .iter()
            .map(|d| d.path.len())
            .max()
            .unwrap_or(0);
        for d in &self.datasets {
            let shape = if d.shape.is_empty() {
                "scalar".to_owned()
            } else {
                format!("{:?}", d.shape)
            };
            let units = d.units.as_deref().unwrap_or("(no units attribute)");
            writeln!(
                f,
                "  {:w$}  {:18}  {:14}  {}",
                d.path, shape, d.dtype, units
            )?;
        }
        Ok(())
    }
}
