//! Case files: TOML in, a validated [`CaseFile`] out, before any work starts.
//!
//! Parsing is two stages. Serde reads the text into the schema
//! ([`schema`]), refusing unknown keys and wrong types with the key path
//! (`actuators[2].helix_angle_deg`). Then [`validate`] checks ranges and
//! the consistency between sections, collecting every problem. Either
//! stage's errors come back as [`CaseErrors`], which the CLI prints and
//! maps to exit code 2.
//!
//! The unit convention (the unit is in the key name) is documented in
//! [`schema`] and in `cases/README.md`.

pub mod check;
pub mod schema;
pub mod validate;

pub use check::{CaseError, CaseErrors, Checker};
pub use schema::*;

use std::path::Path;

/// The built-in default case: seed 1's optimized design at coarse
/// resolution (`systole run` without a case file).
pub const DEFAULT_CASE: &str = include_str!("../../cases/systolic_optimized.toml");
pub const DEFAULT_CASE_NAME: &str = "<built-in default: cases/systolic_optimized.toml>";

/// A case as loaded: the parsed schema and the original text (which is
/// stored in every output file).
#[derive(Debug, Clone)]
pub struct Case {
    pub file: CaseFile,
    pub text: String,
    /// Where it came from (a path or the built-in name).
    pub source: String,
    /// Folder of the case file, for relative paths inside it (waveform CSVs).
    pub base_dir: std::path::PathBuf,
}

impl Case {
    /// Parse and validate a case given as text.
    pub fn from_toml(text: &str, source: &str) -> Result<Case, CaseErrors> {
        let file = parse(text, source)?;
        let mut ck = Checker::new();
        validate::validate_case(&file, &mut ck);
        ck.finish(source)?;
        Ok(Case {
            file,
            text: text.to_string(),
            source: source.to_string(),
            base_dir: std::path::PathBuf::from("."),
        })
    }

    /// Read, parse and validate a case file.
    pub fn load(path: &Path) -> Result<Case, CaseErrors> {
        let source = path.display().to_string();
        let bytes = std::fs::read(path)
            .map_err(|e| single(&source, "", "", format!("cannot read the case file: {e}")))?;
        let text = String::from_utf8(bytes).map_err(|e| {
            single(
                &source,
                "",
                "",
                format!("the case file is not UTF-8 text: {e}"),
            )
        })?;
        let mut case = Case::from_toml(&text, &source)?;
        case.base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok(case)
    }

    /// The built-in default case.
    pub fn default_case() -> Case {
        Case::from_toml(DEFAULT_CASE, DEFAULT_CASE_NAME)
            .expect("the built-in default case is valid (tested)")
    }

    /// The output folder: `output.directory`, or `runs/<case.name>`.
    pub fn output_dir(&self) -> std::path::PathBuf {
        match self.file.output.as_ref().and_then(|o| o.directory.as_ref()) {
            Some(d) => d.into(),
            None => Path::new("runs").join(&self.file.case.name),
        }
    }
}

fn single(source: &str, key: &str, value: &str, problem: String) -> CaseErrors {
    CaseErrors {
        source: source.to_string(),
        errors: vec![CaseError {
            key: key.to_string(),
            value: value.to_string(),
            problem,
            line: None,
        }],
    }
}

/// Stage one: TOML syntax and the schema, with key paths.
pub fn parse(text: &str, source: &str) -> Result<CaseFile, CaseErrors> {
    let line_of = |span: Option<std::ops::Range<usize>>| {
        span.map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1)
    };
    let de = toml::Deserializer::parse(text).map_err(|e| CaseErrors {
        source: source.to_string(),
        errors: vec![CaseError {
            key: String::new(),
            value: String::new(),
            problem: format!("malformed TOML: {}", e.message()),
            line: line_of(e.span()),
        }],
    })?;
    serde_path_to_error::deserialize::<_, CaseFile>(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.inner();
        let line = line_of(inner.span());
        let (key, problem) = explain(&path, inner.message());
        CaseErrors {
            source: source.to_string(),
            errors: vec![CaseError {
                key,
                value: String::new(),
                problem,
                line,
            }],
        }
    })
}

/// Turn serde's message into a key path and an explanation with a hint.
fn explain(path: &str, message: &str) -> (String, String) {
    let section = if path == "." { "" } else { path };
    let quoted: Vec<&str> = message.split('`').skip(1).step_by(2).collect();
    if let Some(rest) = message.strip_prefix("unknown field `") {
        let name = rest.split('`').next().unwrap_or("");
        let expected: Vec<&str> = quoted.iter().skip(1).copied().collect();
        let already = section == name || section.ends_with(&format!(".{name}"));
        let key = if already {
            section.to_string()
        } else {
            check::key(section, name)
        };
        let hint = unit_hint(name, &expected)
            .or_else(|| nearest(name, &expected).map(|n| format!("did you mean `{n}`?")))
            .unwrap_or_default();
        let allowed = if expected.is_empty() {
            "this section takes no keys".to_string()
        } else {
            format!("allowed keys here: {}", expected.join(", "))
        };
        return (
            key,
            format!("unknown key. {hint} ({allowed})").replace(".  (", ". ("),
        );
    }
    if let Some(rest) = message.strip_prefix("missing field `") {
        let name = rest.split('`').next().unwrap_or("");
        let what = if name.is_empty() { "key" } else { name };
        let already = section == what || section.ends_with(&format!(".{what}"));
        let key = if already {
            section.to_string()
        } else {
            check::key(section, what)
        };
        return (key, "missing: this key is required".to_string());
    }
    if message.starts_with("unknown variant") {
        let got = quoted.first().copied().unwrap_or("");
        let allowed: Vec<&str> = quoted.iter().skip(1).copied().collect();
        return (
            section.to_string(),
            format!("unknown choice {got:?}; allowed: {}", allowed.join(", ")),
        );
    }
    if message.starts_with("invalid type: string")
        && (message.contains("f64") || message.contains("i64"))
    {
        return (
            section.to_string(),
            format!(
                "{message}: write a plain number; the unit is part of the key name (e.g. `wall_thickness_mm = 13.4`)"
            ),
        );
    }
    (section.to_string(), message.to_string())
}

/// `wall_thickness_cm` when `wall_thickness_mm` exists: a wrong unit.
fn unit_hint(name: &str, expected: &[&str]) -> Option<String> {
    let stem = |s: &str| -> String {
        let parts: Vec<&str> = s.split('_').collect();
        // Strip unit-looking trailing parts (mm, kpa, per, mpa, s, m, ...).
        let mut n = parts.len();
        while n > 1 && is_unit_token(parts[n - 1]) {
            n -= 1;
        }
        parts[..n].join("_")
    };
    let s = stem(name);
    if s == name && !expected.iter().any(|e| stem(e) == s && *e != name) {
        return None;
    }
    expected
        .iter()
        .find(|e| stem(e) == s && **e != name)
        .map(|e| format!("wrong unit? the key for this quantity is `{e}` (unit in the key name)."))
}

fn is_unit_token(t: &str) -> bool {
    matches!(
        t,
        "m" | "mm"
            | "cm"
            | "um"
            | "s"
            | "ms"
            | "pa"
            | "kpa"
            | "mpa"
            | "gpa"
            | "mmhg"
            | "deg"
            | "rad"
            | "kg"
            | "m3"
            | "ml"
            | "l"
            | "n"
            | "per"
            | "hz"
            | "g"
            | "in"
            | "psi"
            | "cm3"
    ) || t.starts_with("m3")
}

/// Closest allowed key within edit distance 3.
fn nearest<'a>(name: &str, expected: &[&'a str]) -> Option<&'a str> {
    expected
        .iter()
        .map(|e| (edit_distance(name, e), *e))
        .filter(|(d, _)| *d <= 3)
        .min()
        .map(|(_, e)| e)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_hint_finds_the_right_key() {
        let h = unit_hint(
            "wall_thickness_cm",
            &["outer_radius_mm", "wall_thickness_mm"],
        )
        .unwrap();
        assert!(h.contains("wall_thickness_mm"), "{h}");
        assert!(unit_hint("colour", &["outer_radius_mm"]).is_none());
    }

    #[test]
    fn edit_distance_basics() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(nearest("dx_m", &["dx_mm", "dt_s"]), Some("dx_mm"));
    }
}
