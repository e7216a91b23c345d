//! The iceoryx2 transport passes the conformance suite, in both directions,
//! and reports a mismatched peer clearly.
#![cfg(feature = "iceoryx2")]

mod iceoryx2_common;

use catenary_bridges::conformance::{self, Probe};
use catenary_bridges::iceoryx2::{self, Iceoryx2Config, qos};
use catenary_bridges::{Link, RigCommand, RigMeasurement};
use iceoryx2_common::unique_prefix;

#[test]
fn passes_the_conformance_suite() {
    let report = conformance::run_all(|| {
        let config = Iceoryx2Config::with_prefix(&unique_prefix("conformance"));
        let emulator = iceoryx2::emulator_link(&config, 0).expect("emulator end");
        let rig = iceoryx2::rig_link(&config, 0).expect("rig end");
        (emulator, rig)
    });
    report.assert_passed();
}

#[test]
fn ends_are_send_and_name_their_services() {
    fn assert_send<T: Send>(_: &T) {}
    let config = Iceoryx2Config::with_prefix(&unique_prefix("names"));
    let emulator = iceoryx2::emulator_link(&config, 3).unwrap();
    let rig = iceoryx2::rig_link(&config, 3).unwrap();
    assert_send(&emulator);
    assert_send(&rig);
    assert_eq!(
        emulator.tx_service_name(),
        format!("{}/pantograph3/command", config.prefix)
    );
    assert_eq!(emulator.rx_service_name(), rig.tx_service_name());
}

#[test]
fn back_pressure_after_the_buffer_fills() {
    let mut config = Iceoryx2Config::with_prefix(&unique_prefix("pressure"));
    config.buffer_size = 4;
    let mut emulator = iceoryx2::emulator_link(&config, 0).unwrap();
    let mut rig = iceoryx2::rig_link(&config, 0).unwrap();
    rig.open().unwrap();
    emulator.open().unwrap();
    for seq in 1..=4 {
        emulator
            .send(&RigCommand::probe(seq))
            .expect("room in the buffer");
    }
    assert_eq!(
        emulator.send(&RigCommand::probe(5)),
        Err(catenary_bridges::SendError::BackPressure)
    );
    assert_eq!(emulator.stats().back_pressure, 1);
    assert_eq!(rig.poll().message(), Some(RigCommand::probe(1)));
    emulator.send(&RigCommand::probe(5)).expect("room again");
    assert_eq!(emulator.unheard(), 0);
}

#[test]
fn sending_without_a_peer_is_counted_as_unheard() {
    let config = Iceoryx2Config::with_prefix(&unique_prefix("unheard"));
    let mut rig = iceoryx2::rig_link(&config, 0).unwrap();
    rig.open().unwrap();
    for seq in 1..=100 {
        rig.send(&RigMeasurement::probe(seq)).expect("never blocks");
    }
    assert_eq!(rig.unheard(), 100);
    assert_eq!(rig.stats().sent, 100);
}

#[test]
fn second_publisher_on_a_prefix_is_refused_at_open() {
    let config = Iceoryx2Config::with_prefix(&unique_prefix("twice"));
    let mut first = iceoryx2::emulator_link(&config, 0).unwrap();
    let mut second = iceoryx2::emulator_link(&config, 0).unwrap();
    first.open().unwrap();
    let e = second.open().unwrap_err().to_string();
    assert!(e.contains("publisher") && e.contains("command"), "{e}");
    assert_eq!(qos::MAX_PUBLISHERS, 1);
}

#[test]
fn bad_prefix_is_refused_by_the_constructor() {
    let e = iceoryx2::emulator_link(&Iceoryx2Config::with_prefix("a//b"), 0).unwrap_err();
    assert!(e.to_string().contains("a//b"), "{e}");
}
