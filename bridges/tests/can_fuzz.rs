//! Fuzzing the CAN decoder and the socketcand line parser with proptest:
//! arbitrary and mutated inputs never panic, and what is accepted is sane.
//!
//! Cases per test: `CAN_FUZZ_CASES` (default 250 000; 4 tests, so 10⁶ in
//! the test suite, as the transports issue asks). A quick run:
//! `CAN_FUZZ_CASES=25000 cargo test -p catenary-bridges --features can --test can_fuzz`.
#![cfg(feature = "can")]

use catenary_bridges::can::socketcand::line::{self, Element};
use catenary_bridges::can::socketcand::parse_stream;
use catenary_bridges::can::{CanFrame, CanMessage, Decoder, FD_LENGTHS, Profile, Step, layout};
use catenary_bridges::{CommandMode, RigCommand, RigMeasurement, StatusFlags};
use proptest::prelude::*;

fn cases() -> u32 {
    std::env::var("CAN_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(250_000)
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: cases(),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Identifiers near ours (every base, channels 0–3) and anywhere else.
fn id() -> impl Strategy<Value = u32> {
    let bases = [
        layout::ID_HEARTBEAT_EMULATOR,
        layout::ID_HEARTBEAT_RIG,
        layout::ID_COMMAND,
        layout::ID_COMMAND_FD,
        layout::ID_MEASUREMENT_A,
        layout::ID_MEASUREMENT_B,
        layout::ID_MEASUREMENT_FD,
    ];
    prop_oneof![
        3 => (prop::sample::select(bases.to_vec()), 0u32..4).prop_map(|(b, c)| b + c),
        1 => 0u32..0x800,
    ]
}

fn frame() -> impl Strategy<Value = CanFrame> {
    (
        id(),
        any::<bool>(),
        any::<bool>(),
        prop::sample::select(FD_LENGTHS.to_vec()),
        prop::collection::vec(any::<u8>(), 64),
    )
        .prop_map(|(id, ext, fd, len, data)| {
            let len = if fd { len } else { len.min(8) };
            CanFrame::new(id, ext, fd, &data[..len]).unwrap_or(CanFrame::EMPTY)
        })
}

fn sane_measurement(m: &RigMeasurement, ch: u32) -> bool {
    m.pantograph == ch
        && [
            m.contact_force_n,
            m.head_displacement_m,
            m.head_velocity_mps,
            m.actuator_position_m,
            m.actuator_acceleration_mps2,
        ]
        .iter()
        .all(|v| v.is_finite())
}

fn sane_command(c: &RigCommand, ch: u32) -> bool {
    c.pantograph == ch
        && [c.cw_height_m, c.cw_velocity_mps, c.contact_force_n]
            .iter()
            .all(|v| v.is_finite())
}

fn feed(frames: &[CanFrame], profile: Profile) {
    let mut dm = Decoder::<RigMeasurement>::new(profile, 1);
    let mut dc = Decoder::<RigCommand>::new(profile, 1);
    for f in frames {
        if let Step::Message(m) = dm.push(f, 0) {
            assert!(sane_measurement(&m, 1), "{m:?} from {f:?}");
        }
        if let Step::Message(c) = dc.push(f, 0) {
            assert!(sane_command(&c, 1), "{c:?} from {f:?}");
        }
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn decoder_survives_arbitrary_frames(frames in prop::collection::vec(frame(), 1..12), fd in any::<bool>()) {
        feed(&frames, if fd { Profile::Fd } else { Profile::Classic });
    }

    #[test]
    fn decoder_survives_mutated_valid_frames(
        seq in any::<u64>(), x in prop::array::uniform5(-1e3f64..1e3), fd in any::<bool>(),
        flips in prop::collection::vec((0usize..2, 0usize..512), 0..6), drop_half in any::<bool>(),
    ) {
        let p = if fd { Profile::Fd } else { Profile::Classic };
        let m = RigMeasurement {
            seq, status: StatusFlags::VALID, contact_force_n: x[0], head_displacement_m: x[1] * 1e-3,
            head_velocity_mps: x[2] * 1e-2, actuator_position_m: x[3] * 1e-3, actuator_acceleration_mps2: x[4] * 0.1,
            ..RigMeasurement::default()
        };
        let c = RigCommand { seq, mode: CommandMode::ContactForce, cw_height_m: 5.0 + x[0] * 1e-3, cw_velocity_mps: x[1] * 1e-3, contact_force_n: x[2] * 0.5, ..RigCommand::default() };
        let mut fs = [CanFrame::EMPTY; 2];
        let mut gc = [CanFrame::EMPTY; 1];
        let (n, _) = m.encode_can(p, 1, &mut fs);
        let mut tmp = [CanFrame::EMPTY; 2];
        c.encode_can(p, 1, &mut tmp);
        gc[0] = tmp[0];
        let mut all: Vec<CanFrame> = fs[..n].iter().chain(gc.iter()).copied().collect();
        if drop_half && all.len() > 2 {
            all.remove(0);
        }
        for (which, bit) in flips {
            let last = all.len() - 1;
            let f = &mut all[which.min(last)];
            let mut data = f.data().to_vec();
            if !data.is_empty() {
                let b = bit % (8 * data.len());
                data[b / 8] ^= 1 << (b % 8);
                *f = CanFrame::new(f.id, f.extended, f.fd, &data).unwrap_or(*f);
            }
        }
        feed(&all, p);
    }

    #[test]
    fn line_parser_survives_arbitrary_bytes(bytes in prop::collection::vec(prop_oneof![
        4 => prop::sample::select(b"<> sendframe0123456789abcdefABCDEF.\n\t".to_vec()),
        1 => any::<u8>(),
    ], 0..300), server in any::<bool>()) {
        let _ = line::parse(&bytes);
        let (frames, bad) = parse_stream(&bytes, server);
        prop_assert!(frames + bad <= bytes.len() as u64 + 1);
    }

    #[test]
    fn line_parser_reads_back_and_survives_mutations(f in frame(), unix_us in any::<u64>(), flips in prop::collection::vec((0usize..400, any::<u8>()), 0..4)) {
        let f = if f.len() > 8 { CanFrame::new(f.id, f.extended, true, f.data()).unwrap_or(f) } else { CanFrame::new(f.id, f.extended, false, f.data()).unwrap_or(f) };
        let mut send = Vec::new();
        line::format_send(&mut send, &f);
        let mut frm = Vec::new();
        line::format_frame(&mut frm, &f, unix_us);
        prop_assert_eq!(line::parse(&send), Ok(Element::Send(f)));
        prop_assert_eq!(line::parse(&frm), Ok(Element::Frame(f)));
        for (at, b) in flips {
            let i = at % send.len();
            send[i] = b;
            let j = at % frm.len();
            frm[j] = b;
        }
        let _ = line::parse(&send);
        let _ = line::parse(&frm);
        let mut both = send.clone();
        both.extend_from_slice(&frm);
        let _ = parse_stream(&both, true);
        let _ = parse_stream(&both, false);
    }
}
