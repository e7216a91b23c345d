//! Zero allocations per cycle on the CAN link: a counting global allocator
//! (own test binary, per thread, so the socketcand I/O threads are not
//! counted: they are set-up-time threads) watches send/poll cycles of both
//! ends over socketcand on 127.0.0.1, classic and FD.
#![cfg(feature = "can")]

use std::time::{Duration, Instant};

use catenary_bridges::can::{Profile, SocketcandBus, socketcand_emulator_end, socketcand_rig_end};
use catenary_bridges::{CommandMode, Link, Poll, RigCommand, RigMeasurement, StatusFlags};

#[path = "../../tests/common/counting.rs"]
mod counting;

#[global_allocator]
static GLOBAL: counting::Counting = counting::Counting;

fn cycles(profile: Profile, n: u64) -> u64 {
    let server = SocketcandBus::listen("127.0.0.1:0", 1).expect("listen");
    let client =
        SocketcandBus::connect(&server.local_addr().to_string(), 1, Duration::from_secs(5))
            .expect("connect");
    server
        .wait_connected(Duration::from_secs(5))
        .expect("connected");
    let mut emu = socketcand_emulator_end(&server, 0, profile).expect("emulator end");
    let mut rig = socketcand_rig_end(&client, 0, profile).expect("rig end");
    emu.open().unwrap();
    rig.open().unwrap();
    let mut cmd = RigCommand {
        status: StatusFlags::VALID,
        mode: CommandMode::CwHeight,
        cw_height_m: 5.5,
        ..RigCommand::default()
    };
    let mut meas = RigMeasurement {
        status: StatusFlags::VALID,
        contact_force_n: 100.0,
        ..RigMeasurement::default()
    };
    let mut ok = 0;
    let ((allocs, frees), ()) = counting::heap_calls_in(|| {
        for seq in 1..=n {
            cmd.seq = seq;
            meas.seq = seq;
            let _ = emu.send(&cmd);
            let start = Instant::now();
            while !matches!(rig.poll(), Poll::Ready(_)) && start.elapsed() < Duration::from_secs(1)
            {
            }
            let _ = rig.send(&meas);
            let _ = rig.send_heartbeat(false);
            while !matches!(emu.poll_latest(), Poll::Ready(_))
                && start.elapsed() < Duration::from_secs(1)
            {}
            let _ = (emu.stats(), emu.can_stats(), rig.stats());
            ok += 1;
        }
    });
    let allocations = allocs + frees;
    assert_eq!(
        (emu.stats().received, rig.stats().received, ok),
        (n, n, n),
        "{:?}",
        emu.can_stats()
    );
    assert_eq!(emu.can_stats().heartbeats, n);
    allocations
}

#[test]
fn socketcand_cycles_do_not_allocate() {
    for p in [Profile::Classic, Profile::Fd] {
        assert_eq!(cycles(p, 5_000), 0, "{p:?}");
    }
}
