//! [`OperatorPanel`]: start and stop requests from an operator (a ROS 2 service call, a
//! button) to a fixed-rate loop, and the loop's state back, through atomics only.
//!
//! Two sides share one panel (clones are the same panel):
//! - the **desk** (a transport's non-real-time thread) [`submits`](OperatorPanel::submit) a
//!   request, waits for its [`answer`](OperatorPanel::answer_of) and reads the
//!   [`status`](OperatorPanel::status);
//! - the **loop** [`takes`](OperatorPanel::take_request) the request at the top of a cycle,
//!   decides, [`reports`](OperatorPanel::report) its state and
//!   [`answers`](OperatorPanel::answer) at the end of the cycle.
//!
//! One request is in flight at a time; the desk queues the rest. The panel knows nothing of
//! what the states mean: the loop reports small codes and the panel names them with the
//! tables it was made with.
//!
//! # Real-time
//!
//! The loop's side (`take_request`, `report`, `answer`) is a few atomic operations: it never
//! blocks and never allocates.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// What an operator asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OperatorRequest {
    /// Start running (from the armed state).
    Start,
    /// Stop (from any state).
    Stop,
}

impl OperatorRequest {
    fn code(self) -> u64 {
        match self {
            Self::Start => 1,
            Self::Stop => 2,
        }
    }

    fn from_code(code: u64) -> Option<Self> {
        match code {
            1 => Some(Self::Start),
            2 => Some(Self::Stop),
            _ => None,
        }
    }

    /// Lower-case name (`start`, `stop`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Start => "start",
            Self::Stop => "stop",
        }
    }
}

/// Identifies one submitted request, so that its answer is not mistaken for another's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Ticket(u64);

/// The loop's state as last reported, with its names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PanelStatus {
    /// Cycle count at the report.
    pub cycle: u64,
    /// State code and name (`"unknown"` for a code outside the table).
    pub state: (u8, &'static str),
    /// Reason code and name.
    pub reason: (u8, &'static str),
    /// Whether the loop has reported at all.
    pub reported: bool,
}

/// Why [`OperatorPanel::submit`] refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PanelBusy;

/// Request, answer and state between an operator's desk and a loop. Cheap to clone.
#[derive(Debug, Clone)]
pub struct OperatorPanel {
    shared: Arc<Shared>,
}

#[derive(Debug)]
struct Shared {
    /// 0: none; else `ticket << 2 | request code`.
    request: AtomicU64,
    /// 0: none; else `ticket << 1 | accepted`.
    answer: AtomicU64,
    /// 0: never reported; else `cycle << 17 | 1 << 16 | state << 8 | reason`.
    status: AtomicU64,
    next_ticket: AtomicU64,
    states: &'static [&'static str],
    reasons: &'static [&'static str],
}

/// Cycle counts beyond 2⁴⁷ (at 5 kHz, 890 years) wrap in the status word.
const CYCLE_MASK: u64 = (1 << 47) - 1;

fn name(table: &'static [&'static str], code: u8) -> &'static str {
    table.get(usize::from(code)).copied().unwrap_or("unknown")
}

impl OperatorPanel {
    /// A panel whose state codes are named by `states[code]` and reason codes by
    /// `reasons[code]`.
    pub fn new(states: &'static [&'static str], reasons: &'static [&'static str]) -> Self {
        Self {
            shared: Arc::new(Shared {
                request: AtomicU64::new(0),
                answer: AtomicU64::new(0),
                status: AtomicU64::new(0),
                next_ticket: AtomicU64::new(1),
                states,
                reasons,
            }),
        }
    }

    // ---- the desk's side -------------------------------------------------------------

    /// Puts `request` on the panel for the loop to take.
    ///
    /// # Errors
    ///
    /// [`PanelBusy`] while an earlier request has not been taken.
    pub fn submit(&self, request: OperatorRequest) -> Result<Ticket, PanelBusy> {
        let ticket = self.shared.next_ticket.fetch_add(1, Ordering::Relaxed);
        let word = ticket << 2 | request.code();
        self.shared
            .request
            .compare_exchange(0, word, Ordering::AcqRel, Ordering::Acquire)
            .map(|_| Ticket(ticket))
            .map_err(|_| PanelBusy)
    }

    /// The loop's answer to `ticket`: `Some(accepted)` once it has answered.
    pub fn answer_of(&self, ticket: Ticket) -> Option<bool> {
        let word = self.shared.answer.load(Ordering::Acquire);
        (word >> 1 == ticket.0).then_some(word & 1 == 1)
    }

    /// Takes `ticket` back if the loop has not taken it yet (the desk gave up waiting).
    /// Returns whether it was still there.
    pub fn withdraw(&self, ticket: Ticket) -> bool {
        let current = self.shared.request.load(Ordering::Acquire);
        current >> 2 == ticket.0
            && self
                .shared
                .request
                .compare_exchange(current, 0, Ordering::AcqRel, Ordering::Acquire)
                .is_ok()
    }

    /// The loop's last reported state.
    pub fn status(&self) -> PanelStatus {
        let word = self.shared.status.load(Ordering::Acquire);
        let state = ((word >> 8) & 0xff) as u8;
        let reason = (word & 0xff) as u8;
        PanelStatus {
            cycle: word >> 17,
            state: (state, name(self.shared.states, state)),
            reason: (reason, name(self.shared.reasons, reason)),
            reported: word & (1 << 16) != 0,
        }
    }

    // ---- the loop's side -------------------------------------------------------------

    /// Takes the pending request, if any.
    ///
    /// # Real-time
    ///
    /// One atomic swap.
    pub fn take_request(&self) -> Option<(Ticket, OperatorRequest)> {
        let word = self.shared.request.swap(0, Ordering::AcqRel);
        if word == 0 {
            return None;
        }
        OperatorRequest::from_code(word & 3).map(|r| (Ticket(word >> 2), r))
    }

    /// Reports the loop's state (codes into the panel's name tables).
    ///
    /// # Real-time
    ///
    /// One atomic store.
    pub fn report(&self, cycle: u64, state: u8, reason: u8) {
        let word = (cycle & CYCLE_MASK) << 17 | 1 << 16 | u64::from(state) << 8 | u64::from(reason);
        self.shared.status.store(word, Ordering::Release);
    }

    /// Answers `ticket`: whether the request took effect. Report the resulting state first,
    /// so that the desk reads it together with the answer.
    ///
    /// # Real-time
    ///
    /// One atomic store.
    pub fn answer(&self, ticket: Ticket, accepted: bool) {
        self.shared
            .answer
            .store(ticket.0 << 1 | u64::from(accepted), Ordering::Release);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STATES: &[&str] = &["idle", "armed", "running"];
    const REASONS: &[&str] = &["none", "operator"];

    #[test]
    fn a_request_travels_and_is_answered() {
        let desk = OperatorPanel::new(STATES, REASONS);
        let lp = desk.clone();
        assert!(!desk.status().reported);
        assert_eq!(lp.take_request(), None);
        let t = desk.submit(OperatorRequest::Start).unwrap();
        assert_eq!(desk.submit(OperatorRequest::Stop), Err(PanelBusy));
        assert_eq!(desk.answer_of(t), None);
        let (taken, what) = lp.take_request().unwrap();
        assert_eq!((taken, what), (t, OperatorRequest::Start));
        assert_eq!(lp.take_request(), None);
        lp.report(12_345, 2, 0);
        lp.answer(taken, true);
        assert_eq!(desk.answer_of(t), Some(true));
        let s = desk.status();
        assert_eq!(
            (s.cycle, s.state, s.reason),
            (12_345, (2, "running"), (0, "none"))
        );
        assert!(s.reported);
        // The next request gets its own ticket; the old answer does not answer it.
        let t2 = desk.submit(OperatorRequest::Stop).unwrap();
        assert_ne!(t, t2);
        assert_eq!(desk.answer_of(t2), None);
        let (taken, what) = lp.take_request().unwrap();
        assert_eq!(what, OperatorRequest::Stop);
        lp.answer(taken, false);
        assert_eq!(desk.answer_of(t2), Some(false));
    }

    #[test]
    fn a_withdrawn_request_is_not_taken() {
        let desk = OperatorPanel::new(STATES, REASONS);
        let t = desk.submit(OperatorRequest::Start).unwrap();
        assert!(desk.withdraw(t));
        assert!(!desk.withdraw(t));
        assert_eq!(desk.take_request(), None);
        // Taken before the withdrawal: the withdrawal fails and the answer still comes.
        let t = desk.submit(OperatorRequest::Stop).unwrap();
        let (taken, _) = desk.take_request().unwrap();
        assert!(!desk.withdraw(t));
        desk.answer(taken, true);
        assert_eq!(desk.answer_of(t), Some(true));
    }

    #[test]
    fn unknown_codes_are_named_unknown() {
        let p = OperatorPanel::new(STATES, REASONS);
        p.report(1, 7, 9);
        let s = p.status();
        assert_eq!(s.state, (7, "unknown"));
        assert_eq!(s.reason, (9, "unknown"));
    }
}
