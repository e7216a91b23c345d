//! Round-trip latency of the iceoryx2 link: the emulator end sends a
//! command, the peer answers with a measurement, both busy-polling; prints
//! p50/p99/p99.9/max of the send → answer time.
//!
//! ```text
//! cargo run --release -p catenary-bridges --features iceoryx2 --example iceoryx2_latency -- \
//!     [--peer thread|process|python] [--count N] [--warmup N] [--python PATH]
//! ```
//!
//! `thread`: the rig end in another thread of this process; `process`: this
//! binary again as the rig (`--serve PREFIX`); `python`: the Python client
//! `examples/iceoryx2_client.py` as the rig (PyPI `iceoryx2==0.10.0`).

use std::process::{Child, Command};
use std::time::{Duration, Instant};

use catenary_bridges::iceoryx2::{self, Iceoryx2Config};
use catenary_bridges::{Link, Poll, RigCommand, RigMeasurement, StatusFlags};

fn arg(args: &[String], name: &str) -> Option<String> {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1).cloned())
}

/// Answers every command with a measurement until `stop_after` of silence
/// once commands were seen.
fn serve(prefix: &str, stop_after: Duration) {
    let mut rig = iceoryx2::rig_link(&Iceoryx2Config::with_prefix(prefix), 0).expect("rig end");
    rig.open().expect("open rig end");
    let mut seq = 0;
    let mut last = None::<Instant>;
    loop {
        match rig.poll() {
            Poll::Ready(r) => {
                seq += 1;
                let m = RigMeasurement {
                    seq,
                    timestamp_ns: r.msg.timestamp_ns,
                    status: StatusFlags::VALID,
                    contact_force_n: 120.0,
                    actuator_position_m: r.msg.cw_height_m,
                    ..RigMeasurement::default()
                };
                let _ = rig.send(&m);
                last = Some(Instant::now());
            }
            _ if last.is_some_and(|t| t.elapsed() > stop_after) => return,
            _ => std::hint::spin_loop(),
        }
    }
}

fn percentile(sorted_ns: &[u64], p: f64) -> f64 {
    let i = ((sorted_ns.len() as f64 - 1.0) * p).round() as usize;
    sorted_ns[i] as f64 * 1e-3
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(prefix) = arg(&args, "--serve") {
        serve(&prefix, Duration::from_secs(1));
        return;
    }
    let peer = arg(&args, "--peer").unwrap_or_else(|| "thread".into());
    let count: usize = arg(&args, "--count").map_or(100_000, |s| s.parse().expect("--count N"));
    let warmup: usize = arg(&args, "--warmup").map_or(1_000, |s| s.parse().expect("--warmup N"));
    let prefix = format!("catenary-bench/latency-{}", std::process::id());

    let mut emulator =
        iceoryx2::emulator_link(&Iceoryx2Config::with_prefix(&prefix), 0).expect("emulator end");
    emulator.open().expect("open emulator end");

    let mut child: Option<Child> = None;
    let mut thread = None;
    match peer.as_str() {
        "thread" => {
            let p = prefix.clone();
            thread = Some(std::thread::spawn(move || {
                serve(&p, Duration::from_secs(1))
            }));
        }
        "process" => {
            let exe = std::env::current_exe().expect("own path");
            child = Some(
                Command::new(exe)
                    .args(["--serve", &prefix])
                    .spawn()
                    .expect("spawn"),
            );
        }
        "python" => {
            let python = arg(&args, "--python")
                .or_else(|| std::env::var("CATENARY_PYTHON").ok())
                .unwrap_or_else(|| "python3".into());
            let script = concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../examples/iceoryx2_client.py"
            );
            child = Some(
                Command::new(python)
                    .args([script, "rig", "--prefix", &prefix, "--idle-s", "1"])
                    .spawn()
                    .expect("spawn the Python client"),
            );
        }
        other => panic!("--peer {other}: expected thread, process or python"),
    }

    let mut rtt_ns = Vec::with_capacity(count);
    let mut seq = 0u64;
    let mut timeouts = 0u64;
    let mut answers = 0usize;
    let started = Instant::now();
    while rtt_ns.len() < count {
        seq += 1;
        let cmd = RigCommand {
            seq,
            timestamp_ns: seq * 100_000,
            status: StatusFlags::VALID,
            cw_height_m: 5.3,
            ..RigCommand::default()
        };
        let t0 = Instant::now();
        if emulator.send(&cmd).is_err() {
            std::thread::sleep(Duration::from_millis(1));
            continue;
        }
        let answered = loop {
            match emulator.poll() {
                Poll::Ready(_) => break true,
                _ if t0.elapsed() > Duration::from_millis(100) => break false,
                _ => std::hint::spin_loop(),
            }
        };
        let dt = t0.elapsed();
        if !answered {
            // The peer is not connected yet (or lost this one).
            timeouts += 1;
            assert!(
                started.elapsed() < Duration::from_secs(30),
                "the peer never answered"
            );
            continue;
        }
        answers += 1;
        if answers > warmup {
            rtt_ns.push(dt.as_nanos() as u64);
        }
    }
    emulator.close().expect("close");
    if let Some(t) = thread {
        t.join().expect("rig thread");
    }
    if let Some(mut c) = child {
        let _ = c.wait();
    }
    rtt_ns.sort_unstable();
    let s = emulator.stats();
    println!(
        "iceoryx2 round trip, peer {peer}: {} samples (after {warmup} warm-up, {timeouts} \
         unanswered while connecting): p50 {:.2} µs, p99 {:.2} µs, p99.9 {:.2} µs, max {:.1} µs; \
         link: received {}, gaps {}, rejected {}",
        rtt_ns.len(),
        percentile(&rtt_ns, 0.5),
        percentile(&rtt_ns, 0.99),
        percentile(&rtt_ns, 0.999),
        percentile(&rtt_ns, 1.0),
        s.received,
        s.gaps,
        s.rejected.total(),
    );
}
