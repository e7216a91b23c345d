//! [`run_rig_session`]: simulated rigs as a peer of their own (the `catenary rig` process): a
//! fixed-rate loop on the rig's own clock that takes each link's newest command, steps the rig
//! and answers with a measurement stamped with that clock.
//!
//! A channel stays silent until its first command arrives (nothing is sent to an emulator that
//! is not there yet); its rig is built then, at the commanded state, by `make_rig` (for force
//! in, the first command holds the static CW height). The session ends when every channel has
//! heard commands and then none for `idle_stop_cycles` (the emulator stopped), when a channel
//! has heard nothing within `connect_timeout_cycles`, or at `max_cycles`.
//!
//! [`run_rig_session_until`] also ends when its stop flag is set (the rig's operator: Ctrl-C
//! on `catenary rig`). The rig then reports an emergency stop: for `estop_cycles` more cycles
//! every channel holds its actuator's last set-point and sends measurements flagged
//! [`StatusFlags::ESTOP`], so that the emulator leaves running at once (fault, `rig_fault`)
//! instead of finding its rig silent some cycles later.
//!
//! The session also estimates the emulator's command rate against its own ([`PeerRate`]), to
//! tell a rig started at another rate than the emulator's.
//!
//! Nothing here allocates per cycle once every rig is built.

use super::session::RATE_MIN_SPAN_NS;
use crate::rig::SimulatedRig;
use catenary_bridges::{LinkStats, PeerRate, RigCommand, RigLink, StatusFlags};
use catenary_realtime::{Clock, FixedRateLoop, TimingReport};
use std::sync::atomic::{AtomicBool, Ordering};

/// Cycle counts that end a rig session.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RigSessionOptions {
    /// Cycles to wait for every channel's first command.
    pub connect_timeout_cycles: u64,
    /// Cycles without any command, after commands were heard, that end the session.
    pub idle_stop_cycles: u64,
    /// Hard cycle limit.
    pub max_cycles: u64,
    /// Cycles of emergency-stop measurements sent after the stop flag was set.
    pub estop_cycles: u64,
}

/// Why a rig session ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RigSessionEnd {
    /// The commands stopped after having been heard (the emulator stopped).
    EmulatorStopped,
    /// Some channel heard no command within the connect timeout.
    NeverConnected,
    /// The cycle limit.
    CycleLimit,
    /// The stop flag (the rig's operator): an emergency stop was reported to the emulator.
    Interrupted,
}

/// What a rig session did.
#[derive(Debug, Clone, PartialEq)]
pub struct RigSessionOutcome {
    /// Cycles executed.
    pub cycles: u64,
    /// Why it ended.
    pub end: RigSessionEnd,
    /// Per channel: cycles the rig was stepped.
    pub stepped_cycles: Vec<u64>,
    /// Per channel: measurements refused by the link (back-pressure or closed).
    pub send_failures: Vec<u64>,
    /// Per channel: commands the rig refused (wrong mode or non-finite set-point).
    pub rejected_commands: Vec<u64>,
    /// Timing of the loop.
    pub timing: TimingReport,
    /// Each link's counters at the end.
    pub links: Vec<LinkStats>,
    /// Per channel: the emulator's commands per second on our clock, from their sequence
    /// numbers ([`PeerRate`]), once they span [`RATE_MIN_SPAN_NS`].
    pub emulator_messages_per_s: Vec<Option<f64>>,
}

/// Runs one simulated rig per link in `rt` until the session ends. `make_rig(i, first)`
/// builds channel `i`'s rig from its first command.
///
/// # Errors
/// `make_rig`'s error, with the channel.
///
/// # Real-time
/// Allocates before the first cycle and when a rig is built (once per channel).
pub fn run_rig_session<C: Clock, L: RigLink>(
    rt: &mut FixedRateLoop<C>,
    links: &mut [L],
    options: RigSessionOptions,
    make_rig: impl FnMut(usize, &RigCommand) -> Result<SimulatedRig, String>,
) -> Result<RigSessionOutcome, String> {
    run_rig_session_until(rt, links, options, &AtomicBool::new(false), make_rig)
}

/// As [`run_rig_session`], and ends with an emergency stop when `stop` is set (see the module
/// documentation).
///
/// # Errors
/// `make_rig`'s error, with the channel.
///
/// # Real-time
/// As [`run_rig_session`]; the flag costs one atomic load per cycle.
pub fn run_rig_session_until<C: Clock, L: RigLink>(
    rt: &mut FixedRateLoop<C>,
    links: &mut [L],
    options: RigSessionOptions,
    stop: &AtomicBool,
    mut make_rig: impl FnMut(usize, &RigCommand) -> Result<SimulatedRig, String>,
) -> Result<RigSessionOutcome, String> {
    let n = links.len();
    let mut rigs: Vec<Option<SimulatedRig>> = (0..n).map(|_| None).collect();
    let mut last_heard = vec![0u64; n];
    let mut stepped = vec![0u64; n];
    let mut send_failures = vec![0u64; n];
    let mut emulator_rates = vec![PeerRate::new(); n];
    let mut cycles = 0u64;
    // The cycle the stop flag was seen in.
    let mut stopping_since: Option<u64> = None;
    let end = loop {
        let info = rt.next_cycle();
        let now_ns = rt.clock().now_ns().max(info.deadline_ns);
        if stopping_since.is_none() && stop.load(Ordering::Acquire) {
            stopping_since = Some(cycles);
        }
        for i in 0..n {
            let command = links[i].poll_latest().message();
            if let Some(c) = &command {
                last_heard[i] = cycles;
                emulator_rates[i].observe(now_ns, c.seq);
                if rigs[i].is_none() && stopping_since.is_none() {
                    rigs[i] = Some(make_rig(i, c).map_err(|e| format!("channel {i}: {e}"))?);
                }
            }
            if let Some(rig) = rigs[i].as_mut() {
                // Stopping: the actuator holds its last set-point, whatever is commanded.
                let mut m = rig.step(command.as_ref().filter(|_| stopping_since.is_none()));
                m.timestamp_ns = now_ns;
                if stopping_since.is_some() {
                    m.status |= StatusFlags::ESTOP;
                }
                if links[i].send(&m).is_err() {
                    send_failures[i] += 1;
                }
                stepped[i] += 1;
            }
        }
        cycles += 1;
        rt.end_cycle();
        if let Some(since) = stopping_since
            && cycles - since >= options.estop_cycles
        {
            break RigSessionEnd::Interrupted;
        }
        let all_connected = rigs.iter().all(Option::is_some);
        if all_connected
            && last_heard
                .iter()
                .all(|&h| cycles - h > options.idle_stop_cycles)
        {
            break RigSessionEnd::EmulatorStopped;
        }
        if !all_connected && cycles >= options.connect_timeout_cycles {
            break RigSessionEnd::NeverConnected;
        }
        if cycles >= options.max_cycles {
            break RigSessionEnd::CycleLimit;
        }
    };
    // However the loop ended once the stop was seen, it was the operator's stop.
    let end = if stopping_since.is_some() {
        RigSessionEnd::Interrupted
    } else {
        end
    };
    Ok(RigSessionOutcome {
        cycles,
        end,
        stepped_cycles: stepped,
        send_failures,
        rejected_commands: rigs
            .iter()
            .map(|r| r.as_ref().map_or(0, SimulatedRig::rejected_commands))
            .collect(),
        timing: rt.stats().report(),
        links: links.iter().map(|l| l.stats()).collect(),
        emulator_messages_per_s: emulator_rates
            .iter()
            .map(|r| r.per_second(RATE_MIN_SPAN_NS))
            .collect(),
    })
}
