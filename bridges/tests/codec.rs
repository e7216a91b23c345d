//! Wire encoding: layout, every decode error, and proptest fuzzing.
//!
//! The proptests run 10⁴ cases each by default. For 10⁶:
//! `PROPTEST_CASES=1000000 cargo test -p catenary-bridges --test codec`
//! (about a minute on two cores; the test profile is optimised).

use catenary_bridges::wire::{self, HEADER_LEN, WIRE_VERSION};
use catenary_bridges::{
    CommandMode, DecodeError, RigCommand, RigMeasurement, StatusFlags, Wire, crc32c,
};
use proptest::prelude::*;

fn measurement() -> RigMeasurement {
    RigMeasurement {
        seq: 7,
        timestamp_ns: 1_000_000,
        status: StatusFlags::VALID | StatusFlags::SATURATED,
        pantograph: 1,
        head_displacement_m: 0.01,
        head_velocity_mps: -0.2,
        contact_force_n: 150.0,
        actuator_position_m: 0.02,
        actuator_acceleration_mps2: 3.0,
    }
}

fn command() -> RigCommand {
    RigCommand {
        seq: 9,
        timestamp_ns: 2_000_000,
        status: StatusFlags::VALID,
        pantograph: 0,
        mode: CommandMode::ContactForce,
        cw_height_m: 5.3,
        cw_velocity_mps: 0.1,
        contact_force_n: 120.0,
    }
}

#[test]
fn sizes_are_fixed() {
    assert_eq!(RigMeasurement::WIRE_SIZE, 72);
    assert_eq!(RigCommand::WIRE_SIZE, 64);
    assert_eq!(size_of::<RigMeasurement>(), 64);
    assert_eq!(size_of::<RigCommand>(), 56);
    assert_eq!(size_of::<StatusFlags>(), 4);
}

#[test]
fn header_and_little_endian_layout() {
    let m = measurement();
    let f = m.encode();
    assert_eq!(
        &f[..HEADER_LEN],
        &[WIRE_VERSION, RigMeasurement::KIND, 0, 0]
    );
    assert_eq!(&f[4..12], &7u64.to_le_bytes());
    assert_eq!(&f[12..20], &1_000_000u64.to_le_bytes());
    assert_eq!(&f[20..24], &m.status.bits().to_le_bytes());
    assert_eq!(&f[24..28], &1u32.to_le_bytes());
    assert_eq!(&f[68..], &crc32c(&f[..68]).to_le_bytes());
    let c = command().encode();
    assert_eq!(&c[..4], &[WIRE_VERSION, RigCommand::KIND, 0, 0]);
    assert_eq!(&c[28..32], &2u32.to_le_bytes());
}

#[test]
fn float_field_offsets_match_the_encoding() {
    let m = measurement();
    let f = m.encode();
    let values = [
        m.head_displacement_m,
        m.head_velocity_mps,
        m.contact_force_n,
        m.actuator_position_m,
        m.actuator_acceleration_mps2,
    ];
    for (&(_, at), v) in RigMeasurement::FLOAT_FIELDS.iter().zip(values) {
        assert_eq!(&f[at..at + 8], &v.to_le_bytes());
    }
    let c = command();
    let f = c.encode();
    let values = [c.cw_height_m, c.cw_velocity_mps, c.contact_force_n];
    for (&(_, at), v) in RigCommand::FLOAT_FIELDS.iter().zip(values) {
        assert_eq!(&f[at..at + 8], &v.to_le_bytes());
    }
}

#[test]
fn every_decode_error() {
    let good = measurement().encode();
    assert_eq!(RigMeasurement::decode(&good), Ok(measurement()));
    assert_eq!(
        RigMeasurement::decode(&good[..71]),
        Err(DecodeError::WrongLength {
            expected: 72,
            actual: 71
        })
    );
    let mut bad = good;
    bad[30] ^= 0x10;
    assert!(matches!(
        RigMeasurement::decode(&bad),
        Err(DecodeError::BadCrc { .. })
    ));
    let mut bad = good;
    bad[0] = 9;
    wire::reseal(&mut bad);
    assert_eq!(
        RigMeasurement::decode(&bad),
        Err(DecodeError::BadVersion { found: 9 })
    );
    let cmd = command().encode();
    let mut as_measurement = [0u8; 72];
    as_measurement[..64].copy_from_slice(&cmd);
    wire::reseal(&mut as_measurement);
    assert!(matches!(
        RigMeasurement::decode(&as_measurement),
        Err(DecodeError::WrongKind {
            expected: 1,
            found: 2
        })
    ));
    let mut bad = command();
    bad.cw_velocity_mps = f64::NEG_INFINITY;
    assert_eq!(
        RigCommand::decode(&bad.encode()),
        Err(DecodeError::NonFinite {
            field: "cw_velocity_mps"
        })
    );
    let mut bad = cmd;
    bad[28..32].copy_from_slice(&0u32.to_le_bytes());
    wire::reseal(&mut bad);
    assert_eq!(
        RigCommand::decode(&bad),
        Err(DecodeError::UnknownMode { found: 0 })
    );
    // Unknown status bits survive.
    let mut m = measurement();
    m.status = StatusFlags::from_bits_retain(0x8000_0001);
    assert_eq!(RigMeasurement::decode(&m.encode()), Ok(m));
}

/// Cases per proptest: 10⁴ unless `PROPTEST_CASES` says otherwise.
fn config() -> ProptestConfig {
    if std::env::var_os("PROPTEST_CASES").is_some() {
        ProptestConfig::default()
    } else {
        ProptestConfig::with_cases(10_000)
    }
}

fn finite() -> impl Strategy<Value = f64> {
    use proptest::num::f64::{NEGATIVE, NORMAL, POSITIVE, SUBNORMAL, ZERO};
    POSITIVE | NEGATIVE | NORMAL | SUBNORMAL | ZERO
}

fn any_measurement() -> impl Strategy<Value = RigMeasurement> {
    (
        any::<u64>(),
        any::<u64>(),
        any::<u32>(),
        any::<u32>(),
        [finite(), finite(), finite(), finite(), finite()],
    )
        .prop_map(
            |(seq, timestamp_ns, status, pantograph, v)| RigMeasurement {
                seq,
                timestamp_ns,
                status: StatusFlags::from_bits_retain(status),
                pantograph,
                head_displacement_m: v[0],
                head_velocity_mps: v[1],
                contact_force_n: v[2],
                actuator_position_m: v[3],
                actuator_acceleration_mps2: v[4],
            },
        )
}

fn any_command() -> impl Strategy<Value = RigCommand> {
    (
        any::<u64>(),
        any::<u64>(),
        any::<u32>(),
        any::<u32>(),
        prop_oneof![Just(CommandMode::CwHeight), Just(CommandMode::ContactForce)],
        [finite(), finite(), finite()],
    )
        .prop_map(
            |(seq, timestamp_ns, status, pantograph, mode, v)| RigCommand {
                seq,
                timestamp_ns,
                status: StatusFlags::from_bits_retain(status),
                pantograph,
                mode,
                cw_height_m: v[0],
                cw_velocity_mps: v[1],
                contact_force_n: v[2],
            },
        )
}

/// Random bytes of exactly `size`, with a valid header and CRC, so the
/// field checks are reached.
fn sealed_frame(size: usize, kind: u8) -> impl Strategy<Value = Vec<u8>> {
    proptest::collection::vec(any::<u8>(), size).prop_map(move |mut f| {
        f[0] = WIRE_VERSION;
        f[1] = kind;
        wire::reseal(&mut f);
        f
    })
}

/// The frame as the encoder would write it: reserved bytes zero.
fn canonical(mut f: Vec<u8>, reserved: &[(usize, usize)]) -> Vec<u8> {
    for &(start, end) in reserved {
        f[start..end].fill(0);
    }
    wire::reseal(&mut f);
    f
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..160)) {
        let _ = RigMeasurement::decode(&bytes);
        let _ = RigCommand::decode(&bytes);
    }

    #[test]
    fn sealed_random_measurement_frames_decode_canonically(f in sealed_frame(72, 1)) {
        if let Ok(m) = RigMeasurement::decode(&f) {
            prop_assert_eq!(m.encode().to_vec(), canonical(f, &[(2, 4)]));
        }
    }

    #[test]
    fn sealed_random_command_frames_decode_canonically(f in sealed_frame(64, 2)) {
        match RigCommand::decode(&f) {
            Ok(c) => prop_assert_eq!(c.encode().to_vec(), canonical(f, &[(2, 4), (32, 36)])),
            Err(e) => {
                let field_error =
                    matches!(e, DecodeError::UnknownMode { .. } | DecodeError::NonFinite { .. });
                prop_assert!(field_error, "{:?}", e);
            }
        }
    }

    #[test]
    fn measurement_round_trip(m in any_measurement()) {
        let f = m.encode();
        let back = RigMeasurement::decode(&f).unwrap();
        prop_assert_eq!(back.encode(), f);
        prop_assert_eq!(back, m);
    }

    #[test]
    fn command_round_trip(c in any_command()) {
        let f = c.encode();
        let back = RigCommand::decode(&f).unwrap();
        prop_assert_eq!(back.encode(), f);
        prop_assert_eq!(back, c);
    }

    #[test]
    fn any_single_byte_flip_is_bad_crc(m in any_measurement(), at in 0usize..72, flip in 1u8..=255) {
        let mut f = m.encode();
        f[at] ^= flip;
        let bad_crc = matches!(RigMeasurement::decode(&f), Err(DecodeError::BadCrc { .. }));
        prop_assert!(bad_crc);
    }

    #[test]
    fn non_finite_with_valid_crc_names_the_field(
        c in any_command(),
        field in 0usize..3,
        value in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)],
    ) {
        let mut f = c.encode();
        let (name, at) = RigCommand::FLOAT_FIELDS[field];
        f[at..at + 8].copy_from_slice(&value.to_le_bytes());
        wire::reseal(&mut f);
        prop_assert_eq!(RigCommand::decode(&f), Err(DecodeError::NonFinite { field: name }));
    }
}
