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

/// A client that fails the handshake (not socketcand at all, then socketcand in `bcmmode`) is
/// counted apart from connections, and the link names the last one for the user; a good
/// client afterwards is served as usual.
#[test]
fn failed_handshakes_are_counted_and_the_last_is_named() {
    use catenary_bridges::Link;
    use catenary_bridges::can::{CanBackend, socketcand_emulator_end};
    use std::io::{Read, Write};
    let server = SocketcandBus::listen("127.0.0.1:0", 1).expect("listen");
    let addr = server.local_addr();
    let emu = socketcand_emulator_end(&server, 0, profile(false)).unwrap();
    assert_eq!(emu.peer_problem(), None);
    let wait_failed = |n: u64| {
        let start = std::time::Instant::now();
        while server.counters().failed_handshakes < n {
            assert!(
                start.elapsed() < Duration::from_secs(10),
                "{:?}",
                server.counters()
            );
            std::thread::sleep(Duration::from_millis(5));
        }
    };
    // Another protocol: the greeting is answered with HTTP.
    let mut s = std::net::TcpStream::connect(addr).unwrap();
    let mut hi = [0u8; 6];
    s.read_exact(&mut hi).unwrap();
    s.write_all(b"GET / HTTP/1.1\r\n\r\n").unwrap();
    wait_failed(1);
    let first = emu.peer_problem().expect("a problem");
    assert!(
        first.starts_with("1 peer(s) connected but failed the socketcand handshake")
            && first.contains("does not speak the socketcand protocol"),
        "{first}"
    );
    // socketcand in the broadcast manager's mode.
    let mut s = std::net::TcpStream::connect(addr).unwrap();
    s.read_exact(&mut hi).unwrap();
    s.write_all(b"< open can0 >").unwrap();
    let mut ok = [0u8; 6];
    s.read_exact(&mut ok).unwrap();
    s.write_all(b"< bcmmode >").unwrap();
    wait_failed(2);
    let second = emu.peer_problem().unwrap();
    let local = s.local_addr().unwrap();
    assert!(
        second.starts_with(&format!(
            "2 peer(s) connected but failed the socketcand handshake (the last, {local}: \
             expected `< rawmode >`, got `< bcmmode >`"
        )),
        "{second}"
    );
    assert_eq!(server.counters().connections, 0);
    // A socketcand client is still served.
    let _client = SocketcandBus::connect(&addr.to_string(), 1, Duration::from_secs(5)).unwrap();
    server.wait_connected(Duration::from_secs(5)).unwrap();
    let c = server.counters();
    assert_eq!((c.connections, c.failed_handshakes), (1, 2));
    assert_eq!(server.port(0).unwrap().peer_problem(), Some(second));
}
