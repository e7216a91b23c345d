//! Zero allocations per cycle: a counting global allocator (own test
//! binary) watches 10⁵ send/poll cycles on both ends, faults included.

use catenary_bridges::loopback::{self, FaultConfig, FaultSpec};
use catenary_bridges::{Link, RigCommand, RigMeasurement, SequenceTracker, StatusFlags};

#[path = "../../tests/common/counting.rs"]
mod counting;

#[global_allocator]
static GLOBAL: counting::Counting = counting::Counting;

/// Counts allocations and frees made by `f` on this thread.
fn allocations_in(f: impl FnOnce()) -> u64 {
    let ((allocations, frees), ()) = counting::heap_calls_in(f);
    allocations + frees
}

const CYCLES: u64 = 100_000;

fn cycles(faults: FaultConfig) -> u64 {
    let (mut emulator, mut rig) = loopback::pair(16, faults).unwrap();
    emulator.open().unwrap();
    rig.open().unwrap();
    let mut sink = 0.0;
    let n = allocations_in(|| {
        for seq in 1..=CYCLES {
            let m = RigMeasurement {
                seq,
                timestamp_ns: seq * 100_000,
                status: StatusFlags::VALID,
                contact_force_n: 120.0,
                ..RigMeasurement::default()
            };
            let _ = rig.send(&m);
            if let Some(m) = emulator.poll().message() {
                sink += m.contact_force_n;
            }
            let c = RigCommand {
                seq,
                cw_height_m: 5.3,
                ..RigCommand::default()
            };
            let _ = emulator.send(&c);
            // Every 100th cycle the rig skips reading: back-pressure path.
            if seq % 100 != 0 {
                if let Some(c) = rig.poll_latest().message() {
                    sink += c.cw_height_m;
                }
            }
            sink += (emulator.stats().received + rig.stats().sent) as f64 * 0.0;
            sink += (emulator.injected().dropped + rig.injected().corrupted) as f64 * 0.0;
        }
    });
    assert!(sink > 0.0);
    n
}

#[test]
fn counter_sees_allocations() {
    let n = allocations_in(|| {
        std::hint::black_box(Vec::<u8>::with_capacity(8));
    });
    assert!(n >= 1, "the counting allocator is not counting");
}

#[test]
fn no_allocation_per_cycle() {
    assert_eq!(cycles(FaultConfig::NONE), 0, "perfect link allocated");
    let spec = FaultSpec {
        drop_probability: 0.05,
        non_finite_probability: 0.05,
        corrupt_probability: 0.05,
        reorder_probability: 0.05,
        duplicate_probability: 0.05,
        delay_messages: 4,
    };
    assert_eq!(
        cycles(FaultConfig::symmetric(3, spec)),
        0,
        "faulty link allocated"
    );
    let garbage = [0xA5u8; 72];
    let mut t = SequenceTracker::new();
    let n = allocations_in(|| {
        for seq in 0..CYCLES {
            let _ = RigMeasurement::decode(&garbage);
            let _ = RigCommand::decode(&garbage[..64]);
            let _ = t.observe(seq ^ 3);
        }
    });
    assert_eq!(n, 0, "decoding or tracking allocated");
}
