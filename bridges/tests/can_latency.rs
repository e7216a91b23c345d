//! Round trip through two socketcand connections of our own (emulator-end
//! server, rig-end client echoing each command as a measurement, in another
//! thread), as two catenary processes would talk. Prints p50/p99/p99.9;
//! asserts only delivery (timing on a shared VM is not asserted).
//!
//! `CAN_RTT_CYCLES` (default 2000) sets the count.
#![cfg(feature = "can")]

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use catenary_bridges::can::{Profile, socketcand_emulator_links, socketcand_rig_links};
use catenary_bridges::{CommandMode, Link, Poll, RigCommand, RigMeasurement, StatusFlags};

fn percentile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

fn round_trips(profile: Profile, cycles: u64) {
    let probe = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = probe.local_addr().unwrap().to_string();
    drop(probe);
    let mut emu = socketcand_emulator_links(&addr, 2, profile)
        .expect("listen")
        .remove(1);
    let done = Arc::new(AtomicBool::new(false));
    let d = Arc::clone(&done);
    let a = addr.clone();
    let rig = std::thread::spawn(move || {
        let mut rig = socketcand_rig_links(&a, 2, profile, Duration::from_secs(5))
            .expect("connect")
            .remove(1);
        rig.open().unwrap();
        let mut answered = 0u64;
        while !d.load(Ordering::Acquire) {
            if let Poll::Ready(r) = rig.poll() {
                let m = RigMeasurement {
                    seq: r.msg.seq,
                    status: StatusFlags::VALID,
                    contact_force_n: 100.0,
                    ..RigMeasurement::default()
                };
                while rig.send(&m).is_err() {}
                answered += 1;
            } else {
                std::thread::sleep(Duration::from_micros(10));
            }
        }
        answered
    });
    emu.open().unwrap();
    // Wait for the rig to connect: commands before that are dropped.
    std::thread::sleep(Duration::from_millis(300));
    let mut rtt = Vec::new();
    for seq in 1..=cycles {
        let c = RigCommand {
            seq,
            status: StatusFlags::VALID,
            mode: CommandMode::CwHeight,
            cw_height_m: 5.5,
            ..RigCommand::default()
        };
        let start = Instant::now();
        emu.send(&c).unwrap();
        loop {
            if let Poll::Ready(r) = emu.poll() {
                assert_eq!((r.msg.seq, r.msg.pantograph), (seq, 1));
                rtt.push(start.elapsed().as_secs_f64() * 1e6);
                break;
            }
            assert!(
                start.elapsed() < Duration::from_secs(2),
                "no answer to {seq}: {:?}",
                emu.can_stats()
            );
            std::thread::yield_now();
        }
    }
    done.store(true, Ordering::Release);
    assert_eq!(rig.join().unwrap(), cycles);
    let s = emu.stats();
    assert_eq!(
        (s.received, s.gaps, s.duplicates, s.rejected.total()),
        (cycles, 0, 0, 0)
    );
    println!(
        "socketcand {profile:?} round trip, catenary client to catenary server, {cycles} cycles: p50 {:.0} us, p99 {:.0} us, p99.9 {:.0} us",
        percentile(&mut rtt, 0.5),
        percentile(&mut rtt, 0.99),
        percentile(&mut rtt, 0.999)
    );
}

#[test]
fn socketcand_round_trip_between_our_ends() {
    let cycles = std::env::var("CAN_RTT_CYCLES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000);
    round_trips(Profile::Classic, cycles);
    round_trips(Profile::Fd, cycles);
}

/// The per-channel constructors share one connection per address: two
/// channels, each its own emulator/rig pair, over one TCP connection.
#[test]
fn per_channel_constructors_share_one_connection() {
    use catenary_bridges::can::{socketcand_emulator_end_at, socketcand_rig_end_at};
    let probe = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = probe.local_addr().unwrap().to_string();
    drop(probe);
    let mut emus: Vec<_> = (0..2)
        .map(|i| socketcand_emulator_end_at(&addr, i, Profile::Classic).unwrap())
        .collect();
    let t = Duration::from_secs(5);
    let mut rigs: Vec<_> = (0..2)
        .map(|i| socketcand_rig_end_at(&addr, i, Profile::Classic, t).unwrap())
        .collect();
    std::thread::sleep(Duration::from_millis(100));
    for l in &mut emus {
        l.open().unwrap();
    }
    for l in &mut rigs {
        l.open().unwrap();
    }
    for (i, e) in emus.iter_mut().enumerate() {
        let c = RigCommand {
            seq: 7 + i as u64,
            mode: CommandMode::CwHeight,
            cw_height_m: 5.0 + i as f64,
            ..RigCommand::default()
        };
        e.send(&c).unwrap();
    }
    for (i, r) in rigs.iter_mut().enumerate() {
        let start = Instant::now();
        let got = loop {
            if let Poll::Ready(x) = r.poll() {
                break x.msg;
            }
            assert!(
                start.elapsed() < Duration::from_secs(2),
                "channel {i}: nothing"
            );
            std::thread::sleep(Duration::from_micros(50));
        };
        assert_eq!((got.seq, got.pantograph), (7 + i as u64, i as u32));
        assert!((got.cw_height_m - (5.0 + i as f64)).abs() < 1e-4);
    }
    assert_eq!(rigs[0].can_stats().bus.connections, 1);
    assert_eq!(emus[1].can_stats().bus.connections, 1);
}
