//! Zero allocations per cycle on the ROS 2 link: 10⁴ send/poll cycles on
//! both ends through DDS, measured on the cycle's thread (the DDS threads
//! allocate freely: that is what they are for), inside a loopback-only
//! network namespace.

#![cfg(feature = "ros2")]

#[path = "../../tests/common/counting.rs"]
mod counting;
mod ros2_common;

use std::time::{Duration, Instant};

use catenary_bridges::ros2::{Ros2Config, Ros2Node};
use catenary_bridges::{Link, RigCommand, RigMeasurement, StatusFlags};

#[global_allocator]
static GLOBAL: counting::Counting = counting::Counting;

const CYCLES: u64 = 10_000;

#[test]
fn counter_sees_allocations() {
    let (n, _) = counting::allocations_in(|| std::hint::black_box(Vec::<u8>::with_capacity(8)));
    assert!(n >= 1, "the counting allocator is not counting");
}

#[test]
fn ros2_cycle_does_not_allocate() {
    if !ros2_common::isolated("ros2_cycle_does_not_allocate") {
        return;
    }
    let cfg = Ros2Config::with_namespace("/alloc");
    let emulator_node = Ros2Node::emulator(&cfg).unwrap();
    let rig_node = Ros2Node::rig(&cfg).unwrap();
    let mut emulator = emulator_node.emulator_link(0).unwrap();
    let mut rig = rig_node.rig_link(0).unwrap();
    emulator.open().unwrap();
    rig.open().unwrap();
    let mut delivered = 0u64;
    let (n, ()) = counting::allocations_in(|| {
        for seq in 1..=CYCLES {
            let c = RigCommand {
                seq,
                status: StatusFlags::VALID,
                cw_height_m: 5.3,
                ..RigCommand::default()
            };
            let _ = emulator.send(&c);
            // Wait (bounded) for the command to go through DDS and back, so
            // that every path, including delivery, is exercised.
            let start = Instant::now();
            while start.elapsed() < Duration::from_millis(100) {
                if let Some(c) = rig.poll().message() {
                    let m = RigMeasurement {
                        seq: c.seq,
                        status: StatusFlags::VALID,
                        contact_force_n: 120.0,
                        ..RigMeasurement::default()
                    };
                    let _ = rig.send(&m);
                    break;
                }
            }
            let start = Instant::now();
            while start.elapsed() < Duration::from_millis(100) {
                if emulator.poll_latest().message().is_some() {
                    delivered += 1;
                    break;
                }
            }
            std::hint::black_box((emulator.stats(), rig.stats(), emulator.counts()));
        }
    });
    println!(
        "{CYCLES} cycles, {delivered} round trips completed, {n} allocations on the cycle's thread"
    );
    assert!(delivered > CYCLES * 9 / 10, "only {delivered} round trips");
    assert_eq!(n, 0, "the cycle allocated");
}
