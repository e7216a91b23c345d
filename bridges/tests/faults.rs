//! One test per fault class: injected, detected and counted at the receiver.

use catenary_bridges::loopback::{self, EmulatorEnd, FaultConfig, FaultSpec, RigEnd};
use catenary_bridges::{Link, LinkStats, Poll, RigCommand, RigMeasurement, SeqClass, StatusFlags};

const CYCLES: u64 = 10_000;

fn command(seq: u64) -> RigCommand {
    RigCommand {
        seq,
        timestamp_ns: seq * 100_000,
        status: StatusFlags::VALID,
        cw_height_m: 5.0 + seq as f64 * 1e-6,
        ..RigCommand::default()
    }
}

fn measurement(seq: u64) -> RigMeasurement {
    RigMeasurement {
        seq,
        timestamp_ns: seq * 100_000,
        status: StatusFlags::VALID,
        contact_force_n: 100.0 + seq as f64 * 1e-3,
        ..RigMeasurement::default()
    }
}

fn open_pair(to_rig: FaultSpec, to_emulator: FaultSpec) -> (EmulatorEnd, RigEnd) {
    let faults = FaultConfig {
        seed: 42,
        to_rig,
        to_emulator,
    };
    let (mut e, mut r) = loopback::pair(64, faults).unwrap();
    e.open().unwrap();
    r.open().unwrap();
    (e, r)
}

/// Lock-step commands emulator → rig, then one clean message so trailing
/// faults are seen. Checks every delivered message is fresh and intact.
fn run_commands(e: &mut EmulatorEnd, r: &mut RigEnd) -> LinkStats {
    let mut last = 0;
    let mut step = |e: &mut EmulatorEnd, r: &mut RigEnd, seq: u64| {
        e.send(&command(seq)).unwrap();
        if let Poll::Ready(got) = r.poll() {
            assert!(got.class.is_fresh());
            assert!(got.msg.seq > last, "{} after {last}", got.msg.seq);
            assert_eq!(got.msg, command(got.msg.seq), "delivered message altered");
            last = got.msg.seq;
        }
    };
    for seq in 1..=CYCLES {
        step(e, r, seq);
    }
    e.set_faults(FaultSpec::NONE).unwrap();
    for seq in CYCLES + 1..=CYCLES + 40 {
        step(e, r, seq);
    }
    while r.poll().message().is_some() {}
    r.stats()
}

fn only(spec: FaultSpec) -> (EmulatorEnd, RigEnd) {
    open_pair(spec, FaultSpec::NONE)
}

#[test]
fn drop_is_detected_as_gaps() {
    let (mut e, mut r) = only(FaultSpec {
        drop_probability: 0.05,
        ..FaultSpec::NONE
    });
    let s = run_commands(&mut e, &mut r);
    let injected = e.injected().dropped;
    assert!(injected > 300, "{injected}");
    assert_eq!(s.dropped, injected);
    assert!(s.gaps > 0 && s.gaps <= injected);
    assert_eq!(s.received + injected, e.stats().sent);
    assert_eq!(s.rejected.total() + s.duplicates + s.out_of_order, 0);
}

#[test]
fn duplicate_is_detected_and_discarded() {
    let (mut e, mut r) = only(FaultSpec {
        duplicate_probability: 0.05,
        ..FaultSpec::NONE
    });
    let s = run_commands(&mut e, &mut r);
    let injected = e.injected().duplicated;
    assert!(injected > 300, "{injected}");
    assert_eq!(s.duplicates, injected);
    assert_eq!(s.received, e.stats().sent);
    assert_eq!(s.dropped + s.out_of_order + s.rejected.total(), 0);
}

#[test]
fn reorder_is_detected_as_out_of_order() {
    let (mut e, mut r) = only(FaultSpec {
        reorder_probability: 0.05,
        ..FaultSpec::NONE
    });
    let s = run_commands(&mut e, &mut r);
    let injected = e.injected().reordered;
    assert!(injected > 300, "{injected}");
    assert_eq!(s.out_of_order, injected);
    assert_eq!(s.gaps, injected, "each swap first shows as a gap of one");
    assert_eq!(s.dropped, 0, "late arrivals fill the gaps");
    assert_eq!(s.received + injected, e.stats().sent);
}

#[test]
fn corruption_is_rejected_by_crc() {
    let (mut e, mut r) = only(FaultSpec {
        corrupt_probability: 0.05,
        ..FaultSpec::NONE
    });
    let s = run_commands(&mut e, &mut r);
    let injected = e.injected().corrupted;
    assert!(injected > 300, "{injected}");
    assert_eq!(s.rejected.bad_crc, injected);
    assert_eq!(s.rejected.total(), injected, "only the CRC catches it");
    assert_eq!(s.dropped, injected);
    assert_eq!(s.received + injected, e.stats().sent);
}

#[test]
fn non_finite_is_rejected_by_finiteness_check() {
    let (mut e, mut r) = only(FaultSpec {
        non_finite_probability: 0.05,
        ..FaultSpec::NONE
    });
    let s = run_commands(&mut e, &mut r);
    let injected = e.injected().non_finite;
    assert!(injected > 300, "{injected}");
    assert_eq!(s.rejected.non_finite, injected);
    assert_eq!(s.rejected.bad_crc, 0, "CRC was recomputed");
    assert_eq!(s.received + injected, e.stats().sent);
}

#[test]
fn delay_is_seen_as_initial_staleness_and_constant_lag() {
    const DELAY: u64 = 5;
    let (mut e, mut r) = only(FaultSpec {
        delay_messages: DELAY as u32,
        ..FaultSpec::NONE
    });
    for seq in 1..=1_000 {
        e.send(&command(seq)).unwrap();
        match r.poll() {
            Poll::Ready(got) => {
                assert!(seq > DELAY);
                assert_eq!(got.msg.seq, seq - DELAY, "lag is exactly {DELAY} messages");
                let want = if seq == DELAY + 1 {
                    SeqClass::First
                } else {
                    SeqClass::InOrder
                };
                assert_eq!(got.class, want);
            }
            Poll::Empty { silent_cycles, .. } => {
                assert!(seq <= DELAY);
                assert_eq!(silent_cycles, seq);
            }
            Poll::Closed => panic!("closed"),
        }
    }
    let s = r.stats();
    assert_eq!(e.injected().delayed, 1_000);
    assert_eq!(s.silent_cycles, DELAY);
    assert_eq!(s.stale_cycles, DELAY - 2, "default staleness is 3 cycles");
    assert_eq!(s.received, 1_000 - DELAY);
}

#[test]
fn measurement_direction_faults_are_detected_by_the_emulator() {
    let (mut e, mut r) = open_pair(
        FaultSpec::NONE,
        FaultSpec {
            corrupt_probability: 0.05,
            non_finite_probability: 0.05,
            ..FaultSpec::NONE
        },
    );
    for seq in 1..=CYCLES {
        r.send(&measurement(seq)).unwrap();
        if let Some(m) = e.poll().message() {
            assert_eq!(m, measurement(m.seq));
        }
    }
    let (s, inj) = (e.stats(), r.injected());
    assert!(inj.corrupted > 300 && inj.non_finite > 300, "{inj:?}");
    // A frame both poisoned and corrupted fails the CRC first.
    assert_eq!(
        s.rejected.total(),
        s.rejected.bad_crc + s.rejected.non_finite
    );
    assert_eq!(s.rejected.bad_crc, inj.corrupted);
    assert!(s.rejected.non_finite <= inj.non_finite);
    assert_eq!(s.received + s.rejected.total(), r.stats().sent);
    assert_eq!(
        e.injected(),
        Default::default(),
        "other direction untouched"
    );
}

#[test]
fn overflow_of_extra_frames_is_counted() {
    let faults = FaultConfig {
        seed: 1,
        to_rig: FaultSpec {
            duplicate_probability: 1.0,
            ..FaultSpec::NONE
        },
        to_emulator: FaultSpec::NONE,
    };
    let (mut e, mut r) = loopback::pair(1, faults).unwrap();
    e.open().unwrap();
    r.open().unwrap();
    e.send(&command(1)).unwrap();
    assert_eq!(e.injected().overflow, 1);
    assert_eq!(
        e.send(&command(2)),
        Err(catenary_bridges::SendError::BackPressure)
    );
    assert_eq!(r.poll().message(), Some(command(1)));
}

#[test]
fn all_faults_together_are_deterministic_per_seed() {
    let spec = FaultSpec {
        drop_probability: 0.02,
        non_finite_probability: 0.02,
        corrupt_probability: 0.02,
        reorder_probability: 0.02,
        duplicate_probability: 0.02,
        delay_messages: 3,
    };
    let run = |seed| {
        let (mut e, mut r) = loopback::pair(64, FaultConfig::symmetric(seed, spec)).unwrap();
        e.open().unwrap();
        r.open().unwrap();
        let s = run_commands(&mut e, &mut r);
        (s, e.injected())
    };
    let (a, b, c) = (run(9), run(9), run(10));
    assert_eq!(a, b);
    assert_ne!(a, c);
    let (s, inj) = a;
    assert!(inj.dropped > 0 && inj.reordered > 0 && inj.duplicated > 0);
    assert!(s.rejected.bad_crc > 0 && s.rejected.non_finite > 0);
    assert!(s.duplicates > 0 && s.out_of_order > 0 && s.dropped > 0);
}

#[test]
fn invalid_configurations_are_refused() {
    assert!(loopback::pair(0, FaultConfig::NONE).is_err());
    let bad = |spec| loopback::pair(4, FaultConfig::symmetric(0, spec)).is_err();
    assert!(bad(FaultSpec {
        drop_probability: 1.5,
        ..FaultSpec::NONE
    }));
    assert!(bad(FaultSpec {
        corrupt_probability: f64::NAN,
        ..FaultSpec::NONE
    }));
    assert!(bad(FaultSpec {
        delay_messages: loopback::MAX_DELAY_MESSAGES as u32 + 1,
        ..FaultSpec::NONE
    }));
}
