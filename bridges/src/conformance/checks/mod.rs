//! The individual conformance checks, each for one direction: `a` sends,
//! `b` receives. Each gets a fresh, unopened pair. This module holds the
//! helpers they share.

mod delivery;
mod lifecycle;
mod timing;

pub(super) use delivery::{
    lossless_in_order, non_finite_rejected, poll_latest_newest, sequence_classified,
};
pub(super) use lifecycle::{closed_reports_closed, open_close_idempotent, reopen_discards_stale};
pub(super) use timing::{
    back_pressure_not_blocking, empty_poll_is_immediate, silence_reported_stale,
};

use std::time::{Duration, Instant};

use super::ConformanceConfig;
use super::probe::Probe;
use crate::link::{Link, Poll};
use crate::sequence::SeqClass;

/// Outcome of one check: `Err` carries the reason.
pub(super) type Outcome = Result<(), String>;

/// Signature shared by every directional check.
pub(super) type Check<A, B> = fn(&mut A, &mut B, &ConformanceConfig) -> Outcome;

macro_rules! ensure {
    ($cond:expr, $($fmt:tt)+) => {
        if !$cond {
            return Err(format!($($fmt)+));
        }
    };
}
use ensure;

/// Opens both ends.
pub(super) fn open_both<A: Link, B: Link>(a: &mut A, b: &mut B) -> Outcome {
    a.open().map_err(|e| format!("sender open failed: {e}"))?;
    b.open().map_err(|e| format!("receiver open failed: {e}"))?;
    Ok(())
}

/// Tracks the slowest cycle-time call.
pub(super) struct Stopwatch {
    limit: Duration,
    worst: Duration,
    what: &'static str,
}

impl Stopwatch {
    pub(super) fn new(cfg: &ConformanceConfig) -> Self {
        Self {
            limit: cfg.max_call,
            worst: Duration::ZERO,
            what: "",
        }
    }

    pub(super) fn time<T>(&mut self, what: &'static str, f: impl FnOnce() -> T) -> T {
        let start = Instant::now();
        let out = f();
        let took = start.elapsed();
        if took > self.worst {
            self.worst = took;
            self.what = what;
        }
        out
    }

    pub(super) fn verdict(&self) -> Outcome {
        ensure!(
            self.worst <= self.limit,
            "{} took {:?} (limit {:?}): blocking?",
            self.what,
            self.worst,
            self.limit
        );
        Ok(())
    }
}

/// Sends `msg`, which must be accepted.
pub(super) fn send_ok<A: Link>(a: &mut A, msg: &A::Tx) -> Outcome {
    a.send(msg)
        .map_err(|e| format!("send of seq {} failed: {e}", crate::Message::seq(msg)))
}

/// Polls until a message arrives, the link reports closed, or the arrival
/// timeout passes (for transports with in-flight latency).
pub(super) fn recv_within<B: Link>(b: &mut B, cfg: &ConformanceConfig) -> Poll<B::Rx> {
    let start = Instant::now();
    loop {
        let p = b.poll();
        if !p.is_empty() || start.elapsed() > cfg.arrival_timeout {
            return p;
        }
        std::thread::yield_now();
    }
}

/// Receives the next message, which must be `want` with class `class`.
pub(super) fn expect<B: Link>(
    b: &mut B,
    cfg: &ConformanceConfig,
    want: &B::Rx,
    class: SeqClass,
) -> Outcome
where
    B::Rx: Probe,
{
    match recv_within(b, cfg) {
        Poll::Ready(r) => {
            ensure!(r.msg == *want, "received {:?}, expected {:?}", r.msg, want);
            ensure!(
                r.class == class,
                "seq {} classified {:?}, expected {:?}",
                crate::Message::seq(want),
                r.class,
                class
            );
            Ok(())
        }
        other => Err(format!(
            "expected seq {}, polled {other:?}",
            crate::Message::seq(want)
        )),
    }
}
