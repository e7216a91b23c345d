//! Interval sweeps of the double-pantograph method (method.md §5): the list of cases (speed ×
//! spacing of the second pantograph), its deterministic split into shards, the evaluation of
//! one case, and the merge of shard results into the result of the whole sweep.
//!
//! Pure: no threads, files or clocks. The command line runs the cases in parallel and reads
//! and writes the shard files ([`SweepResult`] as JSON).
//!
//! # Determinism
//! Every case is evaluated on its own from the same assembled structure and a copy of the base
//! run, so its numbers do not depend on which other cases run, in which order or on which
//! thread: merging the shards of a sweep gives exactly the rows of the unsharded sweep.
//!
//! ```
//! use catenary::method::sweep::{Shard, SpacingRange};
//! let spacings: SpacingRange = "95:320:5".parse().unwrap();
//! assert_eq!(spacings.values_m().len(), 46);
//! let shard: Shard = "2/4".parse().unwrap();
//! assert_eq!(shard.select(10), vec![1, 5, 9]);
//! ```

use crate::display::Sig;
use crate::dynamics::run::{PantographStats, RecordOptions, RunError, simulate_on};
use crate::fem::Structure;
use crate::method::intervals::IntervalInputs;
use crate::modal::ReducedModel;
use crate::modal::simulate::{ModalRunError, ModalRunOptions, simulate_modal};
use crate::spec::Run;
use serde::{Deserialize, Serialize};
use std::str::FromStr;

/// Version of the [`SweepResult`] layout (shard files); bumped when fields change.
pub const SWEEP_FORMAT_VERSION: u32 = 1;

/// Largest number of spacings a [`SpacingRange`] may expand to.
pub const MAX_SPACINGS: usize = 100_000;

/// Relative tolerance on the last value of a range: `A:B:STEP` includes `B` when
/// `(B − A)/STEP` is within `RANGE_TOLERANCE` of an integer (decimal steps such as 0.1).
const RANGE_TOLERANCE: f64 = 1e-9;

/// Errors of sweep planning and merging.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// A spacing range does not parse or is empty.
    #[error("spacing range `{text}`: {reason} (expected START:END:STEP in metres, e.g. 95:320:5)")]
    BadRange {
        /// The text given.
        text: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A shard does not parse.
    #[error("shard `{text}`: {reason} (expected i/n with 1 <= i <= n, e.g. 2/8)")]
    BadShard {
        /// The text given.
        text: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The base run has fewer than two pantographs.
    #[error("a spacing sweep needs at least two pantographs; the run has {found}")]
    TooFewPantographs {
        /// Number of pantographs of the run.
        found: usize,
    },
    /// A speed is not finite and positive, or not below the contact-wire wave speed.
    #[error(
        "--speed-kmh {}: expected a speed above 0 and below the contact wire's wave speed, {} \
         km/h ({} m/s)",
        Sig(*speed_mps * 3.6),
        Sig(*wave_speed_mps * 3.6),
        Sig(*wave_speed_mps)
    )]
    BadSpeed {
        /// The speed [m/s].
        speed_mps: f64,
        /// The wave speed [m/s].
        wave_speed_mps: f64,
    },
    /// The plan has no speed.
    #[error("a sweep needs at least one speed")]
    NoSpeed,
    /// A speed is given twice (its cases would run twice and appear twice in the table).
    #[error("--speed-kmh: {speed_kmh:.1} km/h is given twice")]
    DuplicateSpeed {
        /// The speed [km/h].
        speed_kmh: f64,
    },
    /// [`merge`] was given nothing.
    #[error("no shard to merge")]
    NoShards,
    /// A part given to [`merge`] is not a shard (it has no `i/n`).
    #[error("part {part} is not a shard file (it holds a whole sweep)")]
    NotAShard {
        /// Position of the part in the argument list (from 1).
        part: usize,
    },
    /// A shard file has another format version.
    #[error("part {part} has format version {found}, this build reads {expected}")]
    FormatVersion {
        /// Position of the part (from 1).
        part: usize,
        /// Its version.
        found: u32,
        /// [`SWEEP_FORMAT_VERSION`].
        expected: u32,
    },
    /// Shards of different sweeps (another plan or another shard count).
    #[error("part {part} belongs to another sweep than part 1 ({what} differs)")]
    Mismatch {
        /// Position of the part (from 1).
        part: usize,
        /// What differs.
        what: &'static str,
    },
    /// The same shard was given twice.
    #[error("shard {index}/{count} is given twice")]
    DuplicateShard {
        /// Shard index (from 1).
        index: usize,
        /// Shard count.
        count: usize,
    },
    /// Shards are missing.
    #[error("shards missing: {missing:?} of {count} (all of 1..={count} are needed)")]
    MissingShards {
        /// Missing indices (from 1).
        missing: Vec<usize>,
        /// Shard count.
        count: usize,
    },
    /// A shard's cases hold another number of pantographs than the first part's.
    #[error(
        "part {part} holds the rows of {found} pantograph(s) per case, part 1 of {expected} (a row \
         is missing, or the parts belong to different sweeps)"
    )]
    PantographCount {
        /// The part (from 1, in the order given).
        part: usize,
        /// Its pantographs per case.
        found: usize,
        /// The first part's.
        expected: usize,
    },
    /// A shard holds a row of a case that is not its own, or misses one of its cases.
    #[error("shard {index}/{count}: {reason}")]
    BadShardContent {
        /// Shard index (from 1).
        index: usize,
        /// Shard count.
        count: usize,
        /// What is wrong.
        reason: String,
    },
}

/// Spacings `A, A + STEP, …` up to `B`, written `A:B:STEP` (metres).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpacingRange {
    /// First spacing \[m\].
    pub start_m: f64,
    /// Last spacing, included when on the grid \[m\].
    pub end_m: f64,
    /// Step \[m\].
    pub step_m: f64,
}

impl SpacingRange {
    /// The spacings `start + i·step`, `i = 0, 1, …`, not beyond `end` (computed from `i`, not
    /// accumulated, so they do not drift).
    pub fn values_m(&self) -> Vec<f64> {
        (0..self.count())
            .map(|i| self.start_m + i as f64 * self.step_m)
            .collect()
    }

    fn count(&self) -> usize {
        ((self.end_m - self.start_m) / self.step_m + RANGE_TOLERANCE).floor() as usize + 1
    }
}

impl FromStr for SpacingRange {
    type Err = SweepError;

    fn from_str(text: &str) -> Result<Self, SweepError> {
        let bad = |reason: String| SweepError::BadRange {
            text: text.to_owned(),
            reason,
        };
        let parts: Vec<&str> = text.split(':').collect();
        if parts.len() != 3 {
            return Err(bad(format!(
                "{} field(s) separated by `:`, expected 3",
                parts.len()
            )));
        }
        let mut v = [0.0; 3];
        for (slot, (part, name)) in v.iter_mut().zip(parts.iter().zip(["START", "END", "STEP"])) {
            *slot = part
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(format!("{name} `{part}` is not a finite number")))?;
        }
        let range = SpacingRange {
            start_m: v[0],
            end_m: v[1],
            step_m: v[2],
        };
        if range.start_m < 0.0 {
            return Err(bad("START must not be negative".into()));
        }
        if range.end_m < range.start_m {
            return Err(bad("END must not be below START".into()));
        }
        if range.step_m <= 0.0 {
            return Err(bad("STEP must be positive".into()));
        }
        let count = (range.end_m - range.start_m) / range.step_m;
        if count >= MAX_SPACINGS as f64 {
            return Err(bad(format!(
                "more than {MAX_SPACINGS} spacings; use a larger STEP"
            )));
        }
        Ok(range)
    }
}

/// The `index`-th of `count` disjoint subsets of a case list (`index` from 1), written `i/n`.
///
/// Case `j` (from 0) belongs to shard `j mod n + 1`: round-robin, so every shard gets a share of
/// every speed (the cost of a case grows as the speed falls).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which subset, `1..=count`.
    pub index: usize,
    /// Number of subsets.
    pub count: usize,
}

impl Shard {
    /// Whether case `case` (from 0) is in this shard.
    pub fn contains(&self, case: usize) -> bool {
        case % self.count == self.index - 1
    }

    /// The cases of `0..case_count` in this shard, increasing.
    pub fn select(&self, case_count: usize) -> Vec<usize> {
        (0..case_count).filter(|&c| self.contains(c)).collect()
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = SweepError;

    fn from_str(text: &str) -> Result<Self, SweepError> {
        let bad = |reason: &str| SweepError::BadShard {
            text: text.to_owned(),
            reason: reason.to_owned(),
        };
        let (i, n) = text
            .split_once('/')
            .ok_or_else(|| bad("no `/` between i and n"))?;
        let index: usize = i
            .trim()
            .parse()
            .map_err(|_| bad("i is not a whole number"))?;
        let count: usize = n
            .trim()
            .parse()
            .map_err(|_| bad("n is not a whole number"))?;
        if count == 0 {
            return Err(bad("n must be at least 1"));
        }
        if index == 0 || index > count {
            return Err(bad("i must be between 1 and n"));
        }
        Ok(Shard { index, count })
    }
}

/// What a sweep runs: every speed with every spacing of the second pantograph, on one model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepPlan {
    /// Name of the base run.
    pub run_name: String,
    /// Speeds [m/s].
    pub speeds_mps: Vec<f64>,
    /// Spacings of the second pantograph behind the leading one \[m\].
    pub spacings_m: Vec<f64>,
    /// The model every case runs on (shard files written before it was recorded ran the full
    /// model).
    #[serde(default)]
    pub model: SweepModel,
    /// Time step of every case \[s\] (`None` in shard files written before it was recorded: the
    /// run's own).
    #[serde(default)]
    pub time_step_s: Option<f64>,
}

/// The model of a sweep's cases. Part of the plan, so that shards of different models never
/// merge.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum SweepModel {
    /// The full nonlinear FEM.
    #[default]
    Full,
    /// The reduced modal model.
    Modal {
        /// Cut-off of its eigenmodes \[Hz\].
        max_hz: f64,
        /// Dropper pseudo-modes added to them.
        pseudo_modes: usize,
        /// Eigenmodes below the cut-off.
        eigenmodes: usize,
    },
}

/// One case of a sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepCase {
    /// Position in the plan's case list (from 0).
    pub index: usize,
    /// Speed [m/s].
    pub speed_mps: f64,
    /// Spacing of the second pantograph \[m\].
    pub spacing_m: f64,
}

impl SweepPlan {
    /// A plan over `base` with these speeds (`None`: the run's own speed) and spacings.
    ///
    /// # Errors
    /// [`SweepError::TooFewPantographs`], [`SweepError::NoSpeed`], [`SweepError::BadSpeed`].
    pub fn new(
        base: &Run,
        speeds_mps: Option<Vec<f64>>,
        spacings: &SpacingRange,
    ) -> Result<Self, SweepError> {
        if base.pantographs.len() < 2 {
            return Err(SweepError::TooFewPantographs {
                found: base.pantographs.len(),
            });
        }
        let speeds_mps = speeds_mps.unwrap_or_else(|| vec![base.speed_mps]);
        if speeds_mps.is_empty() {
            return Err(SweepError::NoSpeed);
        }
        let wave_speed_mps = base.line.contact.wave_speed_mps();
        if let Some(&speed_mps) = speeds_mps
            .iter()
            .find(|&&v| !(v.is_finite() && v > 0.0 && v < wave_speed_mps))
        {
            return Err(SweepError::BadSpeed {
                speed_mps,
                wave_speed_mps,
            });
        }
        for (i, &v) in speeds_mps.iter().enumerate() {
            if speeds_mps[..i].contains(&v) {
                return Err(SweepError::DuplicateSpeed { speed_kmh: v * 3.6 });
            }
        }
        Ok(Self {
            run_name: base.name.clone(),
            speeds_mps,
            spacings_m: spacings.values_m(),
            model: SweepModel::Full,
            time_step_s: Some(base.time_step_s),
        })
    }

    /// Every case, speed by speed, spacings increasing within a speed.
    pub fn cases(&self) -> Vec<SweepCase> {
        self.speeds_mps
            .iter()
            .flat_map(|&speed_mps| self.spacings_m.iter().map(move |&s| (speed_mps, s)))
            .enumerate()
            .map(|(index, (speed_mps, spacing_m))| SweepCase {
                index,
                speed_mps,
                spacing_m,
            })
            .collect()
    }

    /// Number of cases.
    pub fn case_count(&self) -> usize {
        self.speeds_mps.len() * self.spacings_m.len()
    }
}

impl SweepCase {
    /// The base run at this case's speed with the second pantograph at this case's spacing.
    pub fn apply(&self, base: &Run) -> Run {
        base.with_speed_mps(self.speed_mps)
            .with_spacing(1, self.spacing_m)
    }
}

/// EN 50318 statistics of one pantograph in one case (one CSV row).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRow {
    /// Case index in the plan (from 0).
    pub case: usize,
    /// Speed [m/s].
    pub speed_mps: f64,
    /// Spacing of the second pantograph \[m\].
    pub spacing_m: f64,
    /// Pantograph index (0 = leading).
    pub pantograph: usize,
    /// Distance of this pantograph behind the leading one \[m\].
    pub behind_leading_m: f64,
    /// Mean contact force F_m \[N\].
    pub mean_n: f64,
    /// Standard deviation σ \[N\].
    pub std_n: f64,
    /// σ in 0–5 Hz \[N\].
    pub std_0_5hz_n: f64,
    /// σ in 5–20 Hz \[N\].
    pub std_5_20hz_n: f64,
    /// F_m + 3σ \[N\].
    pub stat_max_n: f64,
    /// F_m − 3σ \[N\].
    pub stat_min_n: f64,
    /// Largest low-passed contact force \[N\].
    pub max_n: f64,
    /// Smallest low-passed contact force \[N\].
    pub min_n: f64,
    /// Share of the section's samples without contact \[%\].
    pub contact_loss_percent: f64,
    /// Largest contact-wire uplift at a support of the section under this pantograph \[m\].
    pub max_support_uplift_m: f64,
}

impl SweepRow {
    fn new(case: &SweepCase, p: &PantographStats) -> Self {
        let f = &p.force;
        Self {
            case: case.index,
            speed_mps: case.speed_mps,
            spacing_m: case.spacing_m,
            pantograph: p.index,
            behind_leading_m: p.behind_leading_m,
            mean_n: f.mean_n,
            std_n: f.std_n,
            std_0_5hz_n: f.std_0_5hz_n,
            std_5_20hz_n: f.std_5_20hz_n,
            stat_max_n: f.stat_max_n,
            stat_min_n: f.stat_min_n,
            max_n: f.max_n,
            min_n: f.min_n,
            contact_loss_percent: f.contact_loss_percent,
            max_support_uplift_m: p.max_support_uplift_m,
        }
    }
}

/// Runs one case on `structure` (assembled once from the base run's line) and returns one row
/// per pantograph, leading first. Dropper forces are not recorded.
///
/// # Errors
/// The errors of [`simulate_on`].
pub fn evaluate(
    base: &Run,
    structure: &Structure,
    case: &SweepCase,
) -> Result<Vec<SweepRow>, RunError> {
    let run = case.apply(base);
    let out = simulate_on(
        &run,
        structure,
        RecordOptions { dropper_every: 0 },
        &mut |_| {},
    )?;
    Ok(out.stats.iter().map(|p| SweepRow::new(case, p)).collect())
}

/// [`evaluate`] on the reduced modal model `model` of the base run's line (the caller checks
/// that it belongs to that line).
///
/// # Errors
/// The errors of [`simulate_modal`].
pub fn evaluate_modal(
    base: &Run,
    model: &ReducedModel,
    case: &SweepCase,
) -> Result<Vec<SweepRow>, ModalRunError> {
    let run = case.apply(base);
    let options = ModalRunOptions {
        record: RecordOptions { dropper_every: 0 },
        ..ModalRunOptions::default()
    };
    let out = simulate_modal(&run, model, options, &mut |_| {})?;
    Ok(out
        .outcome
        .stats
        .iter()
        .map(|p| SweepRow::new(case, p))
        .collect())
}

/// The inputs of the interval formulas at one speed, for the plot overlays.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpeedIntervals {
    /// Speed [m/s].
    pub speed_mps: f64,
    /// Span, wave speed and (when known) `f_c`, `L_c` at this speed.
    pub inputs: IntervalInputs,
}

/// The result of a sweep or of one shard of it (the shard file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepResult {
    /// [`SWEEP_FORMAT_VERSION`] of the writer.
    pub format_version: u32,
    /// What the whole sweep runs.
    pub plan: SweepPlan,
    /// `Some(i/n)` for a shard, `None` for a whole (or merged) sweep.
    pub shard: Option<Shard>,
    /// Interval-formula inputs per speed (for overlays), as known to the writer.
    pub intervals: Vec<SpeedIntervals>,
    /// One row per case and pantograph, by case, then pantograph.
    pub rows: Vec<SweepRow>,
}

impl SweepResult {
    /// A result of `rows` (sorted here by case, then pantograph).
    pub fn new(
        plan: SweepPlan,
        shard: Option<Shard>,
        intervals: Vec<SpeedIntervals>,
        mut rows: Vec<SweepRow>,
    ) -> Self {
        sort_rows(&mut rows);
        Self {
            format_version: SWEEP_FORMAT_VERSION,
            plan,
            shard,
            intervals,
            rows,
        }
    }

    /// The rows of pantograph `pantograph` at speed `speed_mps`, by spacing.
    pub fn series(&self, speed_mps: f64, pantograph: usize) -> Vec<&SweepRow> {
        self.rows
            .iter()
            .filter(|r| r.speed_mps == speed_mps && r.pantograph == pantograph)
            .collect()
    }

    /// Index of the last (trailing) pantograph in the rows, 0 when there are none.
    pub fn trailing_index(&self) -> usize {
        self.rows.iter().map(|r| r.pantograph).max().unwrap_or(0)
    }
}

fn sort_rows(rows: &mut [SweepRow]) {
    rows.sort_by_key(|r| (r.case, r.pantograph));
}

/// Merges the shard files of one sweep into the result of the whole sweep (`shard: None`).
///
/// Checks that every part is a shard of the same plan and shard count, that every shard
/// `1..=n` is there exactly once, and that each shard holds rows of exactly its own cases.
/// The interval inputs (plot overlays) are taken from shard 1, the one that computes them.
///
/// # Errors
/// [`SweepError::NoShards`], [`SweepError::NotAShard`], [`SweepError::FormatVersion`],
/// [`SweepError::Mismatch`], [`SweepError::DuplicateShard`], [`SweepError::MissingShards`],
/// [`SweepError::BadShardContent`].
pub fn merge(parts: &[SweepResult]) -> Result<SweepResult, SweepError> {
    let first = parts.first().ok_or(SweepError::NoShards)?;
    let mut count = 0;
    let mut seen: Vec<bool> = Vec::new();
    let mut pantographs = None;
    for (k, part) in parts.iter().enumerate() {
        let n = k + 1;
        if part.format_version != SWEEP_FORMAT_VERSION {
            return Err(SweepError::FormatVersion {
                part: n,
                found: part.format_version,
                expected: SWEEP_FORMAT_VERSION,
            });
        }
        let shard = part.shard.ok_or(SweepError::NotAShard { part: n })?;
        if k == 0 {
            count = shard.count;
            seen = vec![false; count];
        }
        if part.plan != first.plan {
            let what = if part.plan.model != first.plan.model {
                "the model"
            } else if part.plan.time_step_s != first.plan.time_step_s {
                "the time step"
            } else {
                "the plan"
            };
            return Err(SweepError::Mismatch { part: n, what });
        }
        if shard.count != count {
            return Err(SweepError::Mismatch {
                part: n,
                what: "the shard count",
            });
        }
        if std::mem::replace(&mut seen[shard.index - 1], true) {
            return Err(SweepError::DuplicateShard {
                index: shard.index,
                count,
            });
        }
        let n_pantographs = check_shard_content(part, shard)?;
        if let Some(found) = n_pantographs {
            let expected = *pantographs.get_or_insert(found);
            if expected != found {
                return Err(SweepError::PantographCount {
                    part: n,
                    found,
                    expected,
                });
            }
        }
    }
    let missing: Vec<usize> = (1..=count).filter(|i| !seen[i - 1]).collect();
    if !missing.is_empty() {
        return Err(SweepError::MissingShards { missing, count });
    }
    let rows = parts.iter().flat_map(|p| p.rows.iter().cloned()).collect();
    let intervals = parts
        .iter()
        .find(|p| p.shard.is_some_and(|s| s.index == 1))
        .map_or_else(Vec::new, |p| p.intervals.clone());
    Ok(SweepResult::new(first.plan.clone(), None, intervals, rows))
}

/// Checks that a shard holds exactly its own cases, each row at its case's speed and spacing,
/// and the same pantographs (0, 1, …) in every case; returns their count (`None`: no case).
fn check_shard_content(part: &SweepResult, shard: Shard) -> Result<Option<usize>, SweepError> {
    let bad = |reason: String| SweepError::BadShardContent {
        index: shard.index,
        count: shard.count,
        reason,
    };
    let expected = shard.select(part.plan.case_count());

    let mut found: Vec<usize> = part.rows.iter().map(|r| r.case).collect();
    found.dedup();
    let case_count = part.plan.case_count();
    if let Some(c) = found
        .iter()
        .find(|&&c| c >= case_count || !shard.contains(c))
    {
        return Err(bad(format!("holds case {c}, which is not its own")));
    }
    let mut sorted = found.clone();
    sorted.sort_unstable();
    sorted.dedup();
    if sorted != expected {
        let missing: Vec<usize> = expected
            .iter()
            .filter(|c| !sorted.contains(c))
            .copied()
            .collect();
        return Err(bad(format!("misses its cases {missing:?}")));
    }
    let cases = part.plan.cases();
    let mut per_case: Vec<Vec<usize>> = vec![Vec::new(); case_count];
    for r in &part.rows {
        let c = cases[r.case];
        if r.speed_mps.to_bits() != c.speed_mps.to_bits()
            || r.spacing_m.to_bits() != c.spacing_m.to_bits()
        {
            return Err(bad(format!(
                "a row of case {} (pantograph {}) is at {} km/h and {} m, the plan's case at {} km/h and {} m",
                r.case,
                r.pantograph,
                r.speed_mps * 3.6,
                r.spacing_m,
                c.speed_mps * 3.6,
                c.spacing_m
            )));
        }
        per_case[r.case].push(r.pantograph);
    }
    // Every case holds one row of each pantograph 0 … n−1, n from the highest index found
    // (so that a repeated row shows as a repeat, not as one pantograph more).
    let n = expected
        .iter()
        .map(|&c| per_case[c].iter().max().map_or(0, |&p| p.saturating_add(1)))
        .max();
    for &c in &expected {
        let mut p = per_case[c].clone();
        p.sort_unstable();
        let n = n.unwrap_or(0);
        // (Compared without building 0..n: a tampered index may be near usize::MAX.)
        if p.len() != n || p.iter().enumerate().any(|(i, &x)| i != x) {
            return Err(bad(format!(
                "case {c} holds the rows of pantographs {p:?}, expected one each of 0 to {}",
                n.saturating_sub(1)
            )));
        }
    }
    Ok(n)
}

#[cfg(test)]
mod tests;
