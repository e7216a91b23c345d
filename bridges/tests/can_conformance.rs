//! The conformance suite over the socketcand backend on 127.0.0.1, classic
//! and FD frames.
#![cfg(feature = "can")]

mod can_common;

use std::time::Duration;

use can_common::{Q, profile};
use catenary_bridges::can::{CanLink, SocketcandBus, SocketcandPort};
use catenary_bridges::conformance::{self, ConformanceConfig};
use catenary_bridges::{DEFAULT_STALE_AFTER_CYCLES, RigCommand, RigMeasurement};

type Emu<const FD: bool> = CanLink<Q<RigCommand, FD>, Q<RigMeasurement, FD>, SocketcandPort>;
type Rig<const FD: bool> = CanLink<Q<RigMeasurement, FD>, Q<RigCommand, FD>, SocketcandPort>;

/// A fresh connected pair: an emulator-end server on an ephemeral port, a
/// rig-end client connected to it.
fn pair<const FD: bool>() -> (Emu<FD>, Rig<FD>) {
    let server = SocketcandBus::listen("127.0.0.1:0", 1).expect("listen");
    let addr = server.local_addr().to_string();
    let client = SocketcandBus::connect(&addr, 1, Duration::from_secs(5)).expect("connect");
    server
        .wait_connected(Duration::from_secs(5))
        .expect("server side");
    let p = profile(FD);
    let s = DEFAULT_STALE_AFTER_CYCLES;
    (
        CanLink::new(server.port(0).expect("port"), p, 0, true, s),
        CanLink::new(client.port(0).expect("port"), p, 0, false, s),
    )
}

/// CAN has no flow control from receiver to sender: a node that does not
/// read loses frames (counted as overruns), the sender is never held back
/// by it. So the back-pressure check, which needs a peer that never reads
/// to stall the sender, does not apply; every other check runs as is.
fn config() -> ConformanceConfig {
    ConformanceConfig {
        expect_back_pressure: false,
        ..ConformanceConfig::default()
    }
}

#[test]
fn socketcand_classic_passes_the_conformance_suite() {
    let report = conformance::run_all_with(&config(), pair::<false>);
    println!("{report:?}");
    report.assert_passed();
}

#[test]
fn socketcand_fd_passes_the_conformance_suite() {
    let report = conformance::run_all_with(&config(), pair::<true>);
    report.assert_passed();
}

#[test]
fn estop_heartbeat_flags_later_messages_until_reopen() {
    use catenary_bridges::can::{socketcand_emulator_end, socketcand_rig_end};
    use catenary_bridges::{Link, Poll, StatusFlags};
    let server = SocketcandBus::listen("127.0.0.1:0", 1).expect("listen");
    let client =
        SocketcandBus::connect(&server.local_addr().to_string(), 1, Duration::from_secs(5))
            .expect("connect");
    server
        .wait_connected(Duration::from_secs(5))
        .expect("connected");
    let p = profile(false);
    let mut emu = socketcand_emulator_end(&server, 0, p).unwrap();
    let mut rig = socketcand_rig_end(&client, 0, p).unwrap();
    emu.open().unwrap();
    rig.open().unwrap();
    emu.send_heartbeat(true).unwrap();
    let cmd = RigCommand {
        seq: 1,
        status: StatusFlags::VALID,
        cw_height_m: 5.5,
        ..RigCommand::default()
    };
    emu.send(&cmd).unwrap();
    let start = std::time::Instant::now();
    let got = loop {
        if let Poll::Ready(r) = rig.poll() {
            break r.msg;
        }
        assert!(start.elapsed() < Duration::from_secs(2), "nothing arrived");
        std::thread::sleep(Duration::from_micros(50));
    };
    assert_eq!(got.status, StatusFlags::VALID | StatusFlags::ESTOP);
    let c = rig.can_stats();
    assert_eq!((c.heartbeats, c.estops), (1, 1));
}
