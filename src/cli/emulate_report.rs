//! The report of `catenary emulate`: timing against the bare sleep loop, contact-force
//! statistics against the offline simulation of the same pantograph and line.

use anyhow::Result;
use catenary::analysis::raw::{RawForceStats, raw_force_stats};
use catenary::analysis::stats::{ForceStats, StatsConfig, contact_force_stats};
use catenary::dynamics::run::{RecordOptions, RunHistory, simulate};
use catenary::emulator::config::Emulation;
use catenary::emulator::session::SessionOutcome;
use catenary::emulator::{Emulator, Reason, State};
use catenary::modal::ReducedModel;
use catenary::modal::simulate::{ModalRunOptions, simulate_modal};
use catenary::modal::step::ModalCounters;
use catenary_bridges::LinkStats;
use catenary_realtime::TimingReport;
use catenary_realtime::recording::RecordingCounts;
use serde::Serialize;

/// Offline reference: the histories of the run with the simulated pantographs on the same model.
pub struct Offline {
    /// Per pantograph: (x, force).
    pub histories: Vec<Vec<(f64, f64)>>,
}

/// Runs the offline modal simulation of `e`'s run (same model, same time step).
pub fn offline_stats(e: &Emulation, model: &ReducedModel) -> Result<Offline> {
    let out = simulate_modal(&e.run, model, ModalRunOptions::default(), &mut |_| {})?;
    Ok(Offline::of(&out.outcome.history))
}

/// Runs `e`'s run on the full nonlinear FEM (same pantographs, same time step): the line the
/// reduced model stands for.
pub fn full_reference(e: &Emulation) -> Result<Offline> {
    let out = simulate(&e.run, RecordOptions { dropper_every: 0 }, &mut |_| {})?;
    Ok(Offline::of(&out.history))
}

impl Offline {
    fn of(h: &RunHistory) -> Self {
        Offline {
            histories: h
                .pantographs
                .iter()
                .map(|p| {
                    p.x_m
                        .iter()
                        .copied()
                        .zip(p.contact_force_n.iter().copied())
                        .collect()
                })
                .collect(),
        }
    }
}

/// The samples of `h` inside `section`, as a range.
fn section_range(h: &[(f64, f64)], section: (f64, f64)) -> Option<std::ops::Range<usize>> {
    let first = h.iter().position(|p| p.0 >= section.0)?;
    let last = h.iter().rposition(|p| p.0 <= section.1)? + 1;
    (first < last).then_some(first..last)
}

/// EN 50318 and raw statistics over the part of `section` that `h` covers.
fn stats_over(
    h: &[(f64, f64)],
    fs: f64,
    section: (f64, f64),
) -> (Option<ForceStats>, Option<RawForceStats>) {
    let Some(range) = section_range(h, section) else {
        return (None, None);
    };
    let f: Vec<f64> = h.iter().map(|p| p.1).collect();
    let cfg = StatsConfig::default();
    (
        contact_force_stats(&f, fs, range.clone(), &cfg).ok(),
        raw_force_stats(&f, fs, range, &cfg).ok(),
    )
}

/// One pantograph's contact force in the emulation and offline, over the report's section.
#[derive(Debug, Serialize)]
pub struct PantographForces {
    /// Section of these statistics: the run's, as far as this pantograph's history covers it
    /// \[m\].
    pub section_m: (f64, f64),
    /// EN 50318 statistics (0–20 Hz) of the emulation: the measured force applied to the
    /// model (force in) or the model's force (displacement in).
    pub hil: Option<ForceStats>,
    /// The same of the offline simulation.
    pub offline: Option<ForceStats>,
    /// σ difference HIL vs offline [%].
    pub std_difference_percent: Option<f64>,
    /// The unfiltered force of the emulation: what the 0–20 Hz statistics leave out.
    pub hil_raw: Option<RawForceStats>,
    /// The same of the offline simulation.
    pub offline_raw: Option<RawForceStats>,
    /// EN 50318 statistics of the same run on the full FEM (the line the model stands for).
    pub full: Option<ForceStats>,
    /// σ difference HIL vs the full FEM [%].
    pub std_difference_full_percent: Option<f64>,
    /// The unfiltered force of the full FEM run.
    pub full_raw: Option<RawForceStats>,
    /// Running cycles whose command the limiter clipped.
    pub command_clipped: ClippedCycles,
    /// Interface energy (rig − model) at the end \[J\]; negative: energy the interface
    /// created.
    pub interface_energy_j: f64,
    /// The largest power the interface created over the supervisor's window \[W\] (`None`:
    /// the run was shorter than the window).
    pub largest_created_power_w: Option<f64>,
}

/// Running cycles in which the command limiter clipped a command, by limit (a cycle can count
/// under several).
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct ClippedCycles {
    /// The position (or force) range.
    pub range: u64,
    /// The velocity (or force rate).
    pub rate: u64,
    /// The acceleration.
    pub acceleration: u64,
}

/// What `catenary emulate` reports.
#[derive(Debug, Serialize)]
pub struct EmulateReport {
    /// Run name.
    pub run: String,
    /// Loop rate \[Hz\].
    pub rate_hz: f64,
    /// Modes of the model.
    pub modes: usize,
    /// Causality.
    pub causality: String,
    /// Delay compensation on.
    pub compensation: bool,
    /// The compensation inverts the actuator's lag too (force in).
    pub invert_lag: bool,
    /// Cycles executed.
    pub cycles: u64,
    /// Cycles running.
    pub running_cycles: u64,
    /// Final state and reason.
    pub final_state: State,
    /// Reason.
    pub final_reason: Reason,
    /// When and how the emulator left running.
    pub left_running: Option<(u64, State, Reason)>,
    /// Busy-wait before each deadline (`--spin-us`; 0: the loop sleeps to the deadline) \[µs\].
    pub spin_us: f64,
    /// Loop timing.
    pub timing: TimingReport,
    /// Bare sleep loop timing on the same clock, same rate and cycle count.
    pub bare: Option<TimingReport>,
    /// p99 deviation of our loop / p99 of the bare loop.
    pub p99_ratio: Option<f64>,
    /// Deadline misses (overruns) as a percentage of cycles.
    pub misses_percent: f64,
    /// Section of the leading pantograph's statistics (the run's, as far as covered) \[m\].
    pub section_m: (f64, f64),
    /// Whether the run was also simulated on the full FEM (the `full` columns).
    pub full_reference: bool,
    /// Contact force per pantograph (leading first), emulation against offline.
    pub pantographs: Vec<PantographForces>,
    /// Interface energy (rig − model) of the first pantograph at the end, and the largest
    /// magnitude \[J\] (each pantograph's in `pantographs`).
    pub interface_energy_j: (f64, f64),
    /// The supervisor's created-power limit \[W\] (0: off) and its window as realised \[s\].
    pub created_power_limit_w: f64,
    /// See `created_power_limit_w`.
    pub created_power_window_s: f64,
    /// Link counters.
    pub links: Vec<LinkStats>,
    /// Per channel: the rig's measurement rate as this loop saw it, from their sequence
    /// numbers \[Hz\] (`None`: too few to tell).
    pub rig_rate_hz: Vec<Option<f64>>,
    /// Channels whose rig runs at another rate than this loop (`catenary rig --rate-hz`).
    pub rate_warnings: Vec<String>,
    /// The cycle at which running was requested (every rig had answered); `None` when a rig
    /// never answered.
    pub started_at_cycle: Option<u64>,
    /// Why the run never started, when a remote rig never answered within the connect
    /// timeout (the link, its silent channels and the timeout); the final reason is then
    /// `no_rig`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub never_started: Option<String>,
    /// What the transports saw of a peer they could not hear, one entry per bus (e.g. clients
    /// that connected but failed the socketcand handshake); empty when they saw nothing.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub peer_problems: Vec<String>,
    /// Telemetry samples dropped (recording).
    pub telemetry_dropped: u64,
    /// Recording counts.
    pub recording: Option<RecordingCounts>,
    /// Why the recording failed, with its first cause (a full disk, a file-size limit).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recording_error: Option<String>,
    /// Real-time set-up warnings.
    pub rt_warnings: Vec<String>,
    /// The reduced model's counters over the run (steps, active-set iterations, slack
    /// droppers, dropper checks by what decided them): what the cycle's compute time follows.
    pub model_counters: ModalCounters,
}

impl EmulateReport {
    /// Assembles the report.
    #[allow(clippy::too_many_arguments)]
    pub fn build(
        e: &Emulation,
        model: &ReducedModel,
        emu: &Emulator<'_>,
        outcome: SessionOutcome,
        bare: Option<TimingReport>,
        histories: Vec<Vec<(f64, f64)>>,
        clipped: &[[u64; 3]],
        offline: Option<Offline>,
        full: Option<Offline>,
        telemetry_dropped: u64,
        recording: Option<RecordingCounts>,
        rt_warnings: Vec<String>,
    ) -> Result<Self> {
        let fs = e.spec.rate_hz;
        // Each pantograph over the part of the run's section its emulated history covers (the
        // trailing one is behind the leading one); the offline run over the same stretch.
        let covered = |h: &[(f64, f64)]| {
            (
                e.run.section_m.0.max(h.first().map_or(0.0, |p| p.0)),
                e.run.section_m.1.min(h.last().map_or(0.0, |p| p.0)),
            )
        };
        let section = covered(histories.first().map_or(&[][..], Vec::as_slice));
        let pantographs = histories
            .iter()
            .enumerate()
            .map(|(i, h)| {
                let section = covered(h);
                let (hil, hil_raw) = stats_over(h, fs, section);
                let (off, offline_raw) = offline
                    .as_ref()
                    .and_then(|o| o.histories.get(i))
                    .map_or((None, None), |o| stats_over(o, fs, section));
                let (full_stats, full_raw) = full
                    .as_ref()
                    .and_then(|o| o.histories.get(i))
                    .map_or((None, None), |o| stats_over(o, fs, section));
                let diff = |o: Option<ForceStats>| match (hil, o) {
                    (Some(h), Some(o)) => Some(100.0 * (h.std_n - o.std_n) / o.std_n),
                    _ => None,
                };
                let std_difference_percent = diff(off);
                let std_difference_full_percent = diff(full_stats);
                PantographForces {
                    section_m: section,
                    hil,
                    offline: off,
                    std_difference_percent,
                    hil_raw,
                    offline_raw,
                    full: full_stats,
                    std_difference_full_percent,
                    full_raw,
                    command_clipped: clipped.get(i).map_or_else(ClippedCycles::default, |c| {
                        ClippedCycles {
                            range: c[0],
                            rate: c[1],
                            acceleration: c[2],
                        }
                    }),
                    interface_energy_j: if i < emu.channel_count() {
                        emu.energy(i).difference_j()
                    } else {
                        0.0
                    },
                    largest_created_power_w: if i < emu.channel_count() {
                        emu.created_power(i).largest_w()
                    } else {
                        None
                    },
                }
            })
            .collect();
        let p99 = |r: &TimingReport| r.deviation.p99_ns;
        let p99_ratio = bare
            .as_ref()
            .and_then(|b| match (p99(&outcome.timing), p99(b)) {
                (Some(a), Some(b)) if b > 0 => Some(a as f64 / b as f64),
                _ => None,
            });
        let en = emu.energy(0);
        Ok(Self {
            run: e.run.name.clone(),
            rate_hz: e.spec.rate_hz,
            modes: model.mode_count(),
            causality: format!("{:?}", e.spec.causality),
            compensation: e.spec.compensation.enabled,
            invert_lag: e.spec.compensation.enabled && e.spec.compensation.invert_lag,
            spin_us: 0.0,
            cycles: outcome.cycles,
            running_cycles: emu.run_cycles(),
            final_state: outcome.state,
            final_reason: outcome.reason,
            left_running: outcome.left_running,
            misses_percent: 100.0 * outcome.timing.overruns as f64 / outcome.cycles.max(1) as f64,
            timing: outcome.timing,
            bare,
            p99_ratio,
            section_m: section,
            full_reference: full.is_some(),
            pantographs,
            interface_energy_j: (en.difference_j(), en.max_abs_difference_j),
            created_power_limit_w: e.spec.supervisor.max_created_power_w,
            created_power_window_s: emu.created_power(0).window_s(),
            started_at_cycle: outcome.started_at,
            rig_rate_hz: outcome.rig_messages_per_s.clone(),
            rate_warnings: super::rig::rate_warnings(
                &outcome.rig_messages_per_s,
                fs,
                ("the rig sent", "measurements"),
                "this emulator",
            ),
            never_started: None,
            peer_problems: Vec::new(),
            links: outcome.links,
            telemetry_dropped,
            recording,
            recording_error: None,
            rt_warnings,
            model_counters: emu.stepper().counters(),
        })
    }

    /// The run ended as planned (end of run), not in the safe or fault state.
    pub fn final_reason_ok(&self) -> bool {
        // An operator's stop is a normal end, unless the safe or fault state came first.
        let first_exit_clean = self
            .left_running
            .is_none_or(|(_, state, _)| state == State::Stopped);
        self.final_state == State::Stopped
            && matches!(self.final_reason, Reason::EndOfRun | Reason::Operator)
            && first_exit_clean
    }
}

/// Share of running cycles with a clipped command above which the report warns [%].
const CLIPPED_WARNING_PERCENT: f64 = 1.0;

/// One statistic: HIL, offline and its difference, and the full FEM and its difference when
/// the full reference ran.
fn row(name: &str, a: Option<f64>, b: Option<f64>, full: Option<Option<f64>>) -> String {
    let f = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v:9.2}"));
    let d = |b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) if b != 0.0 => format!("{:+8.2} %", 100.0 * (a - b) / b),
        _ => format!("{:>10}", ""),
    };
    let mut line = format!("  {name:<14} {:>9} {:>9} {}", f(a), f(b), d(b));
    if let Some(c) = full {
        line.push_str(&format!(" {:>9} {}", f(c), d(c)));
    }
    line.trim_end().to_string()
}

/// Prints the report (table or JSON).
pub fn print_report(r: &EmulateReport, json: bool) -> Result<()> {
    if let Some((_, _, Reason::ActiveInterface)) = r.left_running {
        eprintln!(
            "the rig interface created more than {:.0} W over {:.2} s: the coupling is active, \
             the rig's delay or lag more than it takes (docs/hil.md, \"How much delay the \
             coupling takes\"); check the compensation's actuator model against the rig, or \
             set [supervisor] max_created_power_w",
            r.created_power_limit_w, r.created_power_window_s
        );
    }
    for w in &r.rate_warnings {
        eprintln!("warning: {w}");
    }
    if json {
        println!("{}", serde_json::to_string_pretty(r)?);
        return Ok(());
    }
    for w in &r.rt_warnings {
        eprintln!("warning: {w}");
    }
    println!(
        "{}: {} modes, {:.0} Hz, {}, compensation {}",
        r.run,
        r.modes,
        r.rate_hz,
        r.causality,
        match (r.compensation, r.invert_lag) {
            (true, true) => "on, lag inverted",
            (true, false) => "on",
            _ => "off",
        }
    );
    if let Some(why) = &r.never_started {
        // The final state (stopped, no rig) says less than why no rig answered.
        println!(
            "{} cycles ({} running); the run never started: {why}",
            r.cycles, r.running_cycles
        );
    } else {
        println!(
            "{} cycles ({} running); final state {:?} ({:?})",
            r.cycles, r.running_cycles, r.final_state, r.final_reason
        );
        if let Some((c, s, why)) = r.left_running {
            println!("left running at cycle {c}: {s:?} ({why:?})");
        }
    }
    if r.spin_us > 0.0 {
        println!(
            "\nemulator loop (spinning the last {} µs of each period):\n{}",
            r.spin_us, r.timing
        );
    } else {
        println!("\nemulator loop:\n{}", r.timing);
    }
    if let Some(b) = &r.bare {
        println!(
            "bare sleep loop (same clock, rate, spin margin and cycle count, just before):\n{b}"
        );
    }
    if let Some(x) = r.p99_ratio {
        println!("p99 deviation ratio (ours / bare): {x:.2}");
    }
    println!("deadline misses: {:.3} % of cycles", r.misses_percent);
    let mc = &r.model_counters;
    let per_step = |n: usize| n as f64 / mc.steps.max(1) as f64;
    println!(
        "model: {} steps, {:.2} active-set iterations per step (at most {}), at most {} slack \
         droppers, dropper checks per step by drift / single / exact {:.1} / {:.1} / {:.3}",
        mc.steps,
        per_step(mc.iterations),
        mc.max_iterations_in_step,
        mc.max_slack_droppers,
        per_step(mc.drift_checks),
        per_step(mc.single_checks),
        per_step(mc.exact_checks)
    );
    let g = |s: &Option<ForceStats>, f: fn(&ForceStats) -> f64| s.as_ref().map(f);
    let raw = |s: &Option<RawForceStats>, f: fn(&RawForceStats) -> f64| s.as_ref().map(f);
    // Without a start there is no contact force to compare.
    let pantographs = if r.never_started.is_some() {
        &[][..]
    } else {
        &r.pantographs[..]
    };
    for (i, p) in pantographs.iter().enumerate() {
        let with_full = r.full_reference;
        if p.section_m.1 > p.section_m.0 {
            println!(
                "\npantograph {i}: contact force, section {:.0}–{:.0} m     HIL   offline{}",
                p.section_m.0,
                p.section_m.1,
                if with_full {
                    "              full FEM"
                } else {
                    ""
                }
            );
        } else {
            // The run ended (or faulted) before this pantograph reached the section.
            println!(
                "\npantograph {i}: contact force: the run's section, from {:.0} m, was not reached (this pantograph's emulation ended at {:.0} m)",
                p.section_m.0, p.section_m.1
            );
        }
        for (name, f) in [
            (
                "F_m [N]",
                (|s: &ForceStats| s.mean_n) as fn(&ForceStats) -> f64,
            ),
            ("σ [N]", |s| s.std_n),
            ("σ 0–5 Hz [N]", |s| s.std_0_5hz_n),
            ("σ 5–20 Hz [N]", |s| s.std_5_20hz_n),
            ("F_max [N]", |s| s.max_n),
            ("F_min [N]", |s| s.min_n),
            ("loss [%]", |s| s.contact_loss_percent),
        ] {
            let c = with_full.then(|| g(&p.full, f));
            println!("{}", row(name, g(&p.hil, f), g(&p.offline, f), c));
        }
        println!("  unfiltered:");
        for (name, f) in [
            (
                "σ [N]",
                (|s: &RawForceStats| s.std_n) as fn(&RawForceStats) -> f64,
            ),
            ("σ > 20 Hz [N]", |s| s.std_above_lowpass_n),
            ("max [N]", |s| s.max_n),
            ("min [N]", |s| s.min_n),
        ] {
            let c = with_full.then(|| raw(&p.full_raw, f));
            println!(
                "{}",
                row(name, raw(&p.hil_raw, f), raw(&p.offline_raw, f), c)
            );
        }
        let c = p.command_clipped;
        let pct = |k: u64| 100.0 * k as f64 / r.running_cycles.max(1) as f64;
        println!(
            "  commands clipped: range {:.1} %, rate {:.1} %, acceleration {:.1} % of running cycles",
            pct(c.range),
            pct(c.rate),
            pct(c.acceleration)
        );
        let largest = p
            .largest_created_power_w
            .map_or("—".to_string(), |w| format!("{w:.1} W"));
        let limit = if r.created_power_limit_w > 0.0 {
            format!("safe state above {:.0} W", r.created_power_limit_w)
        } else {
            "no limit".to_string()
        };
        println!(
            "  interface: energy (rig − model) {:+.2} J at the end (negative: created); created \
             power over {:.2} s: largest {largest} ({limit})",
            p.interface_energy_j, r.created_power_window_s
        );
        for (limit, k) in [
            ("range", c.range),
            ("rate", c.rate),
            ("acceleration", c.acceleration),
        ] {
            if pct(k) > CLIPPED_WARNING_PERCENT {
                eprintln!(
                    "warning: pantograph {i}: the command's {limit} limit clipped {:.1} % of the \
                     running cycles: in those the rig was not sent the catenary's motion \
                     (docs/hil.md, \"The command's acceleration limit\")",
                    pct(k)
                );
            }
        }
    }
    if let Some(c) = &r.recording {
        println!(
            "recording: {} cycle records written, {} received, {} dropped (queue full), {} failed to write",
            c.written, c.received, c.dropped, c.failed
        );
    }
    Ok(())
}
