//! [`ConformanceReport`]: what the suite found.

use core::fmt;

/// Which way the messages of a check travelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Direction {
    /// Emulator sends, rig receives.
    EmulatorToRig,
    /// Rig sends, emulator receives.
    RigToEmulator,
}

/// Result of one check in one direction.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CheckResult {
    /// Check name.
    pub name: &'static str,
    /// Direction checked.
    pub direction: Direction,
    /// `Ok`, or why it failed.
    pub outcome: Result<(), String>,
}

/// All results of a suite run.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ConformanceReport {
    /// One entry per check and direction, in run order.
    pub checks: Vec<CheckResult>,
}

impl ConformanceReport {
    pub(super) fn push(&mut self, result: CheckResult) {
        self.checks.push(result);
    }

    /// `true` when every check passed (and at least one ran).
    pub fn passed(&self) -> bool {
        !self.checks.is_empty() && self.checks.iter().all(|c| c.outcome.is_ok())
    }

    /// The failed checks.
    pub fn failures(&self) -> impl Iterator<Item = &CheckResult> {
        self.checks.iter().filter(|c| c.outcome.is_err())
    }

    /// Panics with the full report unless every check passed; for tests.
    ///
    /// # Panics
    ///
    /// When a check failed or none ran.
    pub fn assert_passed(&self) {
        assert!(self.passed(), "link conformance failed:\n{self}");
    }
}

impl fmt::Display for ConformanceReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for c in &self.checks {
            match &c.outcome {
                Ok(()) => writeln!(f, "ok    {:?} {}", c.direction, c.name)?,
                Err(e) => writeln!(f, "FAIL  {:?} {}: {e}", c.direction, c.name)?,
            }
        }
        let failed = self.failures().count();
        write!(
            f,
            "{} of {} checks passed",
            self.checks.len() - failed,
            self.checks.len()
        )
    }
}
