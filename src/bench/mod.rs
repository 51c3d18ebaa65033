//! `systole bench NAME`: performance benchmarks (never timed tests).
//!
//! A crate registers a benchmark by adding a file beside this one that
//! exposes `pub fn benches() -> Vec<Bench>`, and one line in [`registry`].

use serde::Serialize;

/// One reported figure, e.g. `mlups` for `trt_f64_threads2`.
#[derive(Debug, Clone, Serialize)]
pub struct Figure {
    /// Quantity with its unit in the name, e.g. `trt_f64_2threads_mlups`.
    pub name: String,
    pub value: f64,
    pub unit: String,
    pub note: String,
}

impl Figure {
    pub fn new(name: impl Into<String>, value: f64, unit: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            value,
            unit: unit.into(),
            note: String::new(),
        }
    }
    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        self.note = note.into();
        self
    }
}

/// User + system CPU time of this process [s] (Linux `/proc/self/stat`,
/// 10 ms ticks), if readable: less sensitive than wall time to other jobs
/// time-sharing the cores.
pub fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // fields after the command name in parentheses; utime, stime are 14, 15
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split(' ').collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

pub struct Bench {
    pub name: &'static str,
    pub description: &'static str,
    pub run: fn() -> anyhow::Result<Vec<Figure>>,
}

pub fn registry() -> Vec<Bench> {
    let mut all = Vec::new();
    all.extend(lbm::benches());
    all.extend(fe::benches());
    all.extend(coupling::benches());
    all.extend(fsi::benches());
    all
}

pub mod coupling;
pub mod fe;
pub mod fsi;
pub mod lbm;
