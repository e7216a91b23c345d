//! The conformance suite against the ROS 2 link (Rust to Rust over DDS on
//! loopback), inside a loopback-only network namespace.

#![cfg(feature = "ros2")]

mod ros2_common;

use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Duration;

use catenary_bridges::conformance::{self, ConformanceConfig};
use catenary_bridges::ros2::{Ros2Config, Ros2Node};

/// A namespace of its own per test, so tests never see each other's topics.
fn config(ns: &str) -> Ros2Config {
    Ros2Config::with_namespace(ns)
}

#[test]
fn ros2_passes_conformance() {
    if !ros2_common::isolated("ros2_passes_conformance") {
        return;
    }
    let cfg = config("/conformance");
    let emulator = Ros2Node::emulator(&cfg).unwrap();
    let rig = Ros2Node::rig(&cfg).unwrap();
    // A fresh channel per pair: a new pair never matches the last pair's
    // (deleted) endpoints still remembered by discovery.
    let channel = AtomicU32::new(0);
    // Best effort, as ROS 2 sensor data: a sender is never told that the
    // reader is slow; the newest samples replace the oldest instead. So
    // there is no back-pressure to observe (the suite skips that check);
    // every other check runs as for the loopback link.
    let suite = ConformanceConfig {
        expect_back_pressure: false,
        ..ConformanceConfig::default()
    };
    let report = conformance::run_all_with(&suite, || {
        let i = channel.fetch_add(1, Ordering::Relaxed);
        let e = emulator.emulator_link(i).unwrap();
        let r = rig.rig_link(i).unwrap();
        assert!(e.wait_for_peer(Duration::from_secs(10)), "no discovery");
        assert!(r.wait_for_peer(Duration::from_secs(10)), "no discovery");
        (e, r)
    });
    println!("{report}");
    assert_eq!(report.checks.len(), 18);
    report.assert_passed();
}

/// Round trip Rust → DDS → Rust → DDS → Rust on loopback: the emulator end
/// sends a command, the rig end answers it, the emulator end times it.
#[test]
fn ros2_round_trip_latency() {
    if !ros2_common::isolated("ros2_round_trip_latency") {
        return;
    }
    use catenary_bridges::{Link, RigCommand, RigMeasurement, StatusFlags};
    use std::time::Instant;
    const N: u64 = 5_000;
    let cfg = config("/latency");
    let emulator_node = Ros2Node::emulator(&cfg).unwrap();
    let rig_node = Ros2Node::rig(&cfg).unwrap();
    let mut emulator = emulator_node.emulator_link(0).unwrap();
    let mut rig = rig_node.rig_link(0).unwrap();
    // Both open before the first command, so none is discarded by an end
    // that is still opening.
    emulator.open().unwrap();
    rig.open().unwrap();
    let done = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let rig_done = std::sync::Arc::clone(&done);
    // The rig answers on its own thread, as a separate process would.
    let rig_thread = std::thread::spawn(move || {
        let mut answered = 0;
        while !rig_done.load(std::sync::atomic::Ordering::Acquire) {
            if let Some(c) = rig.poll().message() {
                let m = RigMeasurement {
                    seq: c.seq,
                    timestamp_ns: c.timestamp_ns,
                    status: StatusFlags::VALID,
                    contact_force_n: 120.0,
                    ..RigMeasurement::default()
                };
                rig.send(&m).unwrap();
                answered += 1;
            } else {
                std::hint::spin_loop();
            }
        }
        answered
    });
    let mut rtt_us = Vec::with_capacity(N as usize);
    let mut lost = 0;
    for seq in 1..=N {
        let start = Instant::now();
        emulator
            .send(&RigCommand {
                seq,
                status: StatusFlags::VALID,
                cw_height_m: 5.3,
                ..RigCommand::default()
            })
            .unwrap();
        loop {
            if let Some(m) = emulator.poll().message() {
                assert_eq!(m.seq, seq);
                rtt_us.push(start.elapsed().as_secs_f64() * 1e6);
                break;
            }
            if start.elapsed() > Duration::from_millis(500) {
                lost += 1;
                break;
            }
            std::hint::spin_loop();
        }
    }
    done.store(true, std::sync::atomic::Ordering::Release);
    let answered = rig_thread.join().unwrap();
    rtt_us.sort_by(f64::total_cmp);
    let p = |q| ros2_common::percentile(&rtt_us, q);
    println!(
        "round trip Rust -> DDS -> Rust -> DDS -> Rust, {} samples: p50 {:.0} us, p99 {:.0} us, \
         p99.9 {:.0} us, max {:.0} us (cargo test -p catenary-bridges --features ros2 --test \
         ros2_conformance ros2_round_trip_latency -- --nocapture)",
        rtt_us.len(),
        p(50.0),
        p(99.0),
        p(99.9),
        rtt_us.last().copied().unwrap_or(f64::NAN)
    );
    assert_eq!(answered, N);
    assert_eq!(lost, 0, "round trips without an answer");
    assert_eq!(emulator.stats().received, N);
}

/// A peer publishing another structure under our type name (here: only a
/// sequence number) is counted, never delivered, never a crash.
#[test]
fn undecodable_samples_are_counted() {
    if !ros2_common::isolated("undecodable_samples_are_counted") {
        return;
    }
    use catenary_bridges::Link;
    use ros2_client::{
        Context, MessageTypeName, Name, NodeName, NodeOptions, QosProfile,
        dds::rustdds::DomainParticipantBuilder, qos::History,
    };
    use std::time::Instant;

    #[derive(Debug, serde::Serialize)]
    struct Short {
        seq: u64,
    }
    let cfg = config("/rogue");
    let node = Ros2Node::emulator(&cfg).unwrap();
    let mut link = node.emulator_link(0).unwrap();
    let dp = DomainParticipantBuilder::new(0)
        .with_only_networks([std::net::Ipv4Addr::LOCALHOST])
        .build()
        .unwrap();
    let ctx = Context::from_domain_participant(dp).unwrap();
    let mut rogue = ctx
        .new_node(
            NodeName::new("/rogue", "rogue").unwrap(),
            NodeOptions::new()
                .enable_rosout(false)
                .start_parameter_services(false),
        )
        .unwrap();
    let qos = QosProfile::subscription_default()
        .reliability_best_effort()
        .history(History::KeepLast { depth: 5 });
    let topic = rogue
        .create_topic(
            &Name::parse("/rogue/pantograph_0/measurement").unwrap(),
            MessageTypeName::new("catenary_msgs", "RigMeasurement"),
            &qos,
        )
        .unwrap();
    let publisher = rogue.create_publisher::<Short>(&topic, Some(qos)).unwrap();
    // The rogue has no subscription to our commands: open waits out its
    // peer timeout, then opens anyway.
    link.open().unwrap();
    let start = Instant::now();
    let mut seq = 0;
    while link.counts().undecodable < 10 && start.elapsed() < Duration::from_secs(10) {
        seq += 1;
        publisher.publish(Short { seq }).unwrap();
        std::thread::sleep(Duration::from_millis(2));
        assert!(link.poll().is_empty(), "a short sample was delivered");
    }
    let (counts, stats) = (link.counts(), link.stats());
    println!("after {seq} short samples: {counts:?}, {stats:?}");
    assert!(counts.undecodable >= 10, "{counts:?}");
    assert_eq!(stats.rejected.wrong_length, counts.undecodable);
    assert_eq!(stats.received, 0);
}
