//! Bad input on the ROS 2 link's receive path, 10⁶ inputs: arbitrary and
//! mutated CDR payloads go through the same steps as a received sample
//! (RustDDS's CDR deserializer into our message type, then the frame and
//! the link's decoder). Never a panic; whatever the decoder accepts is
//! finite and of a known mode. No DDS traffic: no namespace needed.

#![cfg(feature = "ros2")]

use catenary_bridges::ros2::{RigCommandMsg, RigMeasurementMsg, RosMessage};
use catenary_bridges::{RigCommand, RigMeasurement};
use ros2_client::dds::rustdds::no_key::{DeserializerAdapter, SerializerAdapter};
use ros2_client::dds::rustdds::{
    CDRDeserializerAdapter, CDRSerializerAdapter, RepresentationIdentifier,
};

const INPUTS: u64 = 1_000_000;

/// xorshift64*: a reproducible stream of bytes.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
}

#[derive(Default, Debug)]
struct Tally {
    cdr_rejected: u64,
    frame_rejected: u64,
    accepted: u64,
}

fn one<M: RosMessage + Copy>(bytes: &[u8], tally: &mut Tally, check: impl Fn(&M)) {
    match CDRDeserializerAdapter::<M::Dds>::from_bytes(bytes, RepresentationIdentifier::CDR_LE) {
        Err(_) => tally.cdr_rejected += 1,
        Ok(sample) => match M::decode_frame(M::dds_to_frame(&sample).as_ref()) {
            Err(_) => tally.frame_rejected += 1,
            Ok(m) => {
                check(&m);
                tally.accepted += 1;
            }
        },
    }
}

#[test]
fn arbitrary_and_mutated_payloads_never_panic() {
    let valid_cmd = CDRSerializerAdapter::<RigCommandMsg>::to_bytes(
        &<RigCommand as catenary_bridges::conformance::Probe>::probe(3).to_dds(),
    )
    .unwrap();
    let valid_meas = CDRSerializerAdapter::<RigMeasurementMsg>::to_bytes(
        &<RigMeasurement as catenary_bridges::conformance::Probe>::probe(3).to_dds(),
    )
    .unwrap();
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let (mut cmd, mut meas) = (Tally::default(), Tally::default());
    let mut buf = Vec::with_capacity(128);
    for i in 0..INPUTS {
        buf.clear();
        let template: &[u8] = if i % 2 == 0 { &valid_cmd } else { &valid_meas };
        if i % 4 < 2 {
            // Arbitrary bytes, any length up to 96.
            let len = (rng.next() % 97) as usize;
            buf.extend((0..len).map(|_| rng.next() as u8));
        } else {
            // A valid payload with 1-4 random bytes changed and maybe cut.
            buf.extend_from_slice(template);
            for _ in 0..1 + rng.next() % 4 {
                let at = (rng.next() as usize) % buf.len();
                buf[at] = rng.next() as u8;
            }
            if rng.next() % 4 == 0 {
                buf.truncate((rng.next() as usize) % buf.len());
            }
        }
        one::<RigCommand>(&buf, &mut cmd, |c| {
            assert!(c.cw_height_m.is_finite() && c.cw_velocity_mps.is_finite());
            assert!(c.contact_force_n.is_finite());
        });
        one::<RigMeasurement>(&buf, &mut meas, |m| {
            assert!(m.head_displacement_m.is_finite() && m.contact_force_n.is_finite());
            assert!(m.head_velocity_mps.is_finite() && m.actuator_position_m.is_finite());
            assert!(m.actuator_acceleration_mps2.is_finite());
        });
    }
    println!("{INPUTS} payloads as RigCommand: {cmd:?}; as RigMeasurement: {meas:?}");
    // Each path was exercised.
    for t in [&cmd, &meas] {
        assert!(
            t.cdr_rejected > 0 && t.frame_rejected > 0 && t.accepted > 0,
            "{t:?}"
        );
    }
}
