//! The CAN codec: quantisation, clipping, reserved values, reassembly,
//! counter unwrapping, bad frames; and the DBC file against the layouts.
#![cfg(feature = "can")]

mod can_common;

use catenary_bridges::can::{CanDecodeError, CanFrame, CanMessage, Decoder, Profile, Step, layout};
use catenary_bridges::{CommandMode, RigCommand, RigMeasurement, StatusFlags};

fn meas() -> RigMeasurement {
    RigMeasurement {
        seq: 200,
        timestamp_ns: 0,
        status: StatusFlags::VALID,
        pantograph: 0,
        contact_force_n: 123.456,
        head_displacement_m: -0.123_45,
        head_velocity_mps: 1.234_56,
        actuator_position_m: 0.054_321,
        actuator_acceleration_mps2: -42.42,
    }
}

fn frames<M: CanMessage>(m: &M, p: Profile, ch: u32) -> Vec<CanFrame> {
    let mut out = [CanFrame::EMPTY; 2];
    let (n, _) = m.encode_can(p, ch, &mut out);
    out[..n].to_vec()
}

fn decode_all<M: CanMessage>(d: &mut Decoder<M>, fs: &[CanFrame]) -> Vec<Step<M>> {
    fs.iter().map(|f| d.push(f, 77)).collect()
}

#[test]
fn dbc_file_matches_the_layouts() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/can/catenary.dbc");
    let want = can_common::dbc::dbc();
    if std::env::var_os("CATENARY_WRITE_DBC").is_some() {
        std::fs::write(path, &want).expect("write DBC");
        // Comparing the file with what was just written could not fail: say so instead.
        panic!("rewrote {path} from the Rust layouts; run again without CATENARY_WRITE_DBC");
    }
    let have = std::fs::read_to_string(path).expect("configs/can/catenary.dbc");
    assert_eq!(
        have, want,
        "{path} differs from the Rust layouts (CATENARY_WRITE_DBC=1 rewrites it)"
    );
}

#[test]
fn measurement_round_trips_within_half_a_resolution() {
    for (p, res) in [
        (Profile::Classic, [0.02, 2e-5, 2e-4, 1e-6, 5e-3]),
        (Profile::Fd, [1e-4, 1e-6, 1e-6, 1e-6, 1e-4]),
    ] {
        let m = meas();
        let fs = frames(&m, p, 3);
        let mut d = Decoder::<RigMeasurement>::new(p, 3);
        let steps = decode_all(&mut d, &fs);
        let Some(Step::Message(r)) = steps.last().copied() else {
            panic!("{steps:?}")
        };
        assert_eq!(
            (r.seq, r.timestamp_ns, r.pantograph, r.status),
            (200, 77, 3, StatusFlags::VALID)
        );
        let got = [
            r.contact_force_n,
            r.head_displacement_m,
            r.head_velocity_mps,
            r.actuator_position_m,
            r.actuator_acceleration_mps2,
        ];
        let want = [
            m.contact_force_n,
            m.head_displacement_m,
            m.head_velocity_mps,
            m.actuator_position_m,
            m.actuator_acceleration_mps2,
        ];
        for i in 0..5 {
            assert!(
                (got[i] - want[i]).abs() <= res[i] / 2.0 + 1e-12,
                "{p:?} field {i}: {} vs {}",
                got[i],
                want[i]
            );
        }
    }
}

#[test]
fn command_round_trips_and_ids_follow_the_channel() {
    let c = RigCommand {
        seq: 5,
        status: StatusFlags::VALID | StatusFlags::NOT_READY,
        mode: CommandMode::ContactForce,
        cw_height_m: 5.612_34,
        cw_velocity_mps: -0.4321,
        contact_force_n: 140.01,
        ..RigCommand::default()
    };
    for (p, id) in [
        (Profile::Classic, layout::ID_COMMAND + 7),
        (Profile::Fd, layout::ID_COMMAND_FD + 7),
    ] {
        let fs = frames(&c, p, 7);
        assert_eq!((fs.len(), fs[0].id), (1, id));
        let mut d = Decoder::<RigCommand>::new(p, 7);
        let Step::Message(r) = d.push(&fs[0], 1) else {
            panic!()
        };
        assert_eq!((r.mode, r.status, r.seq), (c.mode, c.status, 5));
        assert!((r.cw_height_m - c.cw_height_m).abs() <= 0.5e-5 + 1e-12);
        assert!((r.cw_velocity_mps - c.cw_velocity_mps).abs() <= 1e-3 + 1e-12);
        assert!((r.contact_force_n - c.contact_force_n).abs() <= 0.025 + 1e-12);
    }
}

#[test]
fn out_of_range_values_are_clipped_and_flagged_and_nan_is_rejected() {
    let mut m = meas();
    m.contact_force_n = 5000.0;
    m.actuator_acceleration_mps2 = -1e6;
    let mut out = [CanFrame::EMPTY; 2];
    let (_, clipped) = m.encode_can(Profile::Classic, 0, &mut out);
    assert!(clipped);
    let mut d = Decoder::<RigMeasurement>::new(Profile::Classic, 0);
    let steps = decode_all(&mut d, &out);
    let Some(Step::Message(r)) = steps.last().copied() else {
        panic!("{steps:?}")
    };
    assert!(r.status.contains(StatusFlags::SATURATED));
    assert!(
        (r.contact_force_n - 655.34).abs() < 1e-9,
        "{}",
        r.contact_force_n
    );
    assert!((r.actuator_acceleration_mps2 + 163.835).abs() < 1e-9);

    m = meas();
    m.head_velocity_mps = f64::NAN;
    let fs = frames(&m, Profile::Classic, 0);
    let steps = decode_all(&mut d, &fs);
    assert_eq!(
        steps[0],
        Step::Rejected(CanDecodeError::NonFinite {
            signal: "HeadVelocity"
        })
    );
    assert_eq!(
        steps[1],
        Step::Pending,
        "the other half waits, then is orphaned"
    );
}

#[test]
fn halves_pair_only_on_equal_counters_in_either_order() {
    let mut d = Decoder::<RigMeasurement>::new(Profile::Classic, 0);
    let mut a = meas();
    a.seq = 10;
    let mut b = meas();
    b.seq = 11;
    let (fa, fb) = (
        frames(&a, Profile::Classic, 0),
        frames(&b, Profile::Classic, 0),
    );
    assert_eq!(d.push(&fa[1], 0), Step::Pending); // B half of 10 first
    assert!(matches!(d.push(&fa[0], 0), Step::Message(m) if m.seq == 10));
    assert_eq!(d.push(&fb[0], 0), Step::Pending);
    let mut c = meas();
    c.seq = 12;
    let fc = frames(&c, Profile::Classic, 0);
    assert_eq!(
        d.push(&fc[1], 0),
        Step::Orphaned,
        "11's A half is dropped, 12's B held"
    );
    assert!(matches!(d.push(&fc[0], 0), Step::Message(m) if m.seq == 12));
}

#[test]
fn counter_unwraps_past_the_8_bit_wrap() {
    let mut d = Decoder::<RigCommand>::new(Profile::Classic, 0);
    let mut seqs = Vec::new();
    for seq in 250u64..262 {
        let c = RigCommand {
            seq,
            mode: CommandMode::CwHeight,
            cw_height_m: 5.0,
            ..RigCommand::default()
        };
        if let Step::Message(m) = d.push(&frames(&c, Profile::Classic, 0)[0], 0) {
            seqs.push(m.seq);
        }
    }
    assert_eq!(seqs, (250..262).collect::<Vec<_>>());
}

#[test]
fn bad_frames_are_rejected_with_a_reason() {
    let mut d = Decoder::<RigCommand>::new(Profile::Classic, 2);
    let ok = frames(
        &RigCommand {
            mode: CommandMode::CwHeight,
            cw_height_m: 5.0,
            ..RigCommand::default()
        },
        Profile::Classic,
        2,
    )[0];
    let short = CanFrame::new(ok.id, false, false, &ok.data()[..7]).unwrap();
    assert_eq!(
        d.push(&short, 0),
        Step::Rejected(CanDecodeError::WrongLength {
            id: ok.id,
            expected: 8,
            actual: 7
        })
    );
    let other = CanFrame::new(ok.id + 1, false, false, ok.data()).unwrap();
    assert_eq!(
        d.push(&other, 0),
        Step::Rejected(CanDecodeError::UnknownId { id: ok.id + 1 })
    );
    let ext = CanFrame::new(ok.id, true, false, ok.data()).unwrap();
    assert_eq!(
        d.push(&ext, 0),
        Step::Rejected(CanDecodeError::UnknownId { id: ok.id })
    );
    let fd = CanFrame::new(ok.id, false, true, ok.data()).unwrap();
    assert_eq!(
        d.push(&fd, 0),
        Step::Rejected(CanDecodeError::WrongFrameType {
            id: ok.id,
            fd: true
        })
    );
    let mut data = [0u8; 8];
    data.copy_from_slice(ok.data());
    data[2] &= !0b11; // mode 0
    let bad_mode = CanFrame::new(ok.id, false, false, &data).unwrap();
    assert_eq!(
        d.push(&bad_mode, 0),
        Step::Rejected(CanDecodeError::UnknownMode { found: 0 })
    );
    let hb = catenary_bridges::can::encode_heartbeat(true, 2, 9, true);
    assert_eq!(d.push(&hb, 0), Step::Heartbeat { estop: true });
}
