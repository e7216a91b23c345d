//! Delivery checks: lossless order, sequence classification, non-finite
//! rejection, `poll_latest`.

use std::time::Instant;

use super::{Outcome, Stopwatch, ensure, expect, open_both, send_ok};
use crate::conformance::ConformanceConfig;
use crate::conformance::probe::Probe;
use crate::link::{Link, Poll};
use crate::sequence::SeqClass;
use crate::wire::Wire;

/// Without faults, `cfg.exchanges` messages arrive in order, none lost.
pub(in crate::conformance) fn lossless_in_order<A: Link, B: Link<Rx = A::Tx>>(
    a: &mut A,
    b: &mut B,
    cfg: &ConformanceConfig,
) -> Outcome
where
    A::Tx: Probe,
{
    open_both(a, b)?;
    let mut watch = Stopwatch::new(cfg);
    for seq in 1..=cfg.exchanges {
        let msg = A::Tx::probe(seq);
        watch
            .time("send", || a.send(&msg))
            .map_err(|e| format!("send of seq {seq} failed: {e}"))?;
        let class = if seq == 1 {
            SeqClass::First
        } else {
            SeqClass::InOrder
        };
        expect(b, cfg, &msg, class)?;
    }
    watch.verdict()?;
    let (sa, sb) = (a.stats(), b.stats());
    let n = cfg.exchanges;
    ensure!(sa.sent == n, "sent = {}, expected {n}", sa.sent);
    ensure!(sb.received == n, "received = {}, expected {n}", sb.received);
    ensure!(
        sb.rejected.total() == 0
            && sb.duplicates == 0
            && sb.out_of_order == 0
            && sb.gaps == 0
            && sb.dropped == 0
            && sa.back_pressure == 0,
        "faults counted on a perfect link: sender {sa:?}, receiver {sb:?}"
    );
    Ok(())
}

/// Duplicates, late messages and gaps are classified, counted and only
/// fresh messages delivered.
pub(in crate::conformance) fn sequence_classified<A: Link, B: Link<Rx = A::Tx>>(
    a: &mut A,
    b: &mut B,
    cfg: &ConformanceConfig,
) -> Outcome
where
    A::Tx: Probe,
{
    open_both(a, b)?;
    let m = A::Tx::probe;
    send_ok(a, &m(1))?;
    expect(b, cfg, &m(1), SeqClass::First)?;
    send_ok(a, &m(2))?;
    expect(b, cfg, &m(2), SeqClass::InOrder)?;
    send_ok(a, &m(2))?; // duplicate
    send_ok(a, &m(4))?; // gap: 3 missing
    expect(b, cfg, &m(4), SeqClass::Gap { lost: 1 })?;
    send_ok(a, &m(3))?; // late
    send_ok(a, &m(5))?;
    expect(b, cfg, &m(5), SeqClass::InOrder)?;
    send_ok(a, &m(105))?;
    expect(b, cfg, &m(105), SeqClass::Gap { lost: 99 })?;
    let s = b.stats();
    ensure!(
        s.received == 5
            && s.duplicates == 1
            && s.out_of_order == 1
            && s.gaps == 2
            && s.dropped == 99,
        "counters wrong (want received 5, duplicates 1, out_of_order 1, gaps 2, dropped 99): {s:?}"
    );
    Ok(())
}

/// Every float field set to NaN, +inf or -inf is rejected at the receiver.
pub(in crate::conformance) fn non_finite_rejected<A: Link, B: Link<Rx = A::Tx>>(
    a: &mut A,
    b: &mut B,
    cfg: &ConformanceConfig,
) -> Outcome
where
    A::Tx: Probe,
{
    open_both(a, b)?;
    let fields = <A::Tx as Wire>::FLOAT_FIELDS;
    let mut seq = 0u64;
    let mut bad = 0u64;
    for (index, (name, _)) in fields.iter().enumerate() {
        for value in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            seq += 1;
            let mut poisoned = A::Tx::probe(seq);
            poisoned.set_float(index, value);
            send_ok(a, &poisoned)?;
            bad += 1;
            seq += 1;
            let good = A::Tx::probe(seq);
            send_ok(a, &good)?;
            let class = if seq == 2 {
                SeqClass::First
            } else {
                SeqClass::Gap { lost: 1 }
            };
            expect(b, cfg, &good, class).map_err(|e| format!("{name} = {value}: {e}"))?;
        }
    }
    let s = b.stats();
    ensure!(
        s.rejected.non_finite == bad && s.received == bad,
        "want {bad} non-finite rejections and {bad} deliveries: {s:?}"
    );
    Ok(())
}

/// `poll_latest` returns the newest pending message and counts the others
/// as superseded.
pub(in crate::conformance) fn poll_latest_newest<A: Link, B: Link<Rx = A::Tx>>(
    a: &mut A,
    b: &mut B,
    cfg: &ConformanceConfig,
) -> Outcome
where
    A::Tx: Probe,
{
    open_both(a, b)?;
    for seq in 1..=3 {
        send_ok(a, &A::Tx::probe(seq))?;
    }
    let start = Instant::now();
    loop {
        match b.poll_latest() {
            Poll::Ready(r) if r.msg == A::Tx::probe(3) => break,
            Poll::Ready(_) | Poll::Empty { .. } if start.elapsed() <= cfg.arrival_timeout => {
                std::thread::yield_now();
            }
            other => return Err(format!("poll_latest never returned seq 3: {other:?}")),
        }
    }
    let s = b.stats();
    ensure!(
        s.received + s.superseded == 3,
        "received + superseded != 3: {s:?}"
    );
    let p = b.poll_latest();
    ensure!(p.is_empty(), "poll_latest after draining returned {p:?}");
    Ok(())
}
