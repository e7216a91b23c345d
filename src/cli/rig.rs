//! `catenary rig [CONFIG] --link SPEC`: the simulated rig(s) of an emulation config as their own
//! process, the peer of `catenary emulate --link SPEC` in another process (or on another
//! machine). Runs on CLOCK_MONOTONIC at the config's rate and stamps every measurement with it.
//!
//! Ctrl-C (or SIGTERM) is the rig operator's stop: the rig reports an emergency stop to the
//! emulator for [`ESTOP_S`], prints its report and exits with 128 + the signal. The report
//! gives the emulator's command rate as the rig saw it, and warns when it is not the rig's.

use super::emulate::{EmulateArgs, resolve};
use super::links::{parse, rig_links};
use anyhow::{Result, bail};
use catenary::emulator::rig_session::{RigSessionEnd, RigSessionOptions, run_rig_session_until};
use catenary::emulator::{Causality, setup};
use catenary_bridges::{LinkStats, PeerRate};
use catenary_realtime::{FixedRateLoop, LoopConfig, MonotonicClock, RtSetup, TimingReport};
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// How long an interrupted rig reports its emergency stop before it ends \[s\] (at least ten
/// cycles).
pub const ESTOP_S: f64 = 0.1;

/// Arguments of `catenary rig`.
#[derive(Args, Debug)]
pub struct RigArgs {
    /// Emulation config (TOML) whose rig, pantographs and rate to run; the emulator's.
    pub config: Option<PathBuf>,
    /// Link to the emulator: `iceoryx2[:PREFIX]`,
    /// `ros2[:NAMESPACE][,domain=N][,rmw=cyclonedds|fastrtps]`,
    /// `can:IFACE[,fd][,bitrate=BPS][,dbitrate=BPS]` or `socketcand:HOST:PORT[,fd]`.
    #[arg(long)]
    pub link: String,
    /// Loop rate override [Hz] (use the emulator's).
    #[arg(long)]
    pub rate_hz: Option<f64>,
    /// Causality override: `force-in` or `displacement-in` (use the emulator's).
    #[arg(long)]
    pub causality: Option<String>,
    /// How long to wait for the emulator's first command [s].
    #[arg(long, default_value_t = 30.0)]
    pub connect_timeout_s: f64,
    /// End when no command arrived for this long after commands were heard [s].
    #[arg(long, default_value_t = 1.0)]
    pub idle_stop_s: f64,
    /// Longest running time [s] (default: the run's duration plus a minute).
    #[arg(long)]
    pub duration_s: Option<f64>,
    /// SCHED_FIFO priority for the loop thread (falls back with a warning when refused).
    #[arg(long)]
    pub fifo_priority: Option<i32>,
    /// Pin the loop to this CPU.
    #[arg(long)]
    pub cpu: Option<usize>,
    /// Machine-readable JSON report on stdout.
    #[arg(long)]
    pub json: bool,
}

/// What `catenary rig` reports.
#[derive(Debug, Serialize)]
struct RigReport {
    link: String,
    rate_hz: f64,
    causality: String,
    cycles: u64,
    end: RigSessionEnd,
    stepped_cycles: Vec<u64>,
    send_failures: Vec<u64>,
    rejected_commands: Vec<u64>,
    /// Per channel: the emulator's command rate as this rig saw it \[Hz\] (`None`: too few
    /// commands to tell).
    emulator_rate_hz: Vec<Option<f64>>,
    timing: TimingReport,
    links: Vec<LinkStats>,
    rt_warnings: Vec<String>,
    /// Channels whose emulator sends at another rate than this rig loops at.
    rate_warnings: Vec<String>,
}

/// Longest wait of `--connect-timeout-s` and `--idle-stop-s` \[s\].
const MAX_WAIT_S: f64 = 3600.0;

fn positive(name: &str, v: f64) -> Result<()> {
    if !(v.is_finite() && v > 0.0 && v <= MAX_WAIT_S) {
        bail!("--{name}: expected a number of seconds above 0 and at most {MAX_WAIT_S}, found {v}");
    }
    Ok(())
}

/// Runs the command.
pub fn run(args: &RigArgs) -> Result<ExitCode> {
    let link = parse(&args.link)?;
    // A CPU this process cannot run on is bad input (a pinning refused for lack of privilege
    // stays a warning, from the set-up).
    if let Some(cpu) = args.cpu {
        catenary_realtime::check_cpu(cpu).map_err(|e| anyhow::anyhow!("--cpu {cpu}: {e}"))?;
    }
    super::checks::fifo_priority(args.fifo_priority)?;
    positive("connect-timeout-s", args.connect_timeout_s)?;
    positive("idle-stop-s", args.idle_stop_s)?;
    let e = resolve(&EmulateArgs {
        config: args.config.clone(),
        rate_hz: args.rate_hz,
        causality: args.causality.clone(),
        ..EmulateArgs::default()
    })?;
    // At the rate: the cycles must be countable (a huge time would wrap the cycle limit).
    if let Some(d) = args.duration_s {
        catenary::emulator::config::check_duration(d, e.spec.rate_hz)
            .map_err(|m| anyhow::anyhow!("--duration-s {d}: {m}"))?;
    }
    let n = e.run.pantographs.len();
    let budget_warning = super::links::check_budget(&link, n, e.spec.rate_hz)?;
    if let Some(w) = &budget_warning {
        eprintln!("warning: {w}");
    }
    let mut links = rig_links(
        &link,
        n,
        std::time::Duration::from_secs_f64(args.connect_timeout_s),
    )?;
    let rate = e.spec.rate_hz;
    let cycles_of = |s: f64| (s * rate).ceil() as u64;
    let options = RigSessionOptions {
        connect_timeout_cycles: cycles_of(args.connect_timeout_s),
        idle_stop_cycles: cycles_of(args.idle_stop_s),
        max_cycles: cycles_of(args.connect_timeout_s)
            + cycles_of(args.duration_s.unwrap_or(e.duration_s() + 60.0)),
        estop_cycles: cycles_of(ESTOP_S).max(10),
    };
    let rt_report = RtSetup {
        fifo_priority: args.fifo_priority,
        lock_memory: false,
        cpu: args.cpu,
        timer_slack_ns: Some(super::emulate::DEFAULT_TIMER_SLACK_NS),
        strict: false,
    }
    .apply()
    .map_err(|err| anyhow::anyhow!("real-time set-up: {err}"))?;
    let speed = setup::initial_speed_mps(&e).map_err(anyhow::Error::msg)?;
    let nominal_cw_height_m = e.run.line.contact_wire_height_m;
    let causality = e.spec.causality;
    let mut rt = FixedRateLoop::new(MonotonicClock, LoopConfig::with_period_ns(e.period_ns()))?;
    if !args.json {
        eprintln!(
            "rig: {n} channel(s) on {link} at {rate} Hz, waiting up to {} s for the emulator…",
            args.connect_timeout_s
        );
    }
    let stop = Arc::new(AtomicBool::new(false));
    let on_signal = super::interrupt::StopOnSignal::install_flag(
        Arc::clone(&stop),
        "the rig reports an emergency stop to the emulator, then its report is printed",
    )?;
    let outcome = run_rig_session_until(&mut rt, &mut links, options, &stop, |i, first| {
        // Force in: the first command is the static CW height the actuator starts at.
        let height = match causality {
            Causality::ForceIn if first.cw_height_m.is_finite() => first.cw_height_m,
            _ => nominal_cw_height_m,
        };
        setup::rig(&e, i, speed, height)
    })
    .map_err(anyhow::Error::msg)?;
    on_signal.loop_ended();
    for l in links.iter_mut() {
        let _ = l.close();
    }
    let report = RigReport {
        link: link.to_string(),
        rate_hz: rate,
        causality: format!("{causality:?}"),
        cycles: outcome.cycles,
        end: outcome.end,
        stepped_cycles: outcome.stepped_cycles,
        send_failures: outcome.send_failures,
        rejected_commands: outcome.rejected_commands,
        emulator_rate_hz: outcome.emulator_messages_per_s.clone(),
        timing: outcome.timing,
        links: outcome.links,
        rt_warnings: rt_report
            .warnings()
            .into_iter()
            .chain(budget_warning)
            .collect(),
        rate_warnings: rate_warnings(
            &outcome.emulator_messages_per_s,
            rate,
            ("the emulator sent", "commands"),
            "this rig",
        ),
    };
    for w in &report.rate_warnings {
        eprintln!("warning: {w}");
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_text(&report);
    }
    if let Some(signal) = super::interrupt::received() {
        return Ok(ExitCode::from((128 + signal) as u8));
    }
    if report.end == RigSessionEnd::NeverConnected {
        let silent = super::links::silent_channels(&report.links);
        bail!(
            "--link {link}: no command from the emulator within {} s on channel(s) {}",
            args.connect_timeout_s,
            silent
        );
    }
    let refused: u64 = report.rejected_commands.iter().sum();
    if refused > 0 {
        bail!(
            "{refused} command(s) refused (reported to the emulator as an actuator fault): \
             commands of the other causality (this rig: {causality:?}; is the emulator's \
             --causality the same?) or not finite"
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// A warning per channel whose peer sent `what` (`"the emulator sent … commands"`, `"the rig
/// sent … measurements"`) at another rate than `us` (`"this rig"`) loops at `rate_hz`: the
/// slower side holds the other's messages, the faster one skips them, and each steps its
/// model at another period than the other assumes.
pub(super) fn rate_warnings(
    per_s: &[Option<f64>],
    rate_hz: f64,
    what: (&str, &str),
    us: &str,
) -> Vec<String> {
    per_s
        .iter()
        .enumerate()
        .filter_map(|(i, p)| {
            let p = (*p)?;
            PeerRate::mismatch(p, rate_hz, PeerRate::DEFAULT_TOLERANCE).then(|| {
                format!(
                    "channel {i}: {} {:.0} {} per second, {us} runs at {rate_hz} Hz: start \
                     both at one rate (`--rate-hz`)",
                    what.0, p, what.1
                )
            })
        })
        .collect()
}

fn print_text(r: &RigReport) {
    println!(
        "rig on {} at {} Hz ({}): {} cycles, ended: {:?}",
        r.link, r.rate_hz, r.causality, r.cycles, r.end
    );
    for (i, l) in r.links.iter().enumerate() {
        let emulator_rate =
            r.emulator_rate_hz[i].map_or_else(|| "-".to_string(), |hz| format!("{hz:.0}"));
        println!(
            "  channel {i}: stepped {} cycles, {} commands received ({emulator_rate} per s), {} \
             measurements sent, {} refused by the link, {} commands refused by the rig, {} \
             rejected frames",
            r.stepped_cycles[i],
            l.received,
            l.sent,
            r.send_failures[i],
            r.rejected_commands[i],
            l.rejected.total()
        );
    }
    let t = &r.timing;
    println!(
        "  timing: p50/p99 deviation {}/{} µs, overruns {}",
        micros(t.deviation.p50_ns),
        micros(t.deviation.p99_ns),
        t.overruns
    );
    for w in &r.rt_warnings {
        println!("  warning: {w}");
    }
}

/// A duration in µs for the report, `-` when none was measured.
fn micros(ns: Option<u64>) -> String {
    ns.map_or_else(|| "-".to_string(), |ns| format!("{:.1}", ns as f64 / 1e3))
}
