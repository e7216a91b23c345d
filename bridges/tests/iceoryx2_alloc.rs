//! Allocations per cycle over iceoryx2: the counting allocator watches 10⁵
//! send/poll cycles on both ends once they are connected, with rejections,
//! back-pressure and empty polls included (own test binary).
//!
//! The receive side (`poll`, `poll_latest`, `stats`) allocates nothing.
//! The send side makes exactly one small heap allocation per `send`, inside
//! iceoryx2 0.10.0 itself: `Publisher::loan_uninit` wraps each loaned chunk
//! in a reference-counted shared state (`ChunkMutSharedState::new` →
//! `ArcThreadSafetyPolicy::new`, 104 bytes, freed when the sample is sent),
//! in both service flavours, and no loan API or QoS setting avoids it. The
//! test pins that number (at most one per send) so a regression shows, and
//! so does a fixed iceoryx2 (then tighten it to zero).
#![cfg(feature = "iceoryx2")]

#[path = "../../tests/common/counting.rs"]
mod counting;
mod iceoryx2_common;

use catenary_bridges::iceoryx2::{self, Iceoryx2Config};
use catenary_bridges::{Link, RigCommand, RigMeasurement, SendError, StatusFlags};

#[global_allocator]
static GLOBAL: counting::Counting = counting::Counting;

const CYCLES: u64 = 100_000;

#[test]
fn receive_side_never_allocates_send_side_at_most_once_per_send() {
    let mut config = Iceoryx2Config::with_prefix(&iceoryx2_common::unique_prefix("alloc"));
    config.buffer_size = 8;
    let mut emulator = iceoryx2::emulator_link(&config, 0).unwrap();
    let mut rig = iceoryx2::rig_link(&config, 0).unwrap();
    emulator.open().unwrap();
    rig.open().unwrap();
    let measurement = |seq: u64| RigMeasurement {
        seq,
        timestamp_ns: seq * 100_000,
        status: StatusFlags::VALID,
        contact_force_n: 120.0,
        ..RigMeasurement::default()
    };
    let command = |seq: u64| RigCommand {
        seq,
        status: StatusFlags::VALID,
        cw_height_m: 5.3,
        ..RigCommand::default()
    };
    // Connecting maps the peer's shared memory (set-up work, allocates):
    // one exchange each way before counting.
    rig.send(&measurement(1)).unwrap();
    emulator.send(&command(1)).unwrap();
    assert!(emulator.poll().message().is_some());
    assert!(rig.poll().message().is_some());

    let mut delivered = 0u64;
    let mut pressured = 0u64;
    let mut sends = 0u64;
    let mut send_allocations = 0u64;
    let mut receive_allocations = 0u64;
    for seq in 2..=CYCLES {
        let mut m = measurement(seq);
        if seq % 1000 == 0 {
            m.head_velocity_mps = f64::NAN; // rejected by the emulator end
        }
        let (n, ()) = counting::allocations_in(|| {
            rig.send(&m).unwrap();
            emulator.send(&command(seq)).unwrap();
        });
        send_allocations += n;
        sends += 2;
        let (n, got) = counting::allocations_in(|| {
            let mut got = if seq % 3 == 0 {
                u64::from(emulator.poll_latest().message().is_some())
            } else {
                u64::from(emulator.poll().message().is_some())
            };
            let _ = emulator.poll(); // empty
            got += u64::from(rig.poll().message().is_some());
            let _ = emulator.stats();
            let _ = rig.stats();
            got
        });
        receive_allocations += n;
        delivered += got;
    }
    // Back-pressure: the rig stops reading until its buffer is full.
    let (n, ()) = counting::allocations_in(|| {
        for seq in CYCLES + 1..CYCLES + 20 {
            if emulator.send(&command(seq)) == Err(SendError::BackPressure) {
                pressured += 1;
            }
        }
    });
    send_allocations += n;
    sends += 19;
    let (n, ()) = counting::allocations_in(|| while rig.poll().message().is_some() {});
    receive_allocations += n;
    println!("{sends} sends: {send_allocations} allocations; receive side: {receive_allocations}");
    assert_eq!(receive_allocations, 0, "allocations on the receive side");
    assert!(
        send_allocations <= sends,
        "{send_allocations} allocations in {sends} sends (iceoryx2 0.10.0 makes one per loan)"
    );
    let (e, r) = (emulator.stats(), rig.stats());
    assert_eq!(e.rejected.non_finite, CYCLES / 1000);
    assert_eq!(delivered, 2 * (CYCLES - 1) - CYCLES / 1000);
    assert_eq!(pressured, 19 - 8);
    assert_eq!(r.received, CYCLES - 1 + 1 + 8);
    assert_eq!(r.dropped + e.duplicates + r.duplicates, 0);
}
