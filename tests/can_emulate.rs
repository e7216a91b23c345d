//! `catenary emulate --link socketcand:…` end to end: python-can (its `socketcand` interface,
//! with cantools and the DBC) as the rig closing the loop, and `catenary rig --link
//! socketcand:…` as a second process. The emulator listens, the rig connects. The JSON
//! reports must show a normal stop and links without gaps, duplicates or rejects.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn catenary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_catenary"))
}

/// The two-pantograph run of the common helpers at 1 kHz against the transport tests' fast rig
/// (`common::transport_rig`), with a supervisor that tolerates a 400 ms stall of this shared 2-core machine (the test is about the transport, not the VM's
/// timing; the defaults trip after a few ms).
fn config(dir: &Path) -> PathBuf {
    common::small_run(dir);
    let rig = common::transport_rig(dir);
    let text = format!(
        "schema_version = 1\nrun = \"run.toml\"\nrig = \"{}\"\nrate_hz = 1000.0\nduration_s = 2.0\n\
         max_hz = 30.0\narm_cycles = 50\n\n[supervisor]\nstale_after_cycles = 400\n\
         max_input_age_cycles = 400\nanomaly_window_cycles = 400\nmax_anomalies_per_window = 400.0\n",
        rig.display()
    );
    let path = dir.join("emulate.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn free_port() -> u16 {
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    l.local_addr().unwrap().port()
}

fn python_peer() -> Option<std::ffi::OsString> {
    match std::env::var_os("CATENARY_PYTHON") {
        Some(p) => Some(p),
        None if std::env::var_os("CI").is_some() => {
            panic!("CATENARY_PYTHON is unset under CI: run the suite through tools/test.sh")
        }
        None => {
            eprintln!(
                "skipped the python-can rig: CATENARY_PYTHON is unset (tools/test.sh sets it)"
            );
            None
        }
    }
}

fn emulate(cfg: &Path, link: &str) -> std::process::Child {
    catenary()
        .args(["emulate", cfg.to_str().unwrap(), "--link", link])
        // The emulator times a bare loop as long as its whole run (connect timeout included)
        // before it starts; a short connect timeout keeps the peers from giving up meanwhile.
        .args([
            "--json",
            "--no-offline",
            "--duration-s",
            "2",
            // Generous: the Python rig (interpreter, cantools, python-can) took more than 5 s
            // to connect on this loaded 2-core machine; a late rig only delays the run.
            "--connect-timeout-s",
            "60",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Checks the emulator's JSON report: normal stop, every channel's link clean, and more than
/// 1 500 of the 2 000 running cycles' frames delivered, counting those that arrived two in one
/// cycle (the newer kept, `superseded`). A peer descheduled by the loaded CI machine answers in
/// bursts: the Python rig showed 1 449 fresh + 600 superseded of 2 050 sent, our Rust rig
/// under three CPU hogs 1 478 + 602 (457 of its periods missed), none lost either time.
fn check_report(out: std::process::Output) -> serde_json::Value {
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(
        (r["final_state"].as_str(), r["final_reason"].as_str()),
        (Some("stopped"), Some("end_of_run")),
        "{r}"
    );
    let links = r["links"].as_array().unwrap();
    assert_eq!(links.len(), 2);
    for (i, l) in links.iter().enumerate() {
        for key in ["gaps", "dropped", "duplicates", "out_of_order"] {
            assert_eq!(l[key], 0, "link {i} {key}: {l}");
        }
        for (k, v) in l["rejected"].as_object().unwrap() {
            assert_eq!(v, 0, "link {i} rejected {k}: {l}");
        }
        let arrived = l["received"].as_u64().unwrap() + l["superseded"].as_u64().unwrap();
        assert!(arrived > 1500, "link {i}: {l}");
    }
    println!(
        "emulator: {} cycles, {} running; links {}",
        r["cycles"], r["running_cycles"], r["links"]
    );
    r
}

#[test]
fn python_can_rig_closes_the_loop_with_catenary_emulate() {
    let Some(python) = python_peer() else { return };
    let _pair = common::one_pair_at_a_time();
    let dir = common::scratch("can-emulate-python");
    let cfg = config(&dir);
    let link = format!("socketcand:127.0.0.1:{}", free_port());
    let emu = emulate(&cfg, &link);
    let port = link.rsplit(':').next().unwrap().to_owned();
    let dbc = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/can/catenary.dbc");
    let rig = Command::new(python)
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/can_socketcand_rig.py"))
        .args([
            "127.0.0.1",
            &port,
            dbc.to_str().unwrap(),
            "--timeout-s",
            "2",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let report = check_report(emu.wait_with_output().unwrap());
    let rig = rig.wait_with_output().unwrap();
    assert!(
        rig.status.success(),
        "{}",
        String::from_utf8_lossy(&rig.stderr)
    );
    println!(
        "python rig: {}",
        String::from_utf8_lossy(&rig.stdout).trim()
    );
    assert_eq!(report["running_cycles"], 2000);
}

#[test]
fn catenary_rig_and_catenary_emulate_as_two_processes() {
    two_processes("can-emulate-rig", "");
}

/// The same with CAN FD frames (`socketcand:HOST:PORT,fd` on both sides).
#[test]
fn catenary_rig_and_catenary_emulate_over_can_fd() {
    two_processes("can-emulate-rig-fd", ",fd");
}

fn two_processes(name: &str, options: &str) {
    let _pair = common::one_pair_at_a_time();
    let dir = common::scratch(name);
    let cfg = config(&dir);
    let link = format!("socketcand:127.0.0.1:{}{options}", free_port());
    let emu = emulate(&cfg, &link);
    let rig = catenary()
        .args(["rig", cfg.to_str().unwrap(), "--link", &link, "--json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let emu = emu.wait_with_output().unwrap();
    let rig = rig.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&rig.stdout);
    // The rig's side of a failed run (its timing, its links) goes with the emulator's.
    println!(
        "rig: {}\n{}",
        stdout.trim(),
        String::from_utf8_lossy(&rig.stderr)
    );
    let report = check_report(emu);
    assert!(rig.status.success(), "the rig failed");
    assert_eq!(report["running_cycles"], 2000);
}

/// `--link socketcand:…` with an option socketcand does not take is refused naming it and the
/// accepted ones; a TCP peer that speaks something else than socketcand (a greeting of
/// `hello`) or closes at once fails the rig's handshake with the address and what was expected.
#[test]
fn a_bad_socketcand_option_or_peer_gets_a_clear_error() {
    let out = catenary()
        .args(["rig", "--link", "socketcand:127.0.0.1:29536,bogus"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("`socketcand:127.0.0.1:29536,bogus`")
            && stderr.contains("the option `bogus` is unknown")
            && stderr.contains("accepted, each once: fd"),
        "{stderr}"
    );
    for (greeting, expected) in [
        (
            &b"hello\n"[..],
            "but the peer sent `hello\\n` and closed the connection",
        ),
        (
            &b""[..],
            "but the peer closed the connection without a word",
        ),
    ] {
        let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = listener.local_addr().unwrap();
        let peer = std::thread::spawn(move || {
            use std::io::Write;
            let (mut c, _) = listener.accept().unwrap();
            c.write_all(greeting).unwrap();
        });
        let out = catenary()
            .args(["rig", "--link", &format!("socketcand:{addr}")])
            .args(["--connect-timeout-s", "5"])
            .output()
            .unwrap();
        peer.join().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success());
        assert!(
            stderr.contains(&format!("handshake with {addr}: expected `< hi >`"))
                && stderr.contains(expected),
            "{stderr}"
        );
    }
}

/// `catenary emulate --link LINK --json` that gives up on the rig after `connect_timeout_s`:
/// its exit code, JSON report and standard error.
fn emulate_without_rig(
    cfg: &Path,
    link: &str,
    connect_timeout_s: &str,
) -> (Option<i32>, serde_json::Value, String) {
    let out = catenary()
        .args(["emulate", cfg.to_str().unwrap(), "--link", link])
        .args(["--json", "--no-offline", "--duration-s", "0.2"])
        .args(["--connect-timeout-s", connect_timeout_s])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let report =
        serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{e}: {stdout}\n{stderr}"));
    (out.status.code(), report, stderr)
}

/// A rig that never connects ends the run with a reason of its own, `no_rig` (not
/// `operator`: nobody stopped it), the cause in `never_started`, and exit status 2.
#[test]
fn a_rig_that_never_connects_ends_the_run_with_the_reason_no_rig() {
    let _pair = common::one_pair_at_a_time();
    let dir = common::scratch("can-emulate-no-rig");
    let cfg = config(&dir);
    let link = format!("socketcand:127.0.0.1:{}", free_port());
    let (code, r, stderr) = emulate_without_rig(&cfg, &link, "0.5");
    assert_eq!(code, Some(2), "{r}\n{stderr}");
    assert_eq!(
        (r["final_state"].as_str(), r["final_reason"].as_str()),
        (Some("stopped"), Some("no_rig")),
        "{r}"
    );
    assert_eq!(r["left_running"][2], "no_rig", "{r}");
    let expected = format!(
        "--link {link}: the rig never answered: no measurement on channel(s) 0, 1 within the \
         connect timeout of 0.5 s (--connect-timeout-s)"
    );
    assert_eq!(r["never_started"].as_str(), Some(expected.as_str()), "{r}");
    assert!(
        stderr.contains(&format!("{expected}; is the rig running")),
        "{stderr}"
    );
}

/// A socketcand client that opens a bus but asks for `< bcmmode >` (socketcand's other mode)
/// instead of `< rawmode >`: the emulator's server refuses the handshake, and the run that
/// never started says so (the peer's address and what it sent), not only "the rig never
/// answered".
#[test]
fn a_peer_that_fails_the_socketcand_handshake_is_named_when_the_run_never_starts() {
    use std::io::{Read, Write};
    let _pair = common::one_pair_at_a_time();
    let dir = common::scratch("can-emulate-bcmmode");
    let cfg = config(&dir);
    let port = free_port();
    let peer = std::thread::spawn(move || {
        let start = std::time::Instant::now();
        let mut s = loop {
            match std::net::TcpStream::connect(("127.0.0.1", port)) {
                Ok(s) => break s,
                Err(e) if start.elapsed().as_secs() > 60 => panic!("no server on {port}: {e}"),
                Err(_) => std::thread::sleep(std::time::Duration::from_millis(20)),
            }
        };
        let mut greeting = [0u8; 6];
        s.read_exact(&mut greeting).unwrap();
        assert_eq!(&greeting, b"< hi >");
        s.write_all(b"< open can0 >").unwrap();
        let mut ok = [0u8; 6];
        s.read_exact(&mut ok).unwrap();
        assert_eq!(&ok, b"< ok >");
        s.write_all(b"< bcmmode >").unwrap();
        // The server closes the connection on the failed handshake.
        let mut rest = Vec::new();
        let _ = s.read_to_end(&mut rest);
    });
    let link = format!("socketcand:127.0.0.1:{port}");
    let (code, r, stderr) = emulate_without_rig(&cfg, &link, "2");
    peer.join().unwrap();
    assert_eq!(code, Some(2), "{r}\n{stderr}");
    assert_eq!(r["final_reason"], "no_rig", "{r}");
    let problems = r["peer_problems"].as_array().expect("peer_problems");
    assert_eq!(problems.len(), 1, "{r}");
    let p = problems[0].as_str().unwrap();
    assert!(
        p.starts_with(
            "1 peer(s) connected but failed the socketcand handshake (the last, 127.0.0.1:"
        ) && p.contains("expected `< rawmode >`")
            && p.contains("bcmmode"),
        "{p}"
    );
    let why = r["never_started"].as_str().unwrap();
    assert!(
        why.contains("the rig never answered") && why.ends_with(p),
        "{why}"
    );
    assert!(
        stderr.contains(p) && !stderr.contains("is the rig running"),
        "{stderr}"
    );
}
