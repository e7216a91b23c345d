//! Non-blocking checks: immediate empty polls, staleness, back-pressure.

use super::{Outcome, Stopwatch, ensure, expect, open_both, send_ok};
use crate::conformance::ConformanceConfig;
use crate::conformance::probe::Probe;
use crate::link::{Link, Poll, SendError};
use crate::sequence::SeqClass;

/// Polling a link with nothing pending returns `Empty` at once, counting
/// consecutive silent cycles.
pub(in crate::conformance) fn empty_poll_is_immediate<A: Link, B: Link<Rx = A::Tx>>(
    a: &mut A,
    b: &mut B,
    cfg: &ConformanceConfig,
) -> Outcome {
    open_both(a, b)?;
    let mut watch = Stopwatch::new(cfg);
    for i in 1..=cfg.silent_polls {
        let p = watch.time("poll", || b.poll());
        match p {
            Poll::Empty { silent_cycles, .. } => ensure!(
                silent_cycles == i,
                "silent_cycles = {silent_cycles} after {i} empty polls"
            ),
            other => return Err(format!("poll on an empty link returned {other:?}")),
        }
    }
    let p = watch.time("poll_latest", || b.poll_latest());
    ensure!(p.is_empty(), "poll_latest on an empty link returned {p:?}");
    watch.verdict()?;
    let s = b.stats();
    ensure!(
        s.silent_cycles == cfg.silent_polls + 1,
        "stats.silent_cycles = {}, expected {}",
        s.silent_cycles,
        cfg.silent_polls + 1
    );
    Ok(())
}

/// A silent peer is reported stale; a message ends the staleness.
pub(in crate::conformance) fn silence_reported_stale<A: Link, B: Link<Rx = A::Tx>>(
    a: &mut A,
    b: &mut B,
    cfg: &ConformanceConfig,
) -> Outcome
where
    A::Tx: Probe,
{
    open_both(a, b)?;
    let mut stale_after = None;
    for i in 1..=cfg.silent_polls {
        if b.poll().is_stale() {
            stale_after = Some(i);
            break;
        }
    }
    let Some(polls) = stale_after else {
        return Err(format!("not stale after {} silent polls", cfg.silent_polls));
    };
    ensure!(
        b.stats().stale_cycles == 1,
        "stale_cycles != 1 after {polls} polls"
    );
    ensure!(b.poll().is_stale(), "staleness did not persist");
    send_ok(a, &A::Tx::probe(1))?;
    expect(b, cfg, &A::Tx::probe(1), SeqClass::First)?;
    match b.poll() {
        Poll::Empty {
            silent_cycles: 1, ..
        } => Ok(()),
        other => Err(format!("after a message, poll returned {other:?}")),
    }
}

/// A peer that never reads causes `BackPressure`, not blocking; nothing
/// accepted is lost and sending resumes once the peer reads.
pub(in crate::conformance) fn back_pressure_not_blocking<A: Link, B: Link<Rx = A::Tx>>(
    a: &mut A,
    b: &mut B,
    cfg: &ConformanceConfig,
) -> Outcome
where
    A::Tx: Probe,
{
    open_both(a, b)?;
    let mut watch = Stopwatch::new(cfg);
    let mut accepted = 0u64;
    let mut pressured = false;
    for seq in 1..=cfg.max_sends_until_back_pressure {
        match watch.time("send", || a.send(&A::Tx::probe(seq))) {
            Ok(()) => accepted += 1,
            Err(SendError::BackPressure) => {
                pressured = true;
                break;
            }
            Err(e) => return Err(format!("send of seq {seq} failed: {e}")),
        }
    }
    watch.verdict()?;
    ensure!(
        pressured,
        "no back-pressure after {accepted} sends to a peer that never reads"
    );
    ensure!(a.stats().back_pressure == 1, "back_pressure not counted");
    for seq in 1..=accepted {
        let class = if seq == 1 {
            SeqClass::First
        } else {
            SeqClass::InOrder
        };
        expect(b, cfg, &A::Tx::probe(seq), class)
            .map_err(|e| format!("draining after back-pressure: {e}"))?;
    }
    let next = A::Tx::probe(accepted + 1);
    send_ok(a, &next).map_err(|e| format!("after the peer read: {e}"))?;
    expect(b, cfg, &next, SeqClass::InOrder)
}
