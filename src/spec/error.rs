//! Configuration errors: every error names the file, the key path and what was expected.

use super::plausible::{Plausible, readable};
use std::fmt;
use std::path::{Path, PathBuf};

/// An invalid or unreadable configuration file.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError {
    /// The file the value came from (`<built-in>` for specs built in code).
    pub file: PathBuf,
    /// Dotted key path, with indices, e.g. `droppers.positions_m[3]`.
    pub key: String,
    /// What was expected, and what was found.
    pub message: String,
}

impl ConfigError {
    /// A new error for `key` in `file`.
    pub fn new(file: &Path, key: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            file: file.to_path_buf(),
            key: key.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.key.is_empty() {
            write!(f, "{}: {}", self.file.display(), self.message)
        } else {
            write!(
                f,
                "{}: key `{}`: {}",
                self.file.display(),
                self.key,
                self.message
            )
        }
    }
}

impl std::error::Error for ConfigError {}

/// Collects checks on one file so that each failed check names its key.
pub(crate) struct Checker<'a> {
    pub file: &'a Path,
}

impl Checker<'_> {
    /// `value` must be finite and strictly positive.
    pub fn positive(&self, key: &str, value: f64) -> Result<f64, ConfigError> {
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            Err(ConfigError::new(
                self.file,
                key,
                format!("expected a finite number > 0, found {value}"),
            ))
        }
    }

    /// `value` must be finite and ≥ 0.
    pub fn non_negative(&self, key: &str, value: f64) -> Result<f64, ConfigError> {
        if value.is_finite() && value >= 0.0 {
            Ok(value)
        } else {
            Err(ConfigError::new(
                self.file,
                key,
                format!("expected a finite number >= 0, found {value}"),
            ))
        }
    }

    /// `value` must be finite.
    pub fn finite(&self, key: &str, value: f64) -> Result<f64, ConfigError> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(ConfigError::new(
                self.file,
                key,
                format!("expected a finite number, found {value}"),
            ))
        }
    }

    /// `value` must be finite and within `range` ([`super::plausible`]).
    pub fn plausible(&self, key: &str, value: f64, range: &Plausible) -> Result<f64, ConfigError> {
        if range.contains(value) {
            Ok(value)
        } else {
            Err(ConfigError::new(
                self.file,
                key,
                format!(
                    "expected {}, found {}",
                    range.expectation(),
                    readable(value)
                ),
            ))
        }
    }

    /// [`Checker::positive`], then [`Checker::plausible`].
    pub fn positive_in(
        &self,
        key: &str,
        value: f64,
        range: &Plausible,
    ) -> Result<f64, ConfigError> {
        self.plausible(key, self.positive(key, value)?, range)
    }

    /// [`Checker::non_negative`], then [`Checker::plausible`].
    pub fn non_negative_in(
        &self,
        key: &str,
        value: f64,
        range: &Plausible,
    ) -> Result<f64, ConfigError> {
        self.plausible(key, self.non_negative(key, value)?, range)
    }

    /// [`Checker::finite`], then [`Checker::plausible`].
    pub fn finite_in(&self, key: &str, value: f64, range: &Plausible) -> Result<f64, ConfigError> {
        self.plausible(key, self.finite(key, value)?, range)
    }

    /// A failed check with a free-form expectation.
    pub fn fail(&self, key: &str, message: impl Into<String>) -> ConfigError {
        ConfigError::new(self.file, key, message)
    }
}

/// Checks the `schema_version` key against the one this build understands.
pub(crate) fn check_schema(file: &Path, found: u32, supported: u32) -> Result<(), ConfigError> {
    if found == supported {
        Ok(())
    } else {
        Err(ConfigError::new(
            file,
            "schema_version",
            format!("expected {supported} (the version this build reads), found {found}"),
        ))
    }
}

/// Reads `path`, the file that key `key` of `file` names, with `read`. An empty name, or a
/// file that cannot be read, is an error of that key (the user must know which line of which
/// file to fix), carrying the reader's cause.
pub(crate) fn read_referenced(
    file: &Path,
    key: &str,
    raw: &Path,
    path: &Path,
    read: &dyn Fn(&Path) -> Result<String, ConfigError>,
) -> Result<String, ConfigError> {
    if raw.as_os_str().is_empty() {
        return Err(ConfigError::new(
            file,
            key,
            "expected the path of a file, found an empty string",
        ));
    }
    read(path).map_err(|e| {
        let cause = e
            .message
            .strip_prefix("cannot read file: ")
            .unwrap_or(&e.message);
        ConfigError::new(
            file,
            key,
            format!("cannot read the file it names, {}: {cause}", path.display()),
        )
    })
}

/// Reads a TOML file and deserialises it, turning parse errors into [`ConfigError`]s
/// that carry the file name, the key and the line.
pub(crate) fn read_toml<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, ConfigError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| ConfigError::new(path, "", format!("cannot read file: {e}")))?;
    parse_toml(path, &text)
}

/// Deserialises TOML text that came from `path`.
pub(crate) fn parse_toml<T: serde::de::DeserializeOwned>(
    path: &Path,
    text: &str,
) -> Result<T, ConfigError> {
    toml::from_str(text).map_err(|e| {
        let msg = e.message().to_string();
        match e.span() {
            Some(span) => {
                let start = span.start.min(text.len());
                let line = text[..start].matches('\n').count() + 1;
                let key = key_path_at(text, start, &msg);
                ConfigError::new(path, key, format!("line {line}: {msg}"))
            }
            None => ConfigError::new(path, "", msg),
        }
    })
}

/// The dotted key path of the TOML item at byte `offset`: the enclosing table (array tables
/// indexed, `masses[1]`) and the key on that line; for a missing field, the field named in the
/// message.
fn key_path_at(text: &str, offset: usize, message: &str) -> String {
    let mut table = String::new();
    let mut counts: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    let mut pos = 0;
    let mut key = String::new();
    for raw in text.split_inclusive('\n') {
        let line = raw.trim();
        let end = pos + raw.len();
        if let Some(name) = line.strip_prefix("[[").and_then(|l| l.split("]]").next()) {
            let name = name.trim().to_string();
            let c = counts.entry(name.clone()).or_insert(0);
            table = format!("{name}[{c}]");
            *c += 1;
        } else if let Some(name) = line.strip_prefix('[').and_then(|l| l.split(']').next()) {
            table = name.trim().to_string();
        }
        if offset < end || end == text.len() {
            if !line.starts_with('[') {
                if let Some((lhs, _)) = line.split_once('=') {
                    key = lhs.trim().to_string();
                }
            }
            break;
        }
        pos = end;
    }
    if let Some(field) = message
        .strip_prefix("missing field `")
        .and_then(|m| m.split('`').next())
    {
        key = field.to_string();
    }
    match (table.is_empty(), key.is_empty()) {
        (true, _) => key,
        (false, true) => table,
        (false, false) => format!("{table}.{key}"),
    }
}
