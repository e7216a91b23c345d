//! A complete run: simulate the pantographs over the line, record the histories and compute
//! the EN 50318 statistics over the evaluation section.

use super::newmark::Newmark;
use super::simulation::{
    PantographPlacement, Simulation, SimulationCounters, SimulationError, SimulationSettings,
};
use crate::analysis::stats::{ForceStats, StatsConfig, StatsError, contact_force_stats};
use crate::fem::{Dof, Structure};
use crate::pantograph::ControlSummary;
use crate::spec::Run;
use crate::statics::prepare;

/// Histories of one pantograph.
#[derive(Debug, Clone, Default)]
pub struct PantographHistory {
    /// Contact-point position \[m\].
    pub x_m: Vec<f64>,
    /// Contact force \[N\].
    pub contact_force_n: Vec<f64>,
    /// Head displacement from its static pose \[m\].
    pub head_displacement_m: Vec<f64>,
    /// Actuator force of an active pantograph, upwards \[N\] (empty: passive).
    pub control_force_n: Vec<f64>,
    /// What its controller did over the run (`None`: passive).
    pub control: Option<ControlSummary>,
}

/// Everything recorded in a run.
#[derive(Debug, Clone)]
pub struct RunHistory {
    /// Time of each sample \[s\] (sample 0 is the static start).
    pub time_s: Vec<f64>,
    /// One history per pantograph, leading first.
    pub pantographs: Vec<PantographHistory>,
    /// Position of each support \[m\].
    pub support_x_m: Vec<f64>,
    /// Contact-wire uplift at each support (steady arm), `[support][sample]` \[m\].
    pub support_uplift_m: Vec<Vec<f64>>,
    /// Position of each dropper \[m\].
    pub dropper_x_m: Vec<f64>,
    /// Samples at which dropper forces were recorded.
    pub dropper_sample_time_s: Vec<f64>,
    /// Dropper forces `[sample][dropper]` \[N\].
    pub dropper_force_n: Vec<Vec<f64>>,
}

/// Statistics of one pantograph over the section.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PantographStats {
    /// Index (0 = leading).
    pub index: usize,
    /// Pantograph name.
    pub name: String,
    /// Distance behind the leading pantograph \[m\].
    pub behind_leading_m: f64,
    /// EN 50318 contact-force statistics.
    pub force: ForceStats,
    /// Largest contact-wire uplift at a support of the section while this pantograph passed
    /// it (within half a span) \[m\].
    pub max_support_uplift_m: f64,
    /// An active pantograph's actuator force over the section (`None`: passive).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub control: Option<ControlStats>,
}

/// An active pantograph's actuator force over the section (unfiltered) and its controller.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ControlStats {
    /// Contact force the controller held \[N\].
    pub reference_n: f64,
    /// Mean actuator force, upwards \[N\].
    pub mean_n: f64,
    /// Its standard deviation \[N\].
    pub std_n: f64,
    /// Largest magnitude \[N\].
    pub max_abs_n: f64,
    /// Steps of the whole run with the command at its limit [%].
    pub limited_pct: f64,
}

impl ControlStats {
    /// The statistics of `force_n` over `range`, with the controller's `summary`.
    pub fn of(force_n: &[f64], range: std::ops::Range<usize>, summary: ControlSummary) -> Self {
        let x = &force_n[range];
        let n = x.len().max(1) as f64;
        let mean_n = x.iter().sum::<f64>() / n;
        let var = x.iter().map(|v| (v - mean_n) * (v - mean_n)).sum::<f64>() / n;
        Self {
            reference_n: summary.reference_n,
            mean_n,
            std_n: var.sqrt(),
            max_abs_n: x.iter().fold(0.0, |m: f64, v| m.max(v.abs())),
            limited_pct: summary.limited_pct,
        }
    }
}

/// Result of a run.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// Histories.
    pub history: RunHistory,
    /// Statistics per pantograph.
    pub stats: Vec<PantographStats>,
    /// Solver counters.
    pub counters: SimulationCounters,
    /// DOFs of the catenary.
    pub dofs: usize,
    /// Section \[m\].
    pub section_m: (f64, f64),
}

/// Errors of a run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// The simulation failed.
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    /// Statistics could not be computed.
    #[error("statistics of pantograph {pantograph}: {source}")]
    Stats {
        /// Pantograph index.
        pantograph: usize,
        /// Cause.
        source: StatsError,
    },
    /// FEM preparation.
    #[error(transparent)]
    Fem(#[from] crate::fem::FemError),
}

/// Options for recording.
#[derive(Debug, Clone, Copy)]
pub struct RecordOptions {
    /// Record dropper forces every this many steps (0: never).
    pub dropper_every: usize,
}

impl Default for RecordOptions {
    fn default() -> Self {
        Self { dropper_every: 10 }
    }
}

/// The integrator settings of `run` (Newmark average acceleration, or damped with the run's
/// γ > ½).
pub fn settings(run: &Run) -> SimulationSettings {
    let newmark = if run.newmark_gamma > 0.5 {
        Newmark::damped(run.newmark_gamma, run.time_step_s)
    } else {
        Newmark::average_acceleration(run.time_step_s)
    };
    SimulationSettings {
        speed_mps: run.speed_mps,
        newmark,
        max_iterations: run.max_iterations,
    }
}

/// The pantographs of `run` at their start positions.
pub fn placements(run: &Run) -> Vec<PantographPlacement> {
    run.pantographs
        .iter()
        .zip(run.start_positions_m())
        .map(|((model, _), x)| PantographPlacement {
            model: model.clone(),
            start_x_m: x,
        })
        .collect()
}

/// Runs `run`, calling `progress(fraction)` now and then.
pub fn simulate(
    run: &Run,
    options: RecordOptions,
    progress: &mut dyn FnMut(f64),
) -> Result<RunOutcome, RunError> {
    let prepared = prepare(&run.line)?;
    simulate_on(run, &prepared.structure, options, progress)
}

/// Runs `run` on an already assembled structure (sweeps reuse it).
pub fn simulate_on(
    run: &Run,
    structure: &Structure,
    options: RecordOptions,
    progress: &mut dyn FnMut(f64),
) -> Result<RunOutcome, RunError> {
    let settings = settings(run);
    let placements = placements(run);
    let mut sim = Simulation::new(structure, &placements, settings)?;
    let steps = (run.duration_s() / run.time_step_s).ceil() as usize;
    let np = placements.len();
    let mesh = &structure.mesh;
    let support_dofs: Vec<Option<usize>> = mesh
        .support_stations
        .iter()
        .map(|&s| mesh.dof(s, Dof::ContactW))
        .collect();
    let mut history = RunHistory {
        time_s: Vec::with_capacity(steps + 1),
        pantographs: vec![PantographHistory::default(); np],
        support_x_m: mesh.support_stations.iter().map(|&s| mesh.x_m[s]).collect(),
        support_uplift_m: vec![Vec::with_capacity(steps + 1); support_dofs.len()],
        dropper_x_m: structure
            .droppers
            .iter()
            .map(|d| mesh.x_m[d.station])
            .collect(),
        dropper_sample_time_s: Vec::new(),
        dropper_force_n: Vec::new(),
    };
    let mut forces = vec![0.0; structure.droppers.len()];
    let mut record = |sim: &Simulation<'_>, h: &mut RunHistory, step: usize| {
        h.time_s.push(sim.time_s());
        for (p, ph) in h.pantographs.iter_mut().enumerate() {
            ph.x_m.push(sim.pantograph_x_m(p));
            ph.contact_force_n.push(sim.contact_force_n(p));
            ph.head_displacement_m.push(sim.head_displacement_m(p));
            if let Some(u) = sim.control_force_n(p) {
                ph.control_force_n.push(u);
            }
        }
        let u = sim.displacement();
        for (k, d) in support_dofs.iter().enumerate() {
            h.support_uplift_m[k].push(d.map_or(0.0, |i| u[i]));
        }
        if options.dropper_every > 0 && step % options.dropper_every == 0 {
            sim.dropper_forces_into(&mut forces);
            h.dropper_sample_time_s.push(sim.time_s());
            h.dropper_force_n.push(forces.clone());
        }
    };
    record(&sim, &mut history, 0);
    let report_every = (steps / 200).max(1);
    for step in 1..=steps {
        sim.step()?;
        record(&sim, &mut history, step);
        if step % report_every == 0 {
            progress(step as f64 / steps as f64);
        }
    }
    progress(1.0);
    for (p, ph) in history.pantographs.iter_mut().enumerate() {
        ph.control = sim.control_summary(p);
    }
    let stats = statistics(run, &history)?;
    Ok(RunOutcome {
        history,
        stats,
        counters: sim.counters(),
        dofs: structure.dof_count(),
        section_m: run.section_m,
    })
}

/// EN 50318 statistics of every pantograph over the run's section.
pub fn statistics(run: &Run, h: &RunHistory) -> Result<Vec<PantographStats>, RunError> {
    let fs = 1.0 / run.time_step_s;
    let (a, b) = run.section_m;
    let span = run.line.span_lengths_m[0];
    let mut out = Vec::new();
    for (p, ph) in h.pantographs.iter().enumerate() {
        let first = ph.x_m.iter().position(|&x| x >= a).unwrap_or(ph.x_m.len());
        let last = ph
            .x_m
            .iter()
            .rposition(|&x| x <= b)
            .map_or(first, |i| i + 1);
        let force = contact_force_stats(
            &ph.contact_force_n,
            fs,
            first..last,
            &StatsConfig::default(),
        )
        .map_err(|source| RunError::Stats {
            pantograph: p,
            source,
        })?;
        let mut max_uplift: f64 = 0.0;
        for (k, &xs) in h.support_x_m.iter().enumerate() {
            if xs < a - 1e-9 || xs > b + 1e-9 {
                continue;
            }
            for (i, &x) in ph.x_m.iter().enumerate() {
                if (x - xs).abs() <= 0.5 * span {
                    max_uplift = max_uplift.max(h.support_uplift_m[k][i]);
                }
            }
        }
        out.push(PantographStats {
            index: p,
            name: run.pantographs[p].0.name.clone(),
            behind_leading_m: run.pantographs[p].1,
            force,
            max_support_uplift_m: max_uplift,
            control: ph
                .control
                .map(|c| ControlStats::of(&ph.control_force_n, first..last, c)),
        });
    }
    Ok(out)
}
