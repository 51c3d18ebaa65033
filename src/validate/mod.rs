//! `systole validate`: named verification problems.
//!
//! Each problem runs a solver on a case with a known answer and returns one
//! [`Check`] per measured quantity: the measured value, the reference, the
//! error and the tolerance. Physics lives in the solver crates; the functions
//! registered here only set problems up and compare.
//!
//! A crate registers its problems by adding a file beside this one
//! (`lbm.rs`, `fe.rs`, ...) that exposes `pub fn problems() -> Vec<Problem>`,
//! and one line in [`registry`].

use serde::Serialize;

/// How a measured value is compared with its reference.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Tolerance {
    /// |measured - reference| / |reference| <= rel
    Relative { rel: f64 },
    /// |measured - reference| <= abs (in the check's unit)
    Absolute { abs: f64 },
    /// lo <= measured <= hi (a published spread); `reference` is its centre
    Range { lo: f64, hi: f64 },
    /// measured >= min (a rate or a ratio that must reach a bar)
    AtLeast { min: f64 },
    /// measured <= max
    AtMost { max: f64 },
}

/// One measured quantity of a verification problem.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// Quantity name with its unit, e.g. `apex_z_endo_mm`.
    pub quantity: String,
    pub unit: String,
    pub measured: f64,
    pub reference: f64,
    pub tolerance: Tolerance,
    /// Free text: resolution, source of the reference.
    pub note: String,
}

impl Check {
    pub fn new(
        quantity: impl Into<String>,
        unit: impl Into<String>,
        measured: f64,
        reference: f64,
        tolerance: Tolerance,
    ) -> Self {
        Self {
            quantity: quantity.into(),
            unit: unit.into(),
            measured,
            reference,
            tolerance,
            note: String::new(),
        }
    }

    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        self.note = note.into();
        self
    }

    /// The error in the sense of the tolerance: relative for `Relative`,
    /// absolute otherwise.
    pub fn error(&self) -> f64 {
        match self.tolerance {
            Tolerance::Relative { .. } => {
                if self.reference == 0.0 {
                    (self.measured - self.reference).abs()
                } else {
                    ((self.measured - self.reference) / self.reference).abs()
                }
            }
            _ => (self.measured - self.reference).abs(),
        }
    }

    /// A NaN measurement never passes.
    pub fn passed(&self) -> bool {
        if !self.measured.is_finite() {
            return false;
        }
        match self.tolerance {
            Tolerance::Relative { rel } => self.error() <= rel,
            Tolerance::Absolute { abs } => self.error() <= abs,
            Tolerance::Range { lo, hi } => self.measured >= lo && self.measured <= hi,
            Tolerance::AtLeast { min } => self.measured >= min,
            Tolerance::AtMost { max } => self.measured <= max,
        }
    }
}

/// Resolution of a verification run: CI-sized or converged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Coarse grids that finish in seconds (the default; what CI runs).
    Quick,
    /// Converged grids (`--full`), minutes to hours.
    Full,
}

/// A registered verification problem.
pub struct Problem {
    /// Name used on the command line, e.g. `poiseuille`, `land2015`.
    pub name: &'static str,
    /// One line: what is solved and what it is compared with.
    pub description: &'static str,
    pub run: fn(Level) -> anyhow::Result<Vec<Check>>,
}

/// Every registered problem, in the order `systole validate` runs them.
pub fn registry() -> Vec<Problem> {
    let mut all = Vec::new();
    all.extend(lbm::problems());
    all.extend(fe::problems());
    all.extend(myocardium::problems());
    all.extend(coupling::problems());
    all
}

pub mod coupling;
pub mod fe;
pub mod lbm;
pub mod myocardium;

/// Problems too expensive for the quick level: `systole validate` without
/// `--full` skips them and says so (each crate's file lists its own).
pub fn full_only(name: &str) -> bool {
    coupling::FULL_ONLY.contains(&name)
}

/// Results of a `systole validate` run.
pub struct Outcome {
    pub results: Vec<(&'static str, Result<Vec<Check>, String>)>,
    /// Full-only problems skipped at the quick level.
    pub skipped: Vec<&'static str>,
}

impl Outcome {
    pub fn all_passed(&self) -> bool {
        self.results
            .iter()
            .all(|(_, r)| matches!(r, Ok(checks) if checks.iter().all(Check::passed)))
    }

    /// One JSON document: per problem, per check, measured, reference,
    /// error, tolerance and pass/fail.
    pub fn to_json(&self) -> serde_json::Value {
        let problems: Vec<serde_json::Value> = self
            .results
            .iter()
            .map(|(name, r)| match r {
                Ok(checks) => serde_json::json!({
                    "problem": name,
                    "passed": checks.iter().all(Check::passed),
                    "checks": checks.iter().map(|c| serde_json::json!({
                        "quantity": c.quantity,
                        "unit": c.unit,
                        "measured": c.measured,
                        "reference": c.reference,
                        "error": c.error(),
                        "tolerance": c.tolerance,
                        "passed": c.passed(),
                        "note": c.note,
                    })).collect::<Vec<_>>(),
                }),
                Err(e) => serde_json::json!({"problem": name, "passed": false, "error": e}),
            })
            .chain(self.skipped.iter().map(|name| {
                serde_json::json!({"problem": name, "skipped": "full only: run with --full"})
            }))
            .collect();
        serde_json::json!({"all_passed": self.all_passed(), "problems": problems})
    }
}

fn describe(t: &Tolerance) -> String {
    match *t {
        Tolerance::Relative { rel } => format!("rel <= {rel:.3e}"),
        Tolerance::Absolute { abs } => format!("abs <= {abs:.3e}"),
        Tolerance::Range { lo, hi } => format!("in [{lo}, {hi}]"),
        Tolerance::AtLeast { min } => format!(">= {min}"),
        Tolerance::AtMost { max } => format!("<= {max}"),
    }
}

/// Run the selected problems in order, printing a table when `print`.
pub fn run_problems(selected: &[&Problem], level: Level, print: bool) -> Outcome {
    let mut results = Vec::new();
    let mut skipped = Vec::new();
    for p in selected {
        if level == Level::Quick && full_only(p.name) {
            if print {
                eprintln!("== {}: skipped (full only: run with --full)", p.name);
            }
            skipped.push(p.name);
            continue;
        }
        if print {
            eprintln!("== {} ({:?}): {}", p.name, level, p.description);
        }
        let start = std::time::Instant::now();
        let r = (p.run)(level).map_err(|e| format!("{e:#}"));
        if print {
            match &r {
                Ok(checks) => {
                    println!(
                        "{:<22} {:<34} {:>13} {:>13} {:>10} {:<22} result",
                        "problem", "quantity", "measured", "reference", "error", "tolerance"
                    );
                    for c in checks {
                        println!(
                            "{:<22} {:<34} {:>13.6e} {:>13.6e} {:>10.3e} {:<22} {}{}",
                            p.name,
                            c.quantity,
                            c.measured,
                            c.reference,
                            c.error(),
                            describe(&c.tolerance),
                            if c.passed() { "pass" } else { "FAIL" },
                            if c.note.is_empty() {
                                String::new()
                            } else {
                                format!("  ({})", c.note)
                            }
                        );
                    }
                }
                Err(e) => println!("{:<22} error: {e}", p.name),
            }
            eprintln!("   {} took {:.2} s", p.name, start.elapsed().as_secs_f64());
        }
        results.push((p.name, r));
    }
    Outcome { results, skipped }
}
