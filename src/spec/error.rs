//! Configuration errors: every error names the file, the key path and what was expected.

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
        let line = e
            .span()
            .map(|s| text[..s.start.min(text.len())].lines().count().max(1));
        let msg = e.message().to_string();
        let message = match line {
            Some(l) => format!("line {l}: {msg}"),
            None => msg,
        };
        ConfigError::new(path, "", message)
    })
}
