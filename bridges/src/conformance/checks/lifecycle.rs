//! Life-cycle checks: `Closed` reporting, open/close idempotence, reopen.

use super::{Outcome, ensure, expect, open_both, send_ok};
use crate::conformance::ConformanceConfig;
use crate::conformance::probe::Probe;
use crate::link::{Link, SendError};
use crate::sequence::SeqClass;

/// Never-opened and closed ends report `Closed`; closing one end leaves the
/// other open.
pub(in crate::conformance) fn closed_reports_closed<A: Link, B: Link<Rx = A::Tx>>(
    a: &mut A,
    b: &mut B,
    _cfg: &ConformanceConfig,
) -> Outcome
where
    A::Tx: Probe,
{
    ensure!(!a.is_open() && !b.is_open(), "a new link claims to be open");
    ensure!(
        a.send(&A::Tx::probe(1)) == Err(SendError::Closed),
        "send before open did not report Closed"
    );
    ensure!(
        b.poll().is_closed(),
        "poll before open did not report Closed"
    );
    open_both(a, b)?;
    a.close().map_err(|e| format!("close failed: {e}"))?;
    ensure!(
        a.send(&A::Tx::probe(2)) == Err(SendError::Closed),
        "send after close did not report Closed"
    );
    ensure!(
        a.poll().is_closed(),
        "poll after close did not report Closed"
    );
    ensure!(
        a.poll_latest().is_closed(),
        "poll_latest after close did not report Closed"
    );
    ensure!(
        !b.poll().is_closed(),
        "closing one end closed the other one"
    );
    b.close().map_err(|e| format!("close failed: {e}"))?;
    ensure!(
        b.poll().is_closed(),
        "poll after close did not report Closed"
    );
    Ok(())
}

/// `open` and `close` are idempotent, and a closed link can be reopened.
pub(in crate::conformance) fn open_close_idempotent<A: Link, B: Link<Rx = A::Tx>>(
    a: &mut A,
    b: &mut B,
    cfg: &ConformanceConfig,
) -> Outcome
where
    A::Tx: Probe,
{
    open_both(a, b)?;
    open_both(a, b).map_err(|e| format!("second open: {e}"))?;
    ensure!(a.is_open() && b.is_open(), "open link reports not open");
    send_ok(a, &A::Tx::probe(1))?;
    expect(b, cfg, &A::Tx::probe(1), SeqClass::First)?;
    for _ in 0..2 {
        a.close().map_err(|e| format!("sender close: {e}"))?;
        b.close().map_err(|e| format!("receiver close: {e}"))?;
    }
    ensure!(!a.is_open() && !b.is_open(), "closed link reports open");
    open_both(a, b).map_err(|e| format!("reopen: {e}"))?;
    send_ok(a, &A::Tx::probe(2))?;
    expect(b, cfg, &A::Tx::probe(2), SeqClass::First)?;
    ensure!(a.stats().sent == 2, "sent = {}, expected 2", a.stats().sent);
    Ok(())
}

/// A message sent while the receiver is closed is not delivered after it
/// reopens, and sequence tracking restarts on open.
pub(in crate::conformance) fn reopen_discards_stale<A: Link, B: Link<Rx = A::Tx>>(
    a: &mut A,
    b: &mut B,
    cfg: &ConformanceConfig,
) -> Outcome
where
    A::Tx: Probe,
{
    open_both(a, b)?;
    send_ok(a, &A::Tx::probe(10))?;
    expect(b, cfg, &A::Tx::probe(10), SeqClass::First)?;
    b.close().map_err(|e| format!("close: {e}"))?;
    match a.send(&A::Tx::probe(11)) {
        Ok(()) | Err(SendError::BackPressure) => {}
        Err(e) => return Err(format!("send to a closed peer: {e}")),
    }
    b.open().map_err(|e| format!("reopen: {e}"))?;
    for _ in 0..10 {
        let p = b.poll();
        ensure!(p.is_empty(), "after reopen, polled {p:?}");
    }
    send_ok(a, &A::Tx::probe(5))?;
    expect(b, cfg, &A::Tx::probe(5), SeqClass::First)
}
