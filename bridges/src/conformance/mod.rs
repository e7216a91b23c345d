//! Conformance suite every [`Link`] transport must pass.
//!
//! Not test-only: a transport's own tests call [`run_all`] with a factory
//! for a fresh, connected, unopened (emulator end, rig end) pair, configured
//! without faults and with a queue capacity of at least 4 frames:
//!
//! ```
//! use catenary_bridges::{conformance, loopback};
//! let report = conformance::run_all(|| {
//!     loopback::pair(64, loopback::FaultConfig::NONE).expect("valid config")
//! });
//! report.assert_passed();
//! ```
//!
//! Each check runs in both directions on a fresh pair: open/close
//! idempotence, `Closed` reporting, lossless in-order delivery, immediate
//! empty polls, staleness, non-blocking back-pressure, sequence
//! classification, rejection of non-finite values, `poll_latest`, and
//! discarding of what arrives while closed.
//!
//! # Real-time
//!
//! Test code: allocates freely.

mod checks;
mod probe;
mod report;

pub use probe::Probe;
pub use report::{CheckResult, ConformanceReport, Direction};

use std::time::Duration;

use crate::link::Link;
use checks::Check;

/// Tunables of the suite.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ConformanceConfig {
    /// Messages exchanged in the lossless check.
    pub exchanges: u64,
    /// Empty polls in the empty-poll check, and the most polls allowed
    /// before a silent peer is reported stale.
    pub silent_polls: u64,
    /// Sends to a peer that never reads before back-pressure must appear.
    pub max_sends_until_back_pressure: u64,
    /// Whether the transport must report back-pressure (a lossy
    /// best-effort transport may not).
    pub expect_back_pressure: bool,
    /// Longest a single `send`/`poll` may take before it counts as blocking.
    pub max_call: Duration,
    /// How long a sent message may take to become visible to the peer.
    pub arrival_timeout: Duration,
}

impl Default for ConformanceConfig {
    fn default() -> Self {
        Self {
            exchanges: 10_000,
            silent_polls: 1_000,
            max_sends_until_back_pressure: 1 << 17,
            expect_back_pressure: true,
            max_call: Duration::from_millis(200),
            arrival_timeout: Duration::from_secs(1),
        }
    }
}

/// Runs every check with the default [`ConformanceConfig`].
///
/// `make` returns a fresh, connected, unopened (emulator, rig) pair; it is
/// called once per check and direction.
pub fn run_all<E, R, F>(make: F) -> ConformanceReport
where
    E: Link,
    R: Link<Tx = E::Rx, Rx = E::Tx>,
    E::Tx: Probe,
    E::Rx: Probe,
    F: FnMut() -> (E, R),
{
    run_all_with(&ConformanceConfig::default(), make)
}

/// Runs every check with `cfg`. See [`run_all`].
pub fn run_all_with<E, R, F>(cfg: &ConformanceConfig, mut make: F) -> ConformanceReport
where
    E: Link,
    R: Link<Tx = E::Rx, Rx = E::Tx>,
    E::Tx: Probe,
    E::Rx: Probe,
    F: FnMut() -> (E, R),
{
    let mut report = ConformanceReport::default();
    run_direction(cfg, Direction::EmulatorToRig, &mut report, &mut make);
    let mut reversed = || {
        let (e, r) = make();
        (r, e)
    };
    run_direction(cfg, Direction::RigToEmulator, &mut report, &mut reversed);
    report
}

/// Runs every check with `A` sending and `B` receiving.
fn run_direction<A, B>(
    cfg: &ConformanceConfig,
    direction: Direction,
    report: &mut ConformanceReport,
    make: &mut dyn FnMut() -> (A, B),
) where
    A: Link,
    B: Link<Rx = A::Tx>,
    A::Tx: Probe,
{
    let list: [(&'static str, Check<A, B>); 10] = [
        ("closed_reports_closed", checks::closed_reports_closed),
        ("open_close_idempotent", checks::open_close_idempotent),
        ("lossless_in_order", checks::lossless_in_order),
        ("empty_poll_is_immediate", checks::empty_poll_is_immediate),
        ("silence_reported_stale", checks::silence_reported_stale),
        (
            "back_pressure_not_blocking",
            checks::back_pressure_not_blocking,
        ),
        ("sequence_classified", checks::sequence_classified),
        ("non_finite_rejected", checks::non_finite_rejected),
        ("poll_latest_newest", checks::poll_latest_newest),
        ("reopen_discards_stale", checks::reopen_discards_stale),
    ];
    for (name, check) in list {
        if name == "back_pressure_not_blocking" && !cfg.expect_back_pressure {
            continue;
        }
        let (mut a, mut b) = make();
        let outcome = check(&mut a, &mut b, cfg);
        report.push(CheckResult {
            name,
            direction,
            outcome,
        });
    }
}
