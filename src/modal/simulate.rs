//! A complete run on the reduced modal model, recorded into the same [`RunHistory`] as the full
//! model so that [`crate::dynamics::run::statistics`] (EN 50318) applies unchanged.

use super::discretise::ModalScheme;
use super::error::ModalError;
use super::record::{BlockRecorder, RecordSink};
use super::reduced::ReducedModel;
use super::step::{ModalCounters, ModalSettings, ModalStepper};
use crate::dynamics::Newmark;
use crate::dynamics::SimulationCounters;
use crate::dynamics::run::{
    PantographHistory, RecordOptions, RunError, RunHistory, RunOutcome, statistics,
};
use crate::spec::Run;

/// Options of a modal run.
#[derive(Debug, Clone, Copy)]
pub struct ModalRunOptions {
    /// What to record.
    pub record: RecordOptions,
    /// Discretisation of the modes.
    pub scheme: ModalScheme,
    /// Dropper window behind each pantograph, in spans (default
    /// [`super::step::WINDOW_BEHIND_SPANS`]).
    pub window_behind_spans: f64,
    /// Dropper window ahead of each pantograph, in spans (default
    /// [`super::step::WINDOW_AHEAD_SPANS`]).
    pub window_ahead_spans: f64,
    /// Check every this many steps that no dropper outside the windows would be slack
    /// (0: never; default 100).
    pub outside_check_every: usize,
}

impl Default for ModalRunOptions {
    fn default() -> Self {
        Self {
            record: RecordOptions::default(),
            scheme: ModalScheme::Exact,
            window_behind_spans: super::step::WINDOW_BEHIND_SPANS,
            window_ahead_spans: super::step::WINDOW_AHEAD_SPANS,
            outside_check_every: 100,
        }
    }
}

/// Result of a modal run.
#[derive(Debug, Clone)]
pub struct ModalOutcome {
    /// Histories and statistics, as the full model's.
    pub outcome: RunOutcome,
    /// Counters of the modal stepper.
    pub modal: ModalCounters,
    /// Modes of the model.
    pub modes: usize,
    /// Largest number of droppers found slack outside the windows at a periodic check (0 when
    /// the window claim held).
    pub slack_outside_window: usize,
}

/// Errors of a modal run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModalRunError {
    /// Preparing the stepper.
    #[error(transparent)]
    Modal(#[from] ModalError),
    /// Stepping or statistics.
    #[error(transparent)]
    Run(#[from] RunError),
}

/// Runs `run` on `model`, calling `progress(fraction)` now and then. The caller makes sure the
/// model belongs to the run's line (see [`super::file::decode_checked`]).
pub fn simulate_modal(
    run: &Run,
    model: &ReducedModel,
    options: ModalRunOptions,
    progress: &mut dyn FnMut(f64),
) -> Result<ModalOutcome, ModalRunError> {
    let newmark = if run.newmark_gamma > 0.5 {
        Newmark::damped(run.newmark_gamma, run.time_step_s)
    } else {
        Newmark::average_acceleration(run.time_step_s)
    };
    let span_m = run.line.span_lengths_m[0];
    let mut settings = ModalSettings::for_run(run.speed_mps, run.time_step_s, span_m, newmark);
    settings.scheme = options.scheme;
    settings.max_iterations = run.max_iterations;
    settings.window_behind_m = options.window_behind_spans * span_m;
    settings.window_ahead_m = options.window_ahead_spans * span_m;
    let placements: Vec<_> = run
        .pantographs
        .iter()
        .zip(run.start_positions_m())
        .map(|((p, _), x)| (p.clone(), x))
        .collect();
    let mut sim = ModalStepper::new(model, &placements, &[], settings)?;
    let steps = (run.duration_s() / run.time_step_s).ceil() as usize;
    let np = placements.len();
    let mut history = RunHistory {
        time_s: Vec::with_capacity(steps + 1),
        pantographs: vec![PantographHistory::default(); np],
        support_x_m: model
            .support_stations
            .iter()
            .map(|&s| model.station_x_m[s])
            .collect(),
        support_uplift_m: vec![Vec::with_capacity(steps + 1); model.support_stations.len()],
        dropper_x_m: (0..model.droppers.len())
            .map(|d| model.dropper_x_m(d))
            .collect(),
        dropper_sample_time_s: Vec::new(),
        dropper_force_n: Vec::new(),
    };
    let mut recorder = BlockRecorder::new(model);
    let mut record = |sim: &ModalStepper<'_>, h: &mut RunHistory, step: usize| {
        h.time_s.push(sim.time_s());
        for (p, ph) in h.pantographs.iter_mut().enumerate() {
            ph.x_m.push(sim.pantograph_x_m(p));
            ph.contact_force_n.push(sim.contact_force_n(p));
            ph.head_displacement_m.push(sim.head_displacement_m(p));
            if let Some(u) = sim.control_force_n(p) {
                ph.control_force_n.push(u);
            }
        }
        recorder.support_snapshot(sim, h);
        if options.record.dropper_every > 0 && step % options.record.dropper_every == 0 {
            h.dropper_sample_time_s.push(sim.time_s());
            recorder.dropper_snapshot(sim, h);
        }
    };
    record(&sim, &mut history, 0);
    let report_every = (steps / 200).max(1);
    let mut outside = 0;
    for step in 1..=steps {
        sim.step().map_err(RunError::from)?;
        record(&sim, &mut history, step);
        if options.outside_check_every > 0 && step % options.outside_check_every == 0 {
            outside = outside.max(sim.slack_outside_window());
        }
        if step % report_every == 0 {
            progress(step as f64 / steps as f64);
        }
    }
    recorder.finish(model, &mut history);
    for (p, ph) in history.pantographs.iter_mut().enumerate() {
        ph.control = sim.control_summary(p);
    }
    progress(1.0);
    let stats = statistics(run, &history)?;
    let mc = sim.counters();
    Ok(ModalOutcome {
        outcome: RunOutcome {
            history,
            stats,
            counters: SimulationCounters {
                steps: mc.steps,
                iterations: mc.iterations,
                max_iterations_in_step: mc.max_iterations_in_step,
                solves: 0,
                contact_loss_steps: mc.contact_loss_steps,
                max_slack_droppers: mc.max_slack_droppers,
            },
            dofs: model.mode_count(),
            section_m: run.section_m,
        },
        modal: mc,
        modes: model.mode_count(),
        slack_outside_window: outside,
    })
}

/// The run's history receives the recorder's blocks.
impl RecordSink for RunHistory {
    fn support_uplift(&mut self, uplift_m: &[f64]) {
        for (h, &u) in self.support_uplift_m.iter_mut().zip(uplift_m) {
            h.push(u);
        }
    }

    fn dropper_forces(&mut self, forces_n: &[f64]) {
        self.dropper_force_n.push(forces_n.to_vec());
    }
}
