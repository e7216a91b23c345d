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
//! Nothing here allocates per cycle once every rig is built.

use crate::rig::SimulatedRig;
use catenary_bridges::{LinkStats, RigCommand, RigLink};
use catenary_realtime::{Clock, FixedRateLoop, TimingReport};

/// Cycle counts that end a rig session.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RigSessionOptions {
    /// Cycles to wait for every channel's first command.
    pub connect_timeout_cycles: u64,
    /// Cycles without any command, after commands were heard, that end the session.
    pub idle_stop_cycles: u64,
    /// Hard cycle limit.
    pub max_cycles: u64,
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
    mut make_rig: impl FnMut(usize, &RigCommand) -> Result<SimulatedRig, String>,
) -> Result<RigSessionOutcome, String> {
    let n = links.len();
    let mut rigs: Vec<Option<SimulatedRig>> = (0..n).map(|_| None).collect();
    let mut last_heard = vec![0u64; n];
    let mut stepped = vec![0u64; n];
    let mut send_failures = vec![0u64; n];
    let mut cycles = 0u64;
    let end = loop {
        let info = rt.next_cycle();
        let now_ns = rt.clock().now_ns().max(info.deadline_ns);
        for i in 0..n {
            let command = links[i].poll_latest().message();
            if let Some(c) = &command {
                last_heard[i] = cycles;
                if rigs[i].is_none() {
                    rigs[i] = Some(make_rig(i, c).map_err(|e| format!("channel {i}: {e}"))?);
                }
            }
            if let Some(rig) = rigs[i].as_mut() {
                let mut m = rig.step(command.as_ref());
                m.timestamp_ns = now_ns;
                if links[i].send(&m).is_err() {
                    send_failures[i] += 1;
                }
                stepped[i] += 1;
            }
        }
        cycles += 1;
        rt.end_cycle();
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
    })
}
