//! The single-moving-force wave analysis of method.md §4: run a constant upward force along the
//! contact wire, record the uplift field and the uplift at two observation points near the
//! middle of the line (a support and the following mid-span), and extract `L_c` and `f_c` at
//! both with [`crate::method::passage`]. The interval table takes `L_c` at the support and
//! `f_c` at the mid-span, as the method reads them (method.md §4); the medians over both points
//! are reported beside them.
//!
//! # Where the force starts and stops
//! The run starts from the static equilibrium with the force applied at `start_x_m` (so there
//! is no load step), and the force then moves at `v`. Its sudden start radiates a transient,
//! whose fastest part travels at the wave speed `C`; over the distance `D` to an observation
//! point it arrives `D·(1/v − 1/C)` before the force. The default start is the first support
//! after the anchored end (one span in): the observation points are then half the line away
//! (675 m on the 29-span Beijing–Tianjin line, a lead of 2.7 s at 350 km/h, against the 0.5 s
//! of the one-span window in which the passage analysis looks for the approach maximum), and the
//! anchor's pinned end, a strong reflector, is not under the force at the start. The run stops
//! when the force reaches the last support but one (one span before the far anchor), which
//! keeps the post-passage window as long as the line allows; waves reflected at the far anchor
//! reach the observation points towards its end (see `docs/method.md`).
//!
//! # Units
//! SI: m, s, N, m/s. Uplift is the upward displacement of the contact wire from its static
//! position under gravity.

use crate::display::Sig;
use crate::dynamics::{MovingForce, Newmark, Simulation, SimulationError, SimulationSettings};
use crate::fem::Structure;
use crate::method::intervals::{IntervalError, IntervalInputs, IntervalTable};
use crate::method::passage::{
    CombinedPassage, PassageError, PassageRecord, PassageReport, PassageSettings, analyse, combine,
};
use crate::model::Line;

/// The force of the method \[N\] (method.md §4: 150 N).
pub const DEFAULT_FORCE_N: f64 = 150.0;
/// Default spacing of the recorded uplift field \[m\].
pub const DEFAULT_FIELD_DX_M: f64 = 2.0;
/// Default sampling interval of the recorded uplift field \[s\].
pub const DEFAULT_FIELD_DT_S: f64 = 0.01;
/// Active-set iteration limit (slack droppers only; a moving force has no contact to settle).
const MAX_ITERATIONS: usize = 100;

/// Errors of the wave analysis.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WaveError {
    /// A setting is out of range.
    #[error("{name} must be {expected} (got {})", Sig(*value))]
    BadSetting {
        /// Setting name with its unit suffix.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// The line is too short for a start, two observation points and an end.
    #[error("the line has {spans} span(s); the wave analysis needs at least 4")]
    LineTooShort {
        /// Number of spans.
        spans: usize,
    },
    /// The time stepping failed.
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    /// The passage analysis of an observation point failed.
    #[error("passage analysis at the {point} (x = {} m)", Sig(*x_m))]
    Passage {
        /// Which point.
        point: &'static str,
        /// Its position \[m\].
        x_m: f64,
        /// Cause.
        source: PassageError,
    },
    /// Combining the points failed.
    #[error(transparent)]
    Combine(PassageError),
    /// The interval table could not be computed.
    #[error(transparent)]
    Interval(#[from] IntervalError),
}

/// Settings of a wave run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct WaveSettings {
    /// Upward force \[N\].
    pub force_n: f64,
    /// Speed of the force [m/s].
    pub speed_mps: f64,
    /// Position of the force at t = 0 \[m\].
    pub start_x_m: f64,
    /// Position of the force at which the run stops \[m\].
    pub end_x_m: f64,
    /// Time step (average-acceleration Newmark) \[s\].
    pub time_step_s: f64,
    /// Spacing of the recorded uplift field \[m\].
    pub field_dx_m: f64,
    /// Sampling interval of the recorded uplift field \[s\] (rounded to a whole number of steps).
    pub field_dt_s: f64,
}

impl WaveSettings {
    /// The defaults of the module documentation on `line`: start one span in, stop one span
    /// before the end, field every [`DEFAULT_FIELD_DX_M`] and [`DEFAULT_FIELD_DT_S`].
    ///
    /// # Errors
    /// [`WaveError::LineTooShort`] for fewer than 4 spans.
    pub fn for_line(
        line: &Line,
        speed_mps: f64,
        force_n: f64,
        time_step_s: f64,
    ) -> Result<Self, WaveError> {
        let spans = line.span_count();
        if spans < 4 {
            return Err(WaveError::LineTooShort { spans });
        }
        let supports = line.support_positions_m();
        Ok(Self {
            force_n,
            speed_mps,
            start_x_m: supports[1],
            end_x_m: supports[spans - 1],
            time_step_s,
            field_dx_m: DEFAULT_FIELD_DX_M,
            field_dt_s: DEFAULT_FIELD_DT_S,
        })
    }

    /// Simulated duration \[s\].
    pub fn duration_s(&self) -> f64 {
        (self.end_x_m - self.start_x_m) / self.speed_mps
    }

    /// Number of time steps.
    pub fn steps(&self) -> usize {
        (self.duration_s() / self.time_step_s).floor() as usize
    }

    /// Steps between two field samples (at least 1).
    pub fn field_every(&self) -> usize {
        ((self.field_dt_s / self.time_step_s).round() as usize).max(1)
    }

    fn validate(&self, line: &Line) -> Result<(), WaveError> {
        let bad = |name, value, expected| WaveError::BadSetting {
            name,
            value,
            expected,
        };
        let length_m = line.length_m();
        if !(self.force_n.is_finite() && self.force_n > 0.0) {
            return Err(bad(
                "force_n",
                self.force_n,
                "an upward force, finite and positive (the passage is read from the uplift)",
            ));
        }
        for (name, value) in [
            ("speed_mps", self.speed_mps),
            ("time_step_s", self.time_step_s),
            ("field_dx_m", self.field_dx_m),
            ("field_dt_s", self.field_dt_s),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(bad(name, value, "finite and positive"));
            }
        }
        if self.speed_mps >= line.contact.wave_speed_mps() {
            return Err(bad(
                "speed_mps",
                self.speed_mps,
                "below the contact wire's wave speed (the method needs waves ahead of the force)",
            ));
        }
        if !(self.start_x_m >= 0.0 && self.start_x_m < self.end_x_m) {
            return Err(bad(
                "start_x_m",
                self.start_x_m,
                "at least 0 and before the end of the run",
            ));
        }
        if !(self.end_x_m.is_finite() && self.end_x_m <= length_m) {
            return Err(bad("end_x_m", self.end_x_m, "on the line"));
        }
        // The analysis reads the passage at the observation points: the force must reach the
        // first one after a pre-passage stage of at least half a span.
        let [(_, support_m), _] = observation_points(line);
        let half_span_m = 0.5 * line.span_lengths_m[line.middle_span()];
        if self.start_x_m > support_m - half_span_m {
            return Err(bad(
                "start_x_m",
                self.start_x_m,
                "at least half a span before the observation support (the pre-passage stage is read there)",
            ));
        }
        if self.time_step_s > crate::spec::run::MAX_TIME_STEP_S {
            return Err(bad(
                "time_step_s",
                self.time_step_s,
                "at most 0.01 s (the passage is read from the uplift's 0-20 Hz content)",
            ));
        }
        if self.duration_s() / self.time_step_s > crate::spec::run::MAX_STEPS as f64 {
            return Err(bad(
                "time_step_s",
                self.time_step_s,
                "a step that crosses the passage in at most 10 000 000 steps (the speed is too low or the step too short)",
            ));
        }
        Ok(())
    }
}

/// The two observation points of method.md §4: the support at the start of the middle span and
/// that span's mid-point, as `(name, x_m)`.
pub fn observation_points(line: &Line) -> [(&'static str, f64); 2] {
    let span = line.middle_span();
    let support_m = line.support_positions_m()[span];
    [
        ("support", support_m),
        ("mid-span", support_m + 0.5 * line.span_lengths_m[span]),
    ]
}

/// The uplift history of one observation point.
#[derive(Debug, Clone, PartialEq)]
pub struct ObservationRecord {
    /// `"support"` or `"mid-span"`.
    pub name: &'static str,
    /// Position \[m\].
    pub x_m: f64,
    /// Uplift at every step (sample 0 is the static start) \[m\].
    pub uplift_m: Vec<f64>,
}

/// Everything a wave run records.
#[derive(Debug, Clone, PartialEq)]
pub struct WaveRecord {
    /// The settings of the run.
    pub settings: WaveSettings,
    /// Time of every step \[s\].
    pub time_s: Vec<f64>,
    /// Support and mid-span histories.
    pub points: Vec<ObservationRecord>,
    /// Positions of the field samples \[m\].
    pub field_x_m: Vec<f64>,
    /// Times of the field samples \[s\].
    pub field_time_s: Vec<f64>,
    /// Uplift field, row-major `[time][x]` \[m\].
    pub field_uplift_m: Vec<f64>,
    /// Largest number of slack droppers at one time.
    pub max_slack_droppers: usize,
}

impl WaveRecord {
    /// Time at which the force passes `x_m` \[s\].
    pub fn pass_time_s(&self, x_m: f64) -> f64 {
        (x_m - self.settings.start_x_m) / self.settings.speed_mps
    }
}

/// Runs the moving force on `structure` (assembled from `line`), calling `progress(fraction)`
/// now and then.
///
/// # Errors
/// [`WaveError::BadSetting`] and the errors of the time stepping.
pub fn run(
    structure: &Structure,
    line: &Line,
    settings: &WaveSettings,
    progress: &mut dyn FnMut(f64),
) -> Result<WaveRecord, WaveError> {
    settings.validate(line)?;
    let sim_settings = SimulationSettings {
        speed_mps: settings.speed_mps,
        newmark: Newmark::average_acceleration(settings.time_step_s),
        max_iterations: MAX_ITERATIONS,
    };
    let force = MovingForce {
        force_n: settings.force_n,
        start_x_m: settings.start_x_m,
    };
    let mut sim = Simulation::with_forces(structure, &[], &[force], sim_settings)?;
    let steps = settings.steps();
    let every = settings.field_every();
    let field_count = (line.length_m() / settings.field_dx_m).floor() as usize + 1;
    let field_x_m: Vec<f64> = (0..field_count)
        .map(|i| i as f64 * settings.field_dx_m)
        .collect();
    let mut points: Vec<ObservationRecord> = observation_points(line)
        .iter()
        .map(|&(name, x_m)| ObservationRecord {
            name,
            x_m,
            uplift_m: Vec::with_capacity(steps + 1),
        })
        .collect();
    let mut time_s = Vec::with_capacity(steps + 1);
    let mut field_time_s = Vec::with_capacity(steps / every + 1);
    let mut field_uplift_m = Vec::with_capacity((steps / every + 1) * field_count);
    let mut max_slack_droppers = 0;
    let report_every = (steps / 200).max(1);
    for step in 0..=steps {
        if step > 0 {
            sim.step()?;
        }
        let u = sim.displacement();
        time_s.push(sim.time_s());
        for p in &mut points {
            p.uplift_m.push(structure.cw_displacement_m(u, p.x_m));
        }
        if step % every == 0 {
            field_time_s.push(sim.time_s());
            field_uplift_m.extend(field_x_m.iter().map(|&x| structure.cw_displacement_m(u, x)));
        }
        max_slack_droppers = max_slack_droppers.max(sim.slack_count());
        if step % report_every == 0 {
            progress(step as f64 / steps.max(1) as f64);
        }
    }
    progress(1.0);
    Ok(WaveRecord {
        settings: *settings,
        time_s,
        points,
        field_x_m,
        field_time_s,
        field_uplift_m,
        max_slack_droppers,
    })
}

/// The passage analysis of one observation point.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PointAnalysis {
    /// `"support"` or `"mid-span"`.
    pub name: &'static str,
    /// Position \[m\].
    pub x_m: f64,
    /// `L_c`, `f_c`, stages and the velocity history.
    pub report: PassageReport,
}

/// `L_c` and `f_c` at both points, combined, and the interval table built on them.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WaveAnalysis {
    /// Support first, then mid-span.
    pub points: Vec<PointAnalysis>,
    /// Both points side by side, with median, spread, ….
    pub combined: CombinedPassage,
    /// Inputs of the interval formulas: the line's first span and contact-wire wave speed, and
    /// the method's reading (method.md §4): `L_c` at the support, `f_c` at the mid-span.
    pub inputs: IntervalInputs,
    /// The three formulas for `k = 1..=k_max`.
    pub table: IntervalTable,
}

/// Analyses both observation points of `record` (made on `line`) and builds the interval table
/// for `k = 1..=k_max`.
///
/// # Errors
/// [`WaveError::Passage`] naming the point, and the errors of the interval table.
pub fn analyse_record(
    record: &WaveRecord,
    line: &Line,
    settings: &PassageSettings,
    k_max: u32,
) -> Result<WaveAnalysis, WaveError> {
    let span_length_m = line
        .span_lengths_m
        .first()
        .copied()
        .ok_or(WaveError::LineTooShort { spans: 0 })?;
    let mut points = Vec::with_capacity(record.points.len());
    for p in &record.points {
        let passage = PassageRecord {
            time_s: &record.time_s,
            uplift_m: &p.uplift_m,
            pass_time_s: record.pass_time_s(p.x_m),
            speed_mps: record.settings.speed_mps,
            span_length_m,
        };
        let report = analyse(&passage, settings).map_err(|source| WaveError::Passage {
            point: p.name,
            x_m: p.x_m,
            source,
        })?;
        points.push(PointAnalysis {
            name: p.name,
            x_m: p.x_m,
            report,
        });
    }
    let reports: Vec<PassageReport> = points.iter().map(|p| p.report.clone()).collect();
    let combined = combine(&reports).map_err(WaveError::Combine)?;
    // method.md §4: L_c from the support point, f_c as the study reads it, at mid-span (the
    // points are recorded support first); the combined values are reported beside them.
    let l_c_m = reports.first().map_or(combined.l_c_m.median, |r| r.l_c_m);
    let f_c_hz = reports.last().map_or(combined.f_c_hz.median, |r| r.f_c_hz);
    let inputs =
        IntervalInputs::from_line(line, record.settings.speed_mps)?.with_passage(f_c_hz, l_c_m);
    let table = IntervalTable::compute(&inputs, k_max)?;
    Ok(WaveAnalysis {
        points,
        combined,
        inputs,
        table,
    })
}
