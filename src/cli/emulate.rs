//! `catenary emulate [CONFIG]` (and the program with no arguments): the reduced catenary model
//! in a fixed-rate loop against the simulated rig over the loopback link, or against a remote
//! rig over `--link SPEC` (another process: `catenary rig`, a Python peer, a real rig); prints the timing
//! report next to a bare sleep loop's, and the contact-force statistics next to the offline
//! simulation's of the same pantograph and line. `--record FILE` writes every cycle to MCAP.

use super::emulate_model::model_for;
use super::emulate_report::{EmulateReport, print_report};
use super::links::{DynEmulatorLink, DynRigLink, emulator_links};
use anyhow::{Context, Result, bail};
use catenary::emulator::config::{EmulateSpec, Emulation};
use catenary::emulator::record::CYCLE_RECORD_SCHEMA;
use catenary::emulator::session::{SessionOptions, run_session_with_operator};
use catenary::emulator::{Causality, CycleRecord, setup};
use catenary_bridges::loopback::{self, FaultConfig};
use catenary_bridges::{Link, LinkSpec};
use catenary_realtime::recording::{McapWriter, record_to_mcap};
use catenary_realtime::{
    Clock, FixedRateLoop, LoopConfig, MonotonicClock, RtSetup, SimClock, bare_loop, telemetry,
};
use clap::Args;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Topic of pantograph `i`'s cycle records in a recording.
pub fn cycle_topic(i: usize) -> String {
    format!("/emulator/pantograph{i}/cycle")
}
/// Name of the metadata record carrying the resolved emulation spec (JSON).
pub const SPEC_METADATA: &str = "emulation";

/// Default of `--timer-slack-ns` [ns].
pub const DEFAULT_TIMER_SLACK_NS: u64 = 1;

/// Default of `--connect-timeout-s` [s].
pub const DEFAULT_CONNECT_TIMEOUT_S: f64 = 30.0;

/// Arguments of `catenary emulate`.
#[derive(Args, Debug, Default)]
pub struct EmulateArgs {
    /// Emulation config (TOML); default the built-in EN 50318 case against the reference rig.
    pub config: Option<PathBuf>,
    /// Link to the rig: `loopback` (the simulated rig in this process), `iceoryx2[:PREFIX]`,
    /// `ros2[:NAMESPACE][,domain=N][,rmw=cyclonedds|fastrtps]`,
    /// `can:IFACE[,fd][,bitrate=BPS][,dbitrate=BPS]` or `socketcand:HOST:PORT[,fd]` (a rig in
    /// another process).
    #[arg(long, default_value = "loopback")]
    pub link: String,
    /// Stay armed until an operator starts the run (ROS 2: `ros2 service call <ns>/start
    /// std_srvs/srv/Trigger`); `<ns>/stop` stops it at any time, with or without this flag.
    #[arg(long)]
    pub operator_start: bool,
    /// How long to wait for every remote rig's first measurement before giving up [s].
    #[arg(long, default_value_t = DEFAULT_CONNECT_TIMEOUT_S)]
    pub connect_timeout_s: f64,
    /// Loop rate override [Hz].
    #[arg(long)]
    pub rate_hz: Option<f64>,
    /// Running time override [s].
    #[arg(long)]
    pub duration_s: Option<f64>,
    /// Modal cut-off override [Hz].
    #[arg(long)]
    pub max_hz: Option<f64>,
    /// Causality override: `force-in` or `displacement-in`.
    #[arg(long)]
    pub causality: Option<String>,
    /// Switch the delay compensation off.
    #[arg(long)]
    pub no_compensation: bool,
    /// Force in: invert the actuator's second-order lag as well (`[compensation] invert_lag`;
    /// needs command limits the set-point may reach, docs/hil.md).
    #[arg(long, conflicts_with = "no_compensation")]
    pub invert_lag: bool,
    /// Run on a simulated clock as fast as possible (no real-time timing).
    #[arg(long)]
    pub sim_clock: bool,
    /// SCHED_FIFO priority for the loop thread (falls back with a warning when refused).
    #[arg(long)]
    pub fifo_priority: Option<i32>,
    /// Timer slack of the loop thread [ns] (default 1: wake at the deadline, not up to 50 µs
    /// later as Linux allows normal threads); the bare reference loop runs with it too.
    #[arg(long)]
    pub timer_slack_ns: Option<u64>,
    /// Busy-wait the last SPIN_US microseconds before each deadline instead of sleeping
    /// through them: the core stays awake and the cycle's data in its caches, for a CPU
    /// kept busy (must be shorter than the period; the bare reference loop spins the same).
    #[arg(long)]
    pub spin_us: Option<f64>,
    /// Lock memory (mlockall).
    #[arg(long)]
    pub lock_memory: bool,
    /// Pin the loop to this CPU (one this process may run on: a CPU that does not exist is
    /// refused; a pinning the system refuses falls back with a warning).
    #[arg(long)]
    pub cpu: Option<usize>,
    /// Record every cycle to this MCAP file (a new file: see `--overwrite`).
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Let `--record` replace an existing file.
    #[arg(long, requires = "record")]
    pub overwrite: bool,
    /// Skip the offline reference simulations (the modal one and the full FEM).
    #[arg(long)]
    pub no_offline: bool,
    /// Skip only the full-FEM reference (the run on the line the modal model stands for).
    #[arg(long)]
    pub no_full_reference: bool,
    /// Machine-readable JSON report on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Longest `--connect-timeout-s` \[s\].
const MAX_CONNECT_TIMEOUT_S: f64 = 3600.0;

/// Resolves the spec with the command-line overrides.
pub fn resolve(args: &EmulateArgs) -> Result<Emulation> {
    let (mut spec, file) = match &args.config {
        Some(p) => (EmulateSpec::load(p)?, p.clone()),
        None => (EmulateSpec::default(), PathBuf::from("<built-in>")),
    };
    // The overrides are checked here, so that an error names the option, not the file.
    use catenary::emulator::config::{MAX_CUT_OFF_HZ, MAX_RATE_HZ, MIN_RATE_HZ, check_duration};
    if let Some(r) = args.rate_hz {
        if !(r.is_finite() && (MIN_RATE_HZ..=MAX_RATE_HZ).contains(&r)) {
            bail!("--rate-hz {r}: expected {MIN_RATE_HZ}–{MAX_RATE_HZ} Hz");
        }
        spec.rate_hz = r;
    }
    if let Some(d) = args.duration_s {
        // A rate out of range is the file's error, named by `resolve` below.
        if spec.rate_hz.is_finite() && (MIN_RATE_HZ..=MAX_RATE_HZ).contains(&spec.rate_hz) {
            check_duration(d, spec.rate_hz)
                .map_err(|m| anyhow::anyhow!("--duration-s {d}: {m}"))?;
        }
        spec.duration_s = Some(d);
    }
    if let Some(m) = args.max_hz {
        if !(m.is_finite() && m > 0.0 && m <= MAX_CUT_OFF_HZ) {
            bail!("--max-hz {m}: expected a cut-off above 0 and at most {MAX_CUT_OFF_HZ} Hz");
        }
        spec.max_hz = m;
    }
    if let Some(c) = &args.causality {
        spec.causality = match c.as_str() {
            "force-in" => Causality::ForceIn,
            "displacement-in" => Causality::DisplacementIn,
            other => bail!("--causality: expected force-in or displacement-in, found `{other}`"),
        };
    }
    if args.no_compensation {
        spec.compensation.enabled = false;
    }
    if args.invert_lag {
        if spec.causality == Causality::DisplacementIn {
            bail!(
                "--invert-lag: needs the force-in causality (the lag is inverted in the height \
                 set-point; displacement-in sends a force)"
            );
        }
        spec.compensation.invert_lag = true;
    }
    // The running time is checked against the line once the run is loaded: from the option,
    // the error names the option.
    spec.resolve(&file).map_err(|err| match args.duration_s {
        Some(d) if err.key == "duration_s" => anyhow::anyhow!("--duration-s {d}: {}", err.message),
        _ => err.into(),
    })
}

/// The loop's spin margin from `--spin-us` \[ns\] (0 without it).
fn spin_margin_ns(spin_us: Option<f64>, period_ns: u64) -> Result<u64> {
    match spin_us {
        None => Ok(0),
        Some(us) if us.is_finite() && us >= 0.0 && (us * 1e3).round() < period_ns as f64 => {
            Ok((us * 1e3).round() as u64)
        }
        Some(us) => bail!(
            "--spin-us {us}: expected a time in [0, {}) µs, shorter than the loop period",
            period_ns as f64 / 1e3
        ),
    }
}

/// Runs the command.
pub fn run(args: &EmulateArgs) -> Result<ExitCode> {
    let link = super::links::parse(&args.link)?;
    if !(args.connect_timeout_s.is_finite()
        && args.connect_timeout_s > 0.0
        && args.connect_timeout_s <= MAX_CONNECT_TIMEOUT_S)
    {
        bail!(
            "--connect-timeout-s: expected a number of seconds above 0 and at most \
             {MAX_CONNECT_TIMEOUT_S}, found {}",
            args.connect_timeout_s
        );
    }
    // A CPU that does not exist here is bad input, refused before anything is built (a
    // pinning refused for lack of privilege stays a warning, from the set-up).
    if let Some(cpu) = args.cpu {
        catenary_realtime::check_cpu(cpu).map_err(|e| anyhow::anyhow!("--cpu {cpu}: {e}"))?;
    }
    super::checks::fifo_priority(args.fifo_priority)?;
    if args.operator_start && !super::links::has_operator_panel(&link) {
        bail!(
            "--operator-start: --link {link} has no operator control; it needs --link ros2[:NS] \
             (the services <ns>/start and <ns>/stop)"
        );
    }
    let e = resolve(args)?;
    print_warnings(args, &e);
    if let Some(path) = &args.record {
        check_record_path(path, args, &e)?;
    }
    spin_margin_ns(args.spin_us, e.period_ns())?;
    super::checks::timer_slack_ns(args.timer_slack_ns, e.period_ns())?;
    // The bus-load check before the model is built and any link is opened.
    let budget_warning =
        super::links::check_budget(&link, e.run.pantographs.len(), e.spec.rate_hz)?;
    if let Some(w) = &budget_warning {
        eprintln!("warning: {w}");
    }
    let model = model_for(&e, !args.json)?;
    let report = if args.sim_clock {
        if !link.is_in_process() {
            bail!("--sim-clock: only with --link loopback (a remote rig runs on real time)");
        }
        emulate(&e, &model, SimClock::new(), args, &link, budget_warning)?
    } else {
        emulate(&e, &model, MonotonicClock, args, &link, budget_warning)?
    };
    let mut report = report;
    if report.started_at_cycle.is_none() && !link.is_in_process() {
        report.never_started = Some(never_answered(&link, &report, args.connect_timeout_s));
    }
    print_report(&report, args.json)?;
    if let Some(err) = &report.recording_error {
        bail!("--record: the recording failed (the run above is not recorded whole): {err}");
    }
    if let Some(signal) = super::interrupt::received() {
        return Ok(ExitCode::from((128 + signal) as u8));
    }
    if report.started_at_cycle.is_none() {
        let why = never_answered(&link, &report, args.connect_timeout_s);
        // A peer the transport saw is running, but is not a rig of this link.
        if report.peer_problems.is_empty() {
            bail!("{why}; is the rig running (e.g. `catenary rig --link {link}`)?");
        }
        bail!("{why}");
    }
    Ok(if report.final_reason_ok() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// Warns (stderr) of a modal cut-off below the 20 Hz statistics band and of a speed near the
/// contact wire's wave speed: allowed, but the emulation cannot stand for EN 50318.
fn print_warnings(args: &EmulateArgs, e: &Emulation) {
    let file = args
        .config
        .clone()
        .unwrap_or_else(|| PathBuf::from("<built-in>"));
    if let Some(w) = catenary::modal::cut_off_warning(e.spec.max_hz) {
        match args.max_hz {
            Some(m) => eprintln!("warning: --max-hz {m}: {w}"),
            None => eprintln!("warning: {}: key `max_hz`: {w}", file.display()),
        }
    }
    if let Some(w) = e.speed_warning(&file) {
        eprintln!("warning: {w}");
    }
}

/// Why a run on a remote rig never started: the link, the channels that stayed silent and
/// for how long.
/// What the transport saw of a peer (e.g. a client that failed the socketcand handshake)
/// follows.
fn never_answered(link: &LinkSpec, report: &EmulateReport, connect_timeout_s: f64) -> String {
    let mut why = format!(
        "--link {link}: the rig never answered: no measurement on channel(s) {} within the \
         connect timeout of {} s (--connect-timeout-s)",
        super::links::silent_channels(&report.links),
        catenary::display::Sig(connect_timeout_s)
    );
    for p in &report.peer_problems {
        why.push_str("; ");
        why.push_str(p);
    }
    why
}

/// A recording never replaces one of the run's configs, nor, without `--overwrite`, any file
/// (an earlier recording is a measurement).
fn check_record_path(path: &Path, args: &EmulateArgs, e: &Emulation) -> Result<()> {
    let configs: Vec<&Path> = [
        args.config.as_deref(),
        e.spec.run.as_deref(),
        e.spec.rig.as_deref(),
    ]
    .into_iter()
    .flatten()
    .collect();
    super::overwrite::not_an_input("--record", path, &configs)?;
    super::overwrite::directory_exists("--record", path)?;
    if path.is_dir() {
        bail!(
            "--record {}: is a directory, expected a file name",
            path.display()
        );
    }
    if path.exists() && !args.overwrite {
        bail!(
            "--record {}: the file exists; pass --overwrite to replace it, or choose another name",
            path.display()
        );
    }
    Ok(())
}

fn emulate<C: Clock + Clone>(
    e: &Emulation,
    model: &catenary::modal::ReducedModel,
    clock: C,
    args: &EmulateArgs,
    link: &LinkSpec,
    budget_warning: Option<String>,
) -> Result<EmulateReport> {
    let mut emu = setup::emulator(e, model).map_err(anyhow::Error::msg)?;
    let n = emu.channel_count();
    // The simulated rigs run in this process only over loopback; otherwise the rig is remote.
    let (mut rigs, mut emu_ends, mut rig_ends) = if link.is_in_process() {
        let rigs = setup::rigs(e, &emu).map_err(anyhow::Error::msg)?;
        let mut emu_ends: Vec<DynEmulatorLink> = Vec::with_capacity(n);
        let mut rig_ends: Vec<DynRigLink> = Vec::with_capacity(n);
        for _ in 0..n {
            let (mut a, mut b) = loopback::pair(16, FaultConfig::NONE)?;
            a.open()?;
            b.open()?;
            emu_ends.push(Box::new(a));
            rig_ends.push(Box::new(b));
        }
        (rigs, emu_ends, rig_ends)
    } else {
        (Vec::new(), emulator_links(link, n)?, Vec::new())
    };
    let panel = super::links::operator_panel(link)?;
    if let (Some(_), LinkSpec::Ros2 { namespace, .. }) = (&panel, link) {
        let ns = namespace.trim_end_matches('/');
        eprintln!(
            "operator: `ros2 service call {ns}/start std_srvs/srv/Trigger` {}; `{ns}/stop` stops; \
             state on `{ns}/state`",
            if args.operator_start {
                "starts the run (armed until then)"
            } else {
                "is not needed (the run starts by itself)"
            }
        );
    }
    let period_ns = e.period_ns();
    let start_timeout_cycles = if link.is_in_process() {
        e.spec.arm_cycles + 10
    } else {
        e.spec.arm_cycles + (args.connect_timeout_s * e.spec.rate_hz).ceil() as u64
    };
    let max_cycles = start_timeout_cycles + (e.duration_s() * e.spec.rate_hz).ceil() as u64 + 10;
    let rt_setup = RtSetup {
        fifo_priority: args.fifo_priority,
        lock_memory: args.lock_memory,
        cpu: args.cpu,
        timer_slack_ns: Some(args.timer_slack_ns.unwrap_or(DEFAULT_TIMER_SLACK_NS)),
        strict: false,
    };
    let rt_report = rt_setup
        .apply()
        .map_err(|err| anyhow::anyhow!("real-time set-up: {err}"))?;
    let mut rt_warnings = rt_report.warnings();
    rt_warnings.extend(budget_warning);
    // The bare loop on the same clock, just before, for as many cycles as the run (not the
    // time allowed for a remote rig to answer), waiting as the loop will (the spin margin).
    let spin_margin_ns = spin_margin_ns(args.spin_us, period_ns)?;
    let loop_config = LoopConfig {
        spin_margin_ns,
        ..LoopConfig::with_period_ns(period_ns)
    };
    let bare = if args.sim_clock {
        None
    } else {
        let run_cycles = e.spec.arm_cycles + (e.duration_s() * e.spec.rate_hz).ceil() as u64 + 10;
        Some(bare_loop(&clock, &loop_config, run_cycles)?.report())
    };
    let (tx, rx) = telemetry::channel::<CycleRecord>(1 << 15)?;
    let recorder = match &args.record {
        Some(path) => {
            let mut w = McapWriter::create(path)?;
            let spec_json = serde_json::to_string(&e.spec)?;
            w.add_metadata(
                super::recorded_configs::CONFIG_FILES_METADATA,
                super::recorded_configs::config_files(e)?,
            )?;
            let mut metadata: BTreeMap<String, String> = config_digests(e).into_iter().collect();
            w.add_metadata(SPEC_METADATA, {
                metadata.extend([
                    ("spec".to_string(), spec_json),
                    ("version".to_string(), env!("CARGO_PKG_VERSION").to_string()),
                    (
                        "line_hash".to_string(),
                        catenary::modal::reduced::hash_hex(&model.line_hash),
                    ),
                    (
                        "clock".to_string(),
                        if args.sim_clock {
                            "simulated"
                        } else {
                            "monotonic"
                        }
                        .to_string(),
                    ),
                ]);
                metadata
            })?;
            let mut channels = Vec::with_capacity(n);
            for i in 0..n {
                channels.push(w.add_channel::<CycleRecord>(
                    &cycle_topic(i),
                    "catenary.emulator.CycleRecord",
                    CYCLE_RECORD_SCHEMA,
                )?);
            }
            Some(record_to_mcap(
                rx,
                w,
                Default::default(),
                move |w, r: &CycleRecord| {
                    let ch = &channels[(r.pantograph as usize).min(channels.len() - 1)];
                    w.write(ch, r.now_ns, r.now_ns, r.cycle as u32, r)
                },
            )?)
        }
        None => None,
    };
    // Per pantograph: (x, contact force) of every running cycle.
    // (Only running cycles are kept: the time allowed for a remote rig to answer is not.)
    let running_cycles = (e.duration_s() * e.spec.rate_hz).ceil() as usize + 10;
    let mut history: Vec<Vec<(f64, f64)>> =
        (0..n).map(|_| Vec::with_capacity(running_cycles)).collect();
    // Per pantograph: running cycles whose command the limiter clipped (range, rate,
    // acceleration).
    let mut clipped = vec![[0u64; 3]; n];
    let mut rt = FixedRateLoop::new(clock, loop_config)?;
    let options = SessionOptions {
        arm_cycles: e.spec.arm_cycles,
        safe_hold_cycles: (2.0 * e.spec.rate_hz) as u64,
        max_cycles,
        start_timeout_cycles,
        operator_start: args.operator_start,
    };
    let record = args.record.is_some();
    // Ctrl-C and SIGTERM stop the run through a panel: the transport's (ROS 2) or our own.
    let ros2_panel = panel.is_some();
    let panel = panel.unwrap_or_else(|| {
        catenary_bridges::OperatorPanel::new(
            catenary::emulator::State::NAMES,
            catenary::emulator::Reason::NAMES,
        )
    });
    let on_signal = super::interrupt::StopOnSignal::install(panel.clone())?;
    let outcome = run_session_with_operator(
        &mut rt,
        &mut emu,
        &mut emu_ends,
        options,
        Some(&panel),
        |now| {
            for (rig, end) in rigs.iter_mut().zip(rig_ends.iter_mut()) {
                let cmd = end.poll_latest().message();
                let mut m = rig.step(cmd.as_ref());
                // The rig stamps on the loop's clock (same process).
                m.timestamp_ns = now;
                let _ = end.send(&m);
            }
        },
        |records| {
            for r in records {
                let i = (r.pantograph as usize).min(n - 1);
                if r.state == catenary::emulator::State::Running {
                    for (b, c) in clipped[i].iter_mut().enumerate() {
                        *c += u64::from(r.clipped >> b & 1);
                    }
                }
                let h = &mut history[i];
                if r.state == catenary::emulator::State::Running && h.len() < h.capacity() {
                    // The contact force: measured and applied (force in), or the model's (displacement in).
                    let f = match e.spec.causality {
                        Causality::ForceIn => r.applied_input,
                        Causality::DisplacementIn => r.model_output,
                    };
                    h.push((r.x_m, f));
                }
                if record {
                    tx.try_send(*r);
                }
            }
        },
    );
    on_signal.loop_ended();
    // What the transports saw of a peer they could not hear (the channels of one bus repeat
    // it): asked before the links close, for the message of a run that never started.
    let mut peer_problems: Vec<String> = emu_ends.iter().filter_map(|l| l.peer_problem()).collect();
    peer_problems.dedup();
    for l in emu_ends.iter_mut() {
        let _ = l.close();
    }
    if ros2_panel {
        // The DDS thread answers the call that stopped the run and publishes the final state
        // on its own schedule; give it a moment before the node goes.
        std::thread::sleep(std::time::Duration::from_millis(200));
    }
    let dropped = tx.dropped();
    drop(tx);
    // A failed recording is reported after the run's report, which is not lost with it.
    let (recording, recording_error) = match recorder.map(|r| r.finish()) {
        Some(Ok(counts)) => (Some(counts), None),
        Some(Err(err)) => (None, Some(super::error_chain(&err))),
        None => (None, None),
    };
    let offline = if args.no_offline {
        None
    } else {
        Some(super::emulate_report::offline_stats(e, model)?)
    };
    let full = if args.no_offline || args.no_full_reference {
        None
    } else {
        Some(super::emulate_report::full_reference(e)?)
    };
    let mut report = EmulateReport::build(
        e,
        model,
        &emu,
        outcome,
        bare,
        history,
        &clipped,
        offline,
        full,
        dropped,
        recording,
        rt_warnings,
    )?;
    report.spin_us = spin_margin_ns as f64 / 1e3;
    report.recording_error = recording_error;
    report.peer_problems = peer_problems;
    Ok(report)
}

/// `(key, SHA-256)` of the run and rig files an emulation reads (`run_sha256`, `rig_sha256`;
/// none for the built-in ones): the recording keeps them, so that a replay can say which file
/// changed since.
pub fn config_digests(e: &Emulation) -> Vec<(String, String)> {
    use sha2::{Digest, Sha256};
    [("run_sha256", &e.spec.run), ("rig_sha256", &e.spec.rig)]
        .into_iter()
        .filter_map(|(key, path)| {
            let bytes = std::fs::read(path.as_ref()?).ok()?;
            let sum: [u8; 32] = Sha256::digest(&bytes).into();
            Some((key.to_string(), catenary::modal::reduced::hash_hex(&sum)))
        })
        .collect()
}

/// Loads the recording's spec (used by `catenary replay`), resolved from the config files the
/// recording keeps, or from the files on disk when `from_disk` is set or the recording keeps
/// none (made before the copies were kept).
pub fn spec_of_recording(
    reader: &catenary_realtime::recording::McapReader,
    file: &Path,
    from_disk: bool,
) -> Result<Emulation> {
    let meta = reader
        .metadata_named(SPEC_METADATA)
        .with_context(|| format!("{}: no `{SPEC_METADATA}` metadata record", file.display()))?;
    let json = meta.get("spec").with_context(|| {
        format!(
            "{}: `{SPEC_METADATA}` metadata has no `spec`",
            file.display()
        )
    })?;
    let spec: EmulateSpec = serde_json::from_str(json)
        .with_context(|| format!("{}: the recorded spec does not parse", file.display()))?;
    match reader.metadata_named(super::recorded_configs::CONFIG_FILES_METADATA) {
        Some(files) if !from_disk => Ok(super::recorded_configs::resolve_from_copies(
            &spec, files, file,
        )?),
        _ => Ok(spec.resolve(file)?),
    }
}
