//! The steady-arm damper study (method.md §5): the same double-pantograph run with a vertical
//! damper of 0 … 250 N·s/m at every steady arm, and the statistics of both pantographs per
//! value. Pure: the case list and the row type; the CLI runs the cases.

use crate::dynamics::run::PantographStats;
use crate::spec::Run;
use serde::{Deserialize, Serialize};
use std::str::FromStr;

/// Most damping values one study may hold.
pub const MAX_VALUES: usize = 1000;

/// An error of the damper study's input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("damping range `{text}`: {reason} (expected START:END:STEP in N·s/m, e.g. 0:250:25)")]
pub struct DampingRangeError {
    /// The text given.
    pub text: String,
    /// What is wrong with it.
    pub reason: String,
}

/// Damping values START, START + STEP, … ≤ END [N·s/m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampingRange {
    /// First value [N·s/m].
    pub start_n_s_per_m: f64,
    /// Last value (inclusive, within rounding) [N·s/m].
    pub end_n_s_per_m: f64,
    /// Step [N·s/m].
    pub step_n_s_per_m: f64,
}

impl DampingRange {
    /// The values, computed as START + k·STEP (no accumulated rounding).
    pub fn values_n_s_per_m(&self) -> Vec<f64> {
        let count = ((self.end_n_s_per_m - self.start_n_s_per_m) / self.step_n_s_per_m + 1e-9)
            .floor() as usize
            + 1;
        (0..count)
            .map(|k| self.start_n_s_per_m + k as f64 * self.step_n_s_per_m)
            .collect()
    }
}

impl FromStr for DampingRange {
    type Err = DampingRangeError;

    fn from_str(text: &str) -> Result<Self, DampingRangeError> {
        let bad = |reason: &str| DampingRangeError {
            text: text.to_owned(),
            reason: reason.to_owned(),
        };
        let parts: Vec<&str> = text.split(':').collect();
        let [a, b, c] = parts.as_slice() else {
            return Err(bad("not three fields separated by `:`"));
        };
        let num = |s: &str, name: &str| {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(&format!("{name} `{s}` is not a finite number")))
        };
        let r = DampingRange {
            start_n_s_per_m: num(a, "START")?,
            end_n_s_per_m: num(b, "END")?,
            step_n_s_per_m: num(c, "STEP")?,
        };
        if r.start_n_s_per_m < 0.0 {
            return Err(bad(
                "START must not be negative (a damper cannot add energy)",
            ));
        }
        if r.end_n_s_per_m < r.start_n_s_per_m {
            return Err(bad("END must not be below START"));
        }
        if r.step_n_s_per_m <= 0.0 {
            return Err(bad("STEP must be positive"));
        }
        if (r.end_n_s_per_m - r.start_n_s_per_m) / r.step_n_s_per_m >= MAX_VALUES as f64 {
            return Err(bad(&format!("more than {MAX_VALUES} values")));
        }
        Ok(r)
    }
}

/// `base` with a vertical damper of `damping_n_s_per_m` at every steady arm.
pub fn with_steady_arm_damper(base: &Run, damping_n_s_per_m: f64) -> Run {
    let mut run = base.clone();
    run.line.steady_arm.vertical_damping_n_s_per_m = damping_n_s_per_m;
    run
}

/// One pantograph at one damping value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DamperRow {
    /// Steady-arm damper [N·s/m].
    pub damping_n_s_per_m: f64,
    /// Pantograph index (0 = leading).
    pub pantograph: usize,
    /// Distance behind the leading pantograph \[m\].
    pub behind_leading_m: f64,
    /// Mean contact force \[N\].
    pub mean_n: f64,
    /// Standard deviation \[N\].
    pub std_n: f64,
    /// σ in 0–5 Hz \[N\].
    pub std_0_5hz_n: f64,
    /// σ in 5–20 Hz \[N\].
    pub std_5_20hz_n: f64,
    /// Largest force \[N\].
    pub max_n: f64,
    /// Smallest force \[N\].
    pub min_n: f64,
    /// Share of the section without contact [%].
    pub contact_loss_percent: f64,
    /// Whether contact was lost at all.
    pub contact_lost: bool,
    /// Largest uplift at a support in the section \[m\].
    pub max_support_uplift_m: f64,
}

impl DamperRow {
    /// The row of one pantograph's statistics.
    pub fn new(damping_n_s_per_m: f64, s: &PantographStats) -> Self {
        let f = &s.force;
        Self {
            damping_n_s_per_m,
            pantograph: s.index,
            behind_leading_m: s.behind_leading_m,
            mean_n: f.mean_n,
            std_n: f.std_n,
            std_0_5hz_n: f.std_0_5hz_n,
            std_5_20hz_n: f.std_5_20hz_n,
            max_n: f.max_n,
            min_n: f.min_n,
            contact_loss_percent: f.contact_loss_percent,
            contact_lost: f.contact_loss_percent > 0.0 || f.min_n <= 0.0,
            max_support_uplift_m: s.max_support_uplift_m,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_parse_and_list_their_values() {
        let r: DampingRange = "0:250:25".parse().unwrap();
        let v = r.values_n_s_per_m();
        assert_eq!(v.len(), 11);
        assert_eq!((v[0], v[10]), (0.0, 250.0));
        let r: DampingRange = "0:0.3:0.1".parse().unwrap();
        assert_eq!(r.values_n_s_per_m().len(), 4);
        for (text, needle) in [
            ("0:250", "three fields"),
            ("-5:250:25", "negative"),
            ("100:50:25", "below START"),
            ("0:250:0", "positive"),
            ("0:x:25", "END `x`"),
            ("0:1e9:1", "more than"),
        ] {
            let e = text.parse::<DampingRange>().unwrap_err().to_string();
            assert!(e.contains(needle) && e.contains(text), "{text}: {e}");
        }
    }
}
