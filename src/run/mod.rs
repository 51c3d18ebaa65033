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
}

/// Summary figures of a finished run, each keyed by quantity and unit
/// (`ejection_fraction_pct`, `peak_lv_pressure_mmhg`).
#[derive(Debug, Default, Clone, serde::Serialize)]
pub struct RunReport {
    pub case: String,
    pub output_dir: String,
    pub figures: Vec<(String, f64)>,
}

/// Run a validated case.
pub fn run_case(case: &Case, _opts: &RunOptions) -> Result<RunReport, RunError> {
    match case.file.case.physics {
        Physics::Fsi => Err(RunError::SolverMissing {
            physics: "fsi",
            what: "two-way immersed-boundary FSI coupling",
            issue: "the coupling issue",
        }),
        Physics::Fluid => Err(RunError::SolverMissing {
            physics: "fluid",
            what: "Lattice Boltzmann fluid run driver",
            issue: "the lbm issue",
        }),
        Physics::Structure => Err(RunError::SolverMissing {
            physics: "structure",
            what: "finite-element structural run driver",
            issue: "the fe core issue",
        }),
    }
}

/// Options from the command line.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    pub quiet: bool,
    pub json: bool,
}
