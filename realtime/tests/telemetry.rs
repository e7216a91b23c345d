//! Telemetry queue and recorder tests.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use catenary_realtime::telemetry::{self, Recorder, RecorderConfig};

#[test]
fn full_queue_drops_and_counts() {
    let (tx, rx) = telemetry::channel::<u32>(4).expect("capacity > 0");
    let accepted = (0..10).filter(|&i| tx.try_send(i)).count();
    assert_eq!(accepted, 4);
    assert_eq!(tx.dropped(), 6);
    assert_eq!(rx.dropped(), 6);
    assert_eq!(rx.sent(), 4);
    let mut got = Vec::new();
    assert_eq!(rx.drain(|v| got.push(*v)), 4);
    assert_eq!(got, [0, 1, 2, 3], "the oldest samples are kept");
    assert!(rx.is_empty());
}

#[test]
fn slow_recorder_counts_drops() {
    let (tx, rx) = telemetry::channel::<u64>(4).expect("capacity > 0");
    // Fill before the recorder starts: it is "slow".
    for i in 0..10u64 {
        tx.try_send(i);
    }
    let sum = Arc::new(AtomicU64::new(0));
    let sink_sum = Arc::clone(&sum);
    let recorder = Recorder::spawn(rx, RecorderConfig::default(), move |v: &u64| {
        sink_sum.fetch_add(*v, Ordering::Relaxed);
    })
    .expect("spawn");
    drop(tx);
    let counts = recorder.join().expect("recorder ok");
    assert_eq!(counts.received, 4);
    assert_eq!(counts.dropped, 6);
    assert_eq!(sum.load(Ordering::Relaxed), 1 + 2 + 3, "samples 0..=3 kept");
}

#[test]
fn recorder_receives_everything_when_it_keeps_up() {
    let (tx, rx) = telemetry::channel::<u64>(1024).expect("capacity > 0");
    let config = RecorderConfig {
        poll_interval_ns: 100_000,
        ..RecorderConfig::default()
    };
    let recorder = Recorder::spawn(rx, config, |_: &u64| {}).expect("spawn");
    let mut sent = 0u64;
    for i in 0..10_000u64 {
        if tx.try_send(i) {
            sent += 1;
        }
        if i % 512 == 0 {
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
    }
    let dropped = tx.dropped();
    drop(tx);
    let counts = recorder.join().expect("recorder ok");
    assert_eq!(counts.received, sent);
    assert_eq!(counts.received + counts.dropped, 10_000);
    assert_eq!(counts.dropped, dropped);
}

#[test]
fn zero_capacity_is_an_error() {
    assert!(telemetry::channel::<u8>(0).is_err());
}
