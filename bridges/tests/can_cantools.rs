//! Our frames decode correctly with `cantools` from configs/can/catenary.dbc,
//! `cantools`-encoded frames decode correctly in our codec, and the DBC's
//! layout (as cantools reads it) is the Rust one.
#![cfg(feature = "can")]

mod can_common;

use std::io::Write;
use std::process::{Command, Stdio};

use catenary_bridges::can::layout::{self, FrameLayout};
use catenary_bridges::can::{CanFrame, CanMessage, Decoder, Profile, Step};
use catenary_bridges::{CommandMode, RigCommand, RigMeasurement, StatusFlags};
use serde_json::{Value, json};

fn meas(k: f64, seq: u64) -> RigMeasurement {
    RigMeasurement {
        seq,
        status: StatusFlags::VALID | StatusFlags::SENSOR_FAULT,
        contact_force_n: 611.3 * k,
        head_displacement_m: -0.5123 * k,
        head_velocity_mps: 6.01 * k,
        actuator_position_m: 5.5 + 2.8 * k,
        actuator_acceleration_mps2: -150.0 * k,
        ..RigMeasurement::default()
    }
}

fn cmd(k: f64, seq: u64) -> RigCommand {
    RigCommand {
        seq,
        status: StatusFlags::VALID,
        mode: if k > 0.0 {
            CommandMode::CwHeight
        } else {
            CommandMode::ContactForce
        },
        cw_height_m: 5.5 + 2.9 * k,
        cw_velocity_mps: 3.9 * k,
        contact_force_n: -400.0 * k,
        ..RigCommand::default()
    }
}

fn field_value(name: &str, m: Option<&RigMeasurement>, c: Option<&RigCommand>) -> f64 {
    if let Some(m) = m {
        match name {
            "contact_force_n" => m.contact_force_n,
            "head_displacement_m" => m.head_displacement_m,
            "head_velocity_mps" => m.head_velocity_mps,
            "actuator_position_m" => m.actuator_position_m,
            _ => m.actuator_acceleration_mps2,
        }
    } else if let Some(c) = c {
        match name {
            "cw_height_m" => c.cw_height_m,
            "cw_velocity_mps" => c.cw_velocity_mps,
            _ => c.contact_force_n,
        }
    } else {
        0.0
    }
}

/// "ours" entries: each frame with the physical values it should carry.
fn ours<M: CanMessage>(
    msg: &M,
    p: Profile,
    seq: u64,
    status: StatusFlags,
    mode: Option<u32>,
    m: Option<&RigMeasurement>,
    c: Option<&RigCommand>,
) -> Vec<Value> {
    let mut out = [CanFrame::EMPTY; 2];
    let (n, _) = msg.encode_can(p, 0, &mut out);
    let layouts = M::layouts(p);
    (0..n)
        .map(|i| {
            let l = &layouts[i];
            let mut exp = serde_json::Map::new();
            exp.insert(l.counter.name.into(), json!(seq % (1 << l.counter.len)));
            if let Some(s) = l.status {
                exp.insert(s.name.into(), json!(status.bits() & 0xFF));
            }
            if let (Some(f), Some(mv)) = (l.mode, mode) {
                exp.insert(f.name.into(), json!(mv));
            }
            for s in l.signals {
                exp.insert(s.name.into(), json!(field_value(s.field, m, c)));
            }
            let hex: String = out[i].data().iter().map(|b| format!("{b:02x}")).collect();
            json!({"id": out[i].id, "data": hex, "expected": exp})
        })
        .collect()
}

/// Physical values for cantools to encode, per layout of a message.
fn to_encode(
    l: &FrameLayout,
    seq: u64,
    m: Option<&RigMeasurement>,
    c: Option<&RigCommand>,
) -> Value {
    let mut v = serde_json::Map::new();
    v.insert(l.counter.name.into(), json!(seq % (1 << l.counter.len)));
    if let Some(s) = l.status {
        v.insert(s.name.into(), json!(1));
    }
    if let (Some(f), Some(c)) = (l.mode, c) {
        v.insert(f.name.into(), json!(c.mode.to_raw()));
    }
    for s in l.signals {
        v.insert(s.name.into(), json!(field_value(s.field, m, c)));
    }
    json!({"name": l.name, "values": v})
}

fn frame_of(e: &Value) -> CanFrame {
    let hex = e["data"].as_str().unwrap();
    let data: Vec<u8> = (0..hex.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap())
        .collect();
    CanFrame::new(
        e["id"].as_u64().unwrap() as u32,
        false,
        e["fd"].as_bool().unwrap(),
        &data,
    )
    .unwrap()
}

fn close(a: f64, b: f64, res: f64) -> bool {
    (a - b).abs() <= res / 2.0 + 1e-9
}

#[test]
fn cantools_agrees_with_our_codec_both_ways() {
    let Some(python) = can_common::python::python_peer("the cantools check") else {
        return;
    };
    let ks = [1.0, -1.0, 0.37, -0.0123, 0.0];
    let mut req_ours = Vec::new();
    let mut req_enc = Vec::new();
    let mut wanted = Vec::new(); // (profile, is_measurement, k, seq)
    for (pi, p) in [Profile::Classic, Profile::Fd].into_iter().enumerate() {
        for (i, &k) in ks.iter().enumerate() {
            let seq = 100 + 10 * pi as u64 + i as u64;
            let m = meas(k, seq);
            let c = cmd(k, seq);
            req_ours.extend(ours(&m, p, seq, m.status, None, Some(&m), None));
            req_ours.extend(ours(
                &c,
                p,
                seq,
                c.status,
                Some(c.mode.to_raw()),
                None,
                Some(&c),
            ));
            for l in RigMeasurement::layouts(p) {
                req_enc.push(to_encode(l, seq, Some(&m), None));
            }
            for l in RigCommand::layouts(p) {
                req_enc.push(to_encode(l, seq, None, Some(&c)));
            }
            wanted.push((p, k, seq));
        }
    }
    let dbc = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/can/catenary.dbc");
    let req = json!({"dbc": dbc, "ours": req_ours, "encode": req_enc});
    let mut child = Command::new(python)
        .arg(can_common::python::script("can_dbc_peer.py"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("python");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(req.to_string().as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "cantools decoded our frames differently:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let ans: Value = serde_json::from_slice(&out.stdout).expect("JSON answer");
    let checked = ans["checked"].as_u64().unwrap();
    println!(
        "cantools checked {checked} signal values of {} frames we encoded",
        req_ours.len()
    );
    assert_eq!(checked, 135, "signal values checked by cantools");

    // The DBC layout as cantools reads it is the Rust one.
    let all = [
        layout::COMMAND,
        layout::COMMAND_FD,
        layout::MEASUREMENT_A,
        layout::MEASUREMENT_B,
        layout::MEASUREMENT_FD,
    ];
    for l in &all {
        let m = ans["layout"]
            .as_array()
            .unwrap()
            .iter()
            .find(|m| m["name"] == l.name)
            .expect(l.name);
        assert_eq!(
            (m["id"].as_u64(), m["length"].as_u64(), m["fd"].as_bool()),
            (Some(u64::from(l.id_base)), Some(l.len as u64), Some(l.fd)),
            "{}",
            l.name
        );
        for s in l.signals {
            let d = m["signals"]
                .as_array()
                .unwrap()
                .iter()
                .find(|d| d[0] == s.name)
                .expect(s.name);
            assert_eq!(
                (d[1].as_u64(), d[2].as_u64(), d[3].as_bool()),
                (Some(s.start as u64), Some(s.len as u64), Some(s.signed)),
                "{}.{}",
                l.name,
                s.name
            );
            assert!(
                (d[4].as_f64().unwrap() - s.factor).abs() < 1e-15
                    && (d[5].as_f64().unwrap() - s.offset).abs() < 1e-15,
                "{}.{}",
                l.name,
                s.name
            );
        }
    }

    // cantools' frames decode in our codec to the values it was given.
    let enc = ans["encoded"].as_array().unwrap();
    let mut idx = 0;
    for (p, k, seq) in wanted {
        let mut dm = Decoder::<RigMeasurement>::new(p, 0);
        let mut got_m = None;
        for _ in RigMeasurement::layouts(p) {
            if let Step::Message(m) = dm.push(&frame_of(&enc[idx]), 1) {
                got_m = Some(m);
            }
            idx += 1;
        }
        let mut dc = Decoder::<RigCommand>::new(p, 0);
        let Step::Message(gc) = dc.push(&frame_of(&enc[idx]), 1) else {
            panic!("command {p:?} {k}")
        };
        idx += 1;
        let gm = got_m.unwrap_or_else(|| panic!("measurement {p:?} {k} not reassembled"));
        let (wm, wc) = (meas(k, seq), cmd(k, seq));
        assert_eq!(
            (gm.seq, gc.seq, gm.status, gc.mode),
            (seq, seq, StatusFlags::VALID, wc.mode)
        );
        for l in RigMeasurement::layouts(p) {
            for s in l.signals {
                assert!(
                    close(
                        field_value(s.field, Some(&gm), None),
                        field_value(s.field, Some(&wm), None),
                        s.factor
                    ),
                    "{p:?} {}",
                    s.name
                );
            }
        }
        for s in RigCommand::layouts(p)[0].signals {
            assert!(
                close(
                    field_value(s.field, None, Some(&gc)),
                    field_value(s.field, None, Some(&wc)),
                    s.factor
                ),
                "{p:?} {}",
                s.name
            );
        }
    }
}
