//! Validation of a parsed case: every error names the key path, the value,
//! the allowed range and the reason, and all errors are reported at once.

use std::fmt;

/// One problem with a case file.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseError {
    /// Key path in the file, e.g. `actuators[2].helix_angle_deg`.
    pub key: String,
    /// The offending value as written (empty when the key is missing).
    pub value: String,
    /// What is wrong, with the allowed range and why.
    pub problem: String,
    /// Line in the case file, when known (1-based).
    pub line: Option<usize>,
}

impl fmt::Display for CaseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(line) = self.line {
            write!(f, "line {line}: ")?;
        }
        if self.value.is_empty() {
            write!(f, "`{}`: {}", self.key, self.problem)
        } else {
            write!(f, "`{}` = {}: {}", self.key, self.value, self.problem)
        }
    }
}

/// All problems found in a case file (never empty when returned as an error).
#[derive(Debug, Clone, PartialEq)]
pub struct CaseErrors {
    /// Where the case came from (a path, or `<built-in default>`).
    pub source: String,
    pub errors: Vec<CaseError>,
}

impl fmt::Display for CaseErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.errors.len();
        writeln!(
            f,
            "invalid case file {} ({} problem{}):",
            self.source,
            n,
            if n == 1 { "" } else { "s" }
        )?;
        for e in &self.errors {
            writeln!(f, "  - {e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for CaseErrors {}

/// Collects validation errors while walking the case. Keys are given as full
/// paths (`fluid.dx_mm`); `at` builds them for array entries.
#[derive(Debug, Default)]
pub struct Checker {
    pub errors: Vec<CaseError>,
}

/// Join a section path and a key: `key("actuators[2]", "helix_angle_deg")`.
pub fn key(section: &str, name: &str) -> String {
    if section.is_empty() {
        name.to_string()
    } else {
        format!("{section}.{name}")
    }
}

pub fn show(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else {
        format!("{v}")
    }
}

impl Checker {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn fail(
        &mut self,
        key: impl Into<String>,
        value: impl Into<String>,
        problem: impl Into<String>,
    ) {
        self.errors.push(CaseError {
            key: key.into(),
            value: value.into(),
            problem: problem.into(),
            line: None,
        });
    }

    /// `lo <= v <= hi` (closed interval), finite.
    pub fn range(&mut self, key: &str, v: f64, lo: f64, hi: f64, unit: &str, why: &str) {
        if !v.is_finite() || v < lo || v > hi {
            self.fail(
                key,
                show(v),
                format!("must be in [{lo}, {hi}] {unit}: {why}"),
            );
        }
    }

    /// `lo < v <= hi`: a strictly positive quantity with an upper bound.
    pub fn positive_up_to(&mut self, key: &str, v: f64, hi: f64, unit: &str, why: &str) {
        if !v.is_finite() || v <= 0.0 || v > hi {
            self.fail(key, show(v), format!("must be in (0, {hi}] {unit}: {why}"));
        }
    }

    /// Integer count in `[lo, hi]`.
    pub fn count(&mut self, key: &str, v: i64, lo: i64, hi: i64, why: &str) {
        if v < lo || v > hi {
            self.fail(
                key,
                v.to_string(),
                format!("must be an integer in [{lo}, {hi}]: {why}"),
            );
        }
    }

    /// A key that the chosen variant requires.
    pub fn required<'a, T>(&mut self, key: &str, v: &'a Option<T>, why: &str) -> Option<&'a T> {
        if v.is_none() {
            self.fail(key, "", format!("missing: {why}"));
        }
        v.as_ref()
    }

    /// A key that the chosen variant does not use: refuse it rather than
    /// silently ignore it.
    pub fn unused<T: fmt::Debug>(&mut self, key: &str, v: &Option<T>, why: &str) {
        if let Some(v) = v {
            self.fail(key, format!("{v:?}"), format!("not used here: {why}"));
        }
    }

    pub fn finish(self, source: &str) -> Result<(), CaseErrors> {
        if self.errors.is_empty() {
            Ok(())
        } else {
            Err(CaseErrors {
                source: source.to_string(),
                errors: self.errors,
            })
        }
    }
}
