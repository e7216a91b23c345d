//! Result types of the real-time readiness check.

use std::fmt;

use serde::Serialize;

/// Verdict on one readiness item.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Fine for real-time use.
    Ok,
    /// Works, but timing may suffer.
    Warn,
    /// Likely to break real-time behaviour.
    Bad,
    /// Could not be determined.
    Unknown,
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(match self {
            Self::Ok => "ok",
            Self::Warn => "warn",
            Self::Bad => "bad",
            Self::Unknown => "unknown",
        })
    }
}

/// One readiness item.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct RtCheckItem {
    /// Short name, e.g. `clocksource`.
    pub name: &'static str,
    /// What was found, e.g. `tsc`.
    pub value: String,
    /// Verdict.
    pub verdict: Verdict,
    /// One line of advice.
    pub advice: String,
}

impl RtCheckItem {
    pub(crate) fn new(
        name: &'static str,
        value: impl Into<String>,
        verdict: Verdict,
        advice: impl Into<String>,
    ) -> Self {
        Self {
            name,
            value: value.into(),
            verdict,
            advice: advice.into(),
        }
    }
}

/// All readiness items of [`crate::rt_check::check`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct RtCheckReport {
    /// Items in a fixed order.
    pub items: Vec<RtCheckItem>,
}

impl RtCheckReport {
    /// The worst verdict (`Bad` > `Warn` > `Unknown` > `Ok`).
    pub fn worst(&self) -> Verdict {
        let rank = |v: Verdict| match v {
            Verdict::Ok => 0,
            Verdict::Unknown => 1,
            Verdict::Warn => 2,
            Verdict::Bad => 3,
        };
        self.items
            .iter()
            .map(|i| i.verdict)
            .max_by_key(|v| rank(*v))
            .unwrap_or(Verdict::Unknown)
    }

    /// The item called `name`.
    pub fn item(&self, name: &str) -> Option<&RtCheckItem> {
        self.items.iter().find(|i| i.name == name)
    }
}

impl fmt::Display for RtCheckReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let width = self.items.iter().map(|i| i.value.len()).max().unwrap_or(0);
        let width = width.min(40);
        for (n, item) in self.items.iter().enumerate() {
            if n > 0 {
                writeln!(f)?;
            }
            write!(
                f,
                "{:<7} {:<15} {:<width$}  {}",
                item.verdict, item.name, item.value, item.advice
            )?;
        }
        Ok(())
    }
}
