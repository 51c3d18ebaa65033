//! Run drivers: map a validated case onto the solver crates, advance it, and
//! write output. Physics lives in the crates; this module only connects.

use crate::case::{Case, Physics};

/// Why a run stopped without finishing (exit code 1).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(
        "case.physics = \"{physics}\": the {what} is not available in this build yet ({issue}). \
         The case file is valid; nothing was simulated and no output was written."
    )]
    SolverMissing {
        physics: &'static str,
        what: &'static str,
        issue: &'static str,
    },
    #[error("{0}")]
    Failed(String),
    /// Stopped by `--stop-after-min` at step `steps` (time `time_s` [s]),
    /// with the restart file `restart` written.
    #[error("stopped at step {steps} (t = {time_s} s); restart file {restart}")]
    Stopped {
        time_s: f64,
        steps: u64,
        restart: String,
    },
}

/// Summary figures of a finished run, each keyed by quantity and unit
/// (`ejection_fraction_pct`, `peak_lv_pressure_mmhg`).
#[derive(Debug, Default, Clone, serde::Serialize)]
pub struct RunReport {
    pub case: String,
    pub output_dir: String,
    pub figures: Vec<(String, f64)>,
}

pub mod fluid;
pub mod fsi;
pub mod myocardium;
pub mod stl;
pub mod structure;

/// Open the run's output folder (inside the working directory, see
/// [`crate::output::resolve_run_dir`]) with the case's field selection.
pub fn open_writer(case: &Case) -> Result<crate::output::OutputWriter, RunError> {
    let (dir, options) = output_folder(case)?;
    crate::output::OutputWriter::create(dir, &case.text, crate::VERSION, options)
        .map_err(|e| RunError::Failed(format!("output: {e}")))
}

/// The case's run folder (inside the working directory) and its output options.
pub fn output_folder(
    case: &Case,
) -> Result<(std::path::PathBuf, crate::output::OutputOptions), RunError> {
    let fail = |e: crate::output::OutputError| RunError::Failed(format!("output: {e}"));
    let dir = crate::output::resolve_run_dir(std::path::Path::new("."), &case.output_dir())
        .map_err(fail)?;
    let selection = match case.file.output.as_ref().map(|o| &o.fields) {
        Some(f) if !f.is_empty() => crate::output::Selection::parse(f).map_err(fail)?,
        _ => crate::output::Selection::All,
    };
    let options = crate::output::OutputOptions {
        selection,
        overwrite: true,
        ..Default::default()
    };
    Ok((dir, options))
}

/// Run a validated case.
pub fn run_case(case: &Case, opts: &RunOptions) -> Result<RunReport, RunError> {
    if (opts.resume || opts.stop_after_s.is_some()) && case.file.case.physics != Physics::Fsi {
        return Err(RunError::Failed(format!(
            "--resume / --stop-after-min: case.physics = \"{}\" has no restart files; only FSI \
             runs (physics = \"fsi\") write and resume them",
            format!("{:?}", case.file.case.physics).to_lowercase()
        )));
    }
    match case.file.case.physics {
        Physics::Fsi => fsi::run(case, opts),
        Physics::Fluid => fluid::run(case, opts),
        Physics::Structure => structure::run(case, opts),
    }
}

/// Options from the command line.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    pub quiet: bool,
    pub json: bool,
    /// Continue from the run folder's restart file (FSI runs).
    pub resume: bool,
    /// Stop after this many wall-clock seconds with a restart file (FSI runs).
    pub stop_after_s: Option<f64>,
}
