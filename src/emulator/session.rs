//! [`run_session`]: the fixed-rate loop around an [`Emulator`]: poll each link, run the cycle,
//! send each command, let an in-process peer (the simulated rig) take its turn, hand the
//! records to a sink (the telemetry queue). Nothing here allocates per cycle.
//!
//! The lifecycle is driven by cycle counts: arm at cycle 0, start after `arm_cycles` once every
//! rig has answered (a remote rig may come up later than the emulator), stop after
//! `safe_hold_cycles` in the safe or fault state, at `max_cycles`, or when a rig has not answered
//! within `start_timeout_cycles` (then with the reason [`Reason::NoRig`], not an operator's
//! stop).
//!
//! Each cycle takes the newest fresh measurement of each link ([`Link::poll_latest`]): a rig
//! on its own clock may deliver two in one of our periods and none in the next; the older one
//! is counted as superseded, never queued behind.
//!
//! With an [`OperatorPanel`] ([`run_session_with_operator`], its names from [`State::NAMES`]
//! and [`Reason::NAMES`]) an operator can stop the session
//! at any time, and, with [`SessionOptions::operator_start`], the session stays armed until the
//! operator starts it. The panel gets the lifecycle state every cycle; a request is answered at
//! the end of the cycle that took it, after the state it caused was reported.
//!
//! [`Link::poll_latest`]: catenary_bridges::Link::poll_latest

use super::cycle::{Control, Emulator};
use super::lifecycle::{Reason, State};
use super::record::{ChannelInput, CycleRecord};
use catenary_bridges::{
    EmulatorLink, LinkStats, OperatorPanel, OperatorRequest, PeerRate, RigCommand,
};
use catenary_realtime::{Clock, FixedRateLoop, TimingReport};

/// Cycle counts that drive the lifecycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SessionOptions {
    /// Cycles armed (the rig settles on the static command) before running.
    pub arm_cycles: u64,
    /// Cycles in the safe or fault state before the session stops.
    pub safe_hold_cycles: u64,
    /// Hard cycle limit (a stop is requested there).
    pub max_cycles: u64,
    /// Cycles to wait, armed, for every link's first measurement before giving up (a stop
    /// with the reason [`Reason::NoRig`]).
    pub start_timeout_cycles: u64,
    /// Stay armed, once every rig has answered, until the operator's start request (needs an
    /// operator panel). `max_cycles` then counts from the start.
    pub operator_start: bool,
}

/// What a session did.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionOutcome {
    /// Cycles executed.
    pub cycles: u64,
    /// Final state.
    pub state: State,
    /// The reason of the last transition out of running.
    pub reason: Reason,
    /// Cycle, state and reason of the first entry into the safe, fault or stopped state.
    pub left_running: Option<(u64, State, Reason)>,
    /// Timing of the loop.
    pub timing: TimingReport,
    /// Each link's counters at the end.
    pub links: Vec<LinkStats>,
    /// The cycle at which running was requested; `None` when some rig never answered.
    pub started_at: Option<u64>,
    /// Per channel: the rig's measurements per second on our clock, from their sequence
    /// numbers ([`PeerRate`]), once they span [`RATE_MIN_SPAN_NS`].
    pub rig_messages_per_s: Vec<Option<f64>>,
}

/// Shortest time over which a peer's rate is estimated: 0.1 s.
pub const RATE_MIN_SPAN_NS: u64 = 100_000_000;

/// Runs the emulator in `rt` until it stops. `peer(now_ns)` runs after the commands were sent
/// (for an in-process rig over loopback; pass `|_| {}` for a remote one); `sink` receives each
/// cycle's records (it must not block: e.g. `TelemetrySender::try_send`).
///
/// # Real-time
/// Allocates only before the first cycle; the cycles are real-time safe when `peer` and
/// `sink` are.
pub fn run_session<C: Clock, L: EmulatorLink>(
    rt: &mut FixedRateLoop<C>,
    emulator: &mut Emulator<'_>,
    links: &mut [L],
    options: SessionOptions,
    peer: impl FnMut(u64),
    sink: impl FnMut(&[CycleRecord]),
) -> SessionOutcome {
    run_session_with_operator(rt, emulator, links, options, None, peer, sink)
}

/// As [`run_session`], with an operator's start and stop requests taken from `operator`
/// (see the module documentation). A start is accepted once, when armed and every rig has
/// answered; a stop whenever the session is not yet stopped.
///
/// # Panics
///
/// When `options.operator_start` is set without a panel.
///
/// # Real-time
///
/// As [`run_session`]; the panel costs a few atomic operations per cycle.
pub fn run_session_with_operator<C: Clock, L: EmulatorLink>(
    rt: &mut FixedRateLoop<C>,
    emulator: &mut Emulator<'_>,
    links: &mut [L],
    options: SessionOptions,
    operator: Option<&OperatorPanel>,
    mut peer: impl FnMut(u64),
    mut sink: impl FnMut(&[CycleRecord]),
) -> SessionOutcome {
    assert!(
        operator.is_some() || !options.operator_start,
        "operator_start needs an operator panel"
    );
    let n = emulator.channel_count();
    assert_eq!(links.len(), n, "one link per channel");
    let mut inputs: Vec<ChannelInput> = links
        .iter()
        .map(|l| ChannelInput {
            poll: catenary_bridges::Poll::Closed,
            link: l.stats(),
        })
        .collect();
    let mut commands = vec![RigCommand::default(); n];
    let mut records = vec![CycleRecord::default(); n];
    let mut cycles = 0u64;
    let mut last_compute_ns = 0u64;
    let mut safe_since: Option<u64> = None;
    let mut left_running = None;
    // The stop requested, first come: the operator's or a limit's (`Stop`), or giving up on a
    // rig that never answered (`GiveUp`).
    let mut stop: Option<Control> = None;
    let mut answered = vec![false; n];
    let mut rig_rates = vec![PeerRate::new(); n];
    let mut started_at = None;
    let mut start_requested = false;
    loop {
        let info = rt.next_cycle();
        let now = info.deadline_ns;
        for (((input, link), seen), rate) in inputs
            .iter_mut()
            .zip(links.iter_mut())
            .zip(&mut answered)
            .zip(&mut rig_rates)
        {
            input.poll = link.poll_latest();
            input.link = link.stats();
            if let catenary_bridges::Poll::Ready(r) = &input.poll {
                *seen = true;
                rate.observe(now, r.msg.seq);
            }
        }
        let all_answered = answered.iter().all(|&a| a);
        // (ticket, accepted): a start only when it can take effect in this very cycle.
        let answer = operator
            .and_then(|p| p.take_request())
            .map(|(ticket, r)| match r {
                OperatorRequest::Start => {
                    let ok = started_at.is_none()
                        && stop.is_none()
                        && emulator.state() == State::Armed
                        && all_answered
                        && cycles >= options.arm_cycles.max(1);
                    start_requested |= ok;
                    (ticket, ok)
                }
                OperatorRequest::Stop => {
                    let ok = emulator.state() != State::Stopped;
                    if ok {
                        stop.get_or_insert(Control::Stop);
                    }
                    (ticket, ok)
                }
            });
        let control = if cycles == 0 {
            Control::Arm
        } else if started_at.is_none()
            && stop.is_none()
            && cycles >= options.arm_cycles.max(1)
            && all_answered
            && (start_requested || !options.operator_start)
        {
            started_at = Some(cycles);
            Control::Start
        } else if let Some(s) = stop {
            s
        } else {
            Control::None
        };
        let before = emulator.state();
        emulator.cycle(now, control, &inputs, &mut commands, &mut records);
        let after = emulator.state();
        if let Some(p) = operator {
            p.report(cycles, after.code(), emulator.reason().code());
            if let Some((ticket, ok)) = answer {
                p.answer(ticket, ok);
            }
        }
        let ended = after.is_safe_or_fault() || after == State::Stopped;
        if left_running.is_none() && ended && before != after {
            left_running = Some((cycles, after, emulator.reason()));
        }
        for (link, c) in links.iter_mut().zip(&commands) {
            // Back-pressure is counted by the link; the next cycle sends a newer command.
            let _ = link.send(c);
        }
        peer(now);
        for r in records.iter_mut() {
            r.deviation_ns = info.deviation_ns;
            r.compute_ns = last_compute_ns;
        }
        sink(&records);
        cycles += 1;
        if after.is_safe_or_fault() {
            let since = *safe_since.get_or_insert(cycles);
            if cycles - since >= options.safe_hold_cycles {
                stop.get_or_insert(Control::Stop);
            }
        }
        // Once every rig has answered, waiting for the operator's start counts against no
        // limit, and `max_cycles` counts from the start.
        let waiting_for_operator = options.operator_start && all_answered && started_at.is_none();
        let limit_reached = match started_at {
            Some(start) if options.operator_start => cycles - start >= options.max_cycles,
            _ => !waiting_for_operator && cycles >= options.max_cycles,
        };
        let gave_up = started_at.is_none()
            && !waiting_for_operator
            && cycles >= options.start_timeout_cycles.max(options.arm_cycles);
        if gave_up {
            stop.get_or_insert(Control::GiveUp);
        } else if limit_reached {
            stop.get_or_insert(Control::Stop);
        }
        let end = rt.clock().now_ns();
        last_compute_ns = end.saturating_sub(info.wake_ns);
        rt.end_cycle();
        if after == State::Stopped {
            break;
        }
    }
    SessionOutcome {
        cycles,
        state: emulator.state(),
        reason: emulator.reason(),
        left_running,
        timing: rt.stats().report(),
        links: links.iter().map(|l| l.stats()).collect(),
        started_at,
        rig_messages_per_s: rig_rates
            .iter()
            .map(|r| r.per_second(RATE_MIN_SPAN_NS))
            .collect(),
    }
}
