//! python-can (its `socketcand` interface) as the rig behind our socketcand
//! server: it decodes our commands and answers with measurements encoded by
//! cantools from the DBC; the loop closes through the emulator end.
#![cfg(feature = "can")]

mod can_common;

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use can_common::python::{python_peer, script};
use catenary_bridges::can::{
    CanEmulatorEnd, Profile, SocketcandBus, SocketcandPort, socketcand_emulator_end,
};
use catenary_bridges::{CommandMode, Link, Poll, RigCommand, StatusFlags};

const DBC: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/can/catenary.dbc");

fn spawn_rig(python: std::ffi::OsString, port: u16, fd: bool, count: u64, bad: bool) -> Child {
    let mut c = Command::new(python);
    c.arg(script("can_socketcand_rig.py"))
        .args([
            "127.0.0.1",
            &port.to_string(),
            DBC,
            "--count",
            &count.to_string(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    if fd {
        c.arg("--fd");
    }
    if bad {
        c.arg("--bad-lines");
    }
    c.spawn().expect("python rig")
}

struct Run {
    rtt_us: Vec<f64>,
    forces: Vec<f64>,
    link: CanEmulatorEnd<SocketcandPort>,
    bus: SocketcandBus,
}

/// `cycles` commands, each waiting for its measurement (1 s at most).
fn close_loop(fd: bool, cycles: u64, bad: bool) -> Option<Run> {
    let python = python_peer("the python-can socketcand loop")?;
    let bus = SocketcandBus::listen("127.0.0.1:0", 1).expect("listen");
    let mut rig = spawn_rig(python, bus.local_addr().port(), fd, cycles, bad);
    bus.wait_connected(Duration::from_secs(20))
        .expect("python-can connected");
    let profile = if fd { Profile::Fd } else { Profile::Classic };
    let mut link = socketcand_emulator_end(&bus, 0, profile).expect("link");
    link.open().expect("open");
    let mut rtt_us = Vec::new();
    let mut forces = Vec::new();
    for seq in 1..=cycles {
        let t = seq as f64 * 1e-3;
        let c = RigCommand {
            seq,
            status: StatusFlags::VALID,
            mode: CommandMode::CwHeight,
            cw_height_m: 5.5 + 0.01 * (t * 6.0).sin(),
            cw_velocity_mps: 0.06 * (t * 6.0).cos(),
            ..RigCommand::default()
        };
        let start = Instant::now();
        link.send(&c).expect("send");
        loop {
            match link.poll() {
                Poll::Ready(r) => {
                    assert_eq!(r.msg.seq, seq, "measurement answers command {seq}");
                    rtt_us.push(start.elapsed().as_secs_f64() * 1e6);
                    forces.push(r.msg.contact_force_n);
                    break;
                }
                _ if start.elapsed() > Duration::from_secs(1) => {
                    let _ = rig.kill();
                    let out = rig.wait_with_output().unwrap();
                    panic!(
                        "no measurement for command {seq}; stats {:?} {:?}\n{}",
                        link.stats(),
                        link.can_stats(),
                        String::from_utf8_lossy(&out.stderr)
                    );
                }
                _ => std::thread::sleep(Duration::from_micros(10)),
            }
        }
    }
    let out = rig.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "python rig: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    println!(
        "python rig: {}",
        String::from_utf8_lossy(&out.stdout).trim()
    );
    Some(Run {
        rtt_us,
        forces,
        link,
        bus,
    })
}

fn percentile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

fn check(fd: bool) {
    // CAN_RTT_CYCLES raises the count for the latency figures of the doc.
    let cycles = std::env::var("CAN_RTT_CYCLES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000);
    let Some(mut run) = close_loop(fd, cycles, false) else {
        return;
    };
    let s = run.link.stats();
    assert_eq!((s.sent, s.received), (cycles, cycles));
    assert_eq!(
        (
            s.gaps,
            s.dropped,
            s.duplicates,
            s.out_of_order,
            s.rejected.total()
        ),
        (0, 0, 0, 0, 0),
        "{s:?} {:?}",
        run.link.can_stats()
    );
    assert_eq!(run.link.can_stats().orphan_halves, 0);
    // The lumped head settles on the wire: 120 N static force shared by the
    // contact spring (50 kN/m) and the head spring (5 kN/m): about 109 N.
    let tail = &run.forces[run.forces.len() / 2..];
    let mean = tail.iter().sum::<f64>() / tail.len() as f64;
    assert!((95.0..125.0).contains(&mean), "mean contact force {mean} N");
    let (p50, p99, p999) = (
        percentile(&mut run.rtt_us, 0.5),
        percentile(&mut run.rtt_us, 0.99),
        percentile(&mut run.rtt_us, 0.999),
    );
    println!(
        "socketcand {} round trip via python-can, {cycles} cycles: p50 {p50:.0} us, p99 {p99:.0} us, p99.9 {p999:.0} us; mean force {mean:.1} N",
        if fd { "FD" } else { "classic" }
    );
    drop(run.bus);
}

#[test]
fn python_can_rig_closes_the_loop_classic() {
    check(false);
}

#[test]
fn python_can_rig_closes_the_loop_fd() {
    check(true);
}

#[test]
fn malformed_lines_and_bad_frames_from_the_peer_are_counted() {
    let Some(run) = close_loop(false, 50, true) else {
        return;
    };
    let s = run.link.stats();
    let c = run.link.can_stats();
    println!("{s:?}\n{c:?}");
    assert_eq!(s.received, 50, "the loop still closes");
    assert!(
        c.bus.malformed_lines >= 4,
        "bad ID, unknown command, short data, garbage: {c:?}"
    );
    assert_eq!(c.bus.unknown_ids, 1, "ID 0x7F0 belongs to no channel");
    assert_eq!(
        (c.wrong_length, s.rejected.wrong_length),
        (1, 1),
        "3-byte RigMeasurementA"
    );
}
