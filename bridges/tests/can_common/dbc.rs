//! The DBC text of the Rust layouts (`configs/can/catenary.dbc` must equal
//! it; `CATENARY_WRITE_DBC=1` rewrites the file).

use catenary_bridges::can::layout::{self, FrameLayout};

fn fmt(x: f64) -> String {
    // Shortest representation that reads back to the same f64.
    let s = format!("{x}");
    if s.contains('e') {
        format!("{x:.12}")
    } else {
        s
    }
}

fn message(out: &mut String, l: &FrameLayout, sender: &str, receiver: &str) {
    out.push_str(&format!(
        "BO_ {} {}: {} {sender}\n",
        l.id_base, l.name, l.len
    ));
    let c = l.counter;
    out.push_str(&format!(
        " SG_ {} : {}|{}@1+ (1,0) [0|{}] \"\" {receiver}\n",
        c.name,
        c.start,
        c.len,
        (1u64 << c.len) - 1
    ));
    if let Some(s) = l.status {
        out.push_str(&format!(
            " SG_ {} : {}|{}@1+ (1,0) [0|255] \"\" {receiver}\n",
            s.name, s.start, s.len
        ));
    }
    if let Some(m) = l.mode {
        out.push_str(&format!(
            " SG_ {} : {}|{}@1+ (1,0) [1|2] \"\" {receiver}\n",
            m.name, m.start, m.len
        ));
    }
    for s in l.signals {
        let (lo, hi) = s.range();
        out.push_str(&format!(
            " SG_ {} : {}|{}@1{} ({},{}) [{}|{}] \"{}\" {receiver}\n",
            s.name,
            s.start,
            s.len,
            if s.signed { '-' } else { '+' },
            fmt(s.factor),
            fmt(s.offset),
            fmt(lo),
            fmt(hi),
            s.unit
        ));
    }
    out.push('\n');
}

fn heartbeat(out: &mut String, id: u32, name: &str, sender: &str, receiver: &str) {
    out.push_str(&format!(
        "BO_ {id} {name}: {} {sender}\n",
        layout::HEARTBEAT_LEN
    ));
    out.push_str(&format!(
        " SG_ Counter : 0|8@1+ (1,0) [0|255] \"\" {receiver}\n"
    ));
    out.push_str(&format!(
        " SG_ EStop : 8|1@1+ (1,0) [0|1] \"\" {receiver}\n\n"
    ));
}

/// The DBC text.
pub fn dbc() -> String {
    let mut o = String::new();
    o.push_str("VERSION \"catenary-can-1\"\n\nNS_ :\n\tCM_\n\tBA_DEF_\n\tBA_\n\tVAL_\n\nBS_:\n\nBU_: Emulator Rig\n\n");
    heartbeat(
        &mut o,
        layout::ID_HEARTBEAT_EMULATOR,
        "HeartbeatEmulator",
        "Emulator",
        "Rig",
    );
    heartbeat(
        &mut o,
        layout::ID_HEARTBEAT_RIG,
        "HeartbeatRig",
        "Rig",
        "Emulator",
    );
    message(&mut o, &layout::COMMAND, "Emulator", "Rig");
    message(&mut o, &layout::COMMAND_FD, "Emulator", "Rig");
    message(&mut o, &layout::MEASUREMENT_A, "Rig", "Emulator");
    message(&mut o, &layout::MEASUREMENT_B, "Rig", "Emulator");
    message(&mut o, &layout::MEASUREMENT_FD, "Rig", "Emulator");
    o.push_str(
        "CM_ \"catenary pantograph rig link. Identifiers are for pantograph channel 0: \
channel i (0-15) uses ID + i. Classic: a measurement is RigMeasurementA + RigMeasurementB \
with the same Counter; FD: one frame per message. The most negative raw value of a signed \
signal (the largest of CwHeight) means not-a-number. Status = the low 8 bits of StatusFlags: \
bit0 VALID, bit1 ESTOP, bit2 ACTUATOR_FAULT, bit3 SATURATED, bit4 SENSOR_FAULT, \
bit5 FORCE_LIMIT, bit6 LINK_DEGRADED, bit7 NOT_READY.\";\n",
    );
    for (id, text) in [
        (
            layout::ID_HEARTBEAT_EMULATOR,
            "Heartbeat / E-stop from the emulator (EStop = 1 requests an emergency stop).",
        ),
        (layout::ID_HEARTBEAT_RIG, "Heartbeat / E-stop from the rig."),
        (
            layout::ID_COMMAND,
            "Emulator to rig, once per cycle. Mode 1 = track CwHeight (+ CwVelocity feed-forward), 2 = track ContactForceSetpoint.",
        ),
        (layout::ID_COMMAND_FD, "CAN FD command, once per cycle."),
        (
            layout::ID_MEASUREMENT_A,
            "Rig to emulator, once per cycle, first half.",
        ),
        (
            layout::ID_MEASUREMENT_B,
            "Rig to emulator, once per cycle, second half (same Counter as A).",
        ),
        (
            layout::ID_MEASUREMENT_FD,
            "CAN FD measurement, once per cycle.",
        ),
    ] {
        o.push_str(&format!("CM_ BO_ {id} \"{text}\";\n"));
    }
    o.push_str(
        "BA_DEF_ BO_ \"VFrameFormat\" ENUM \"StandardCAN\",\"ExtendedCAN\",\"reserved\",\"reserved\",\
\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\
\"reserved\",\"reserved\",\"reserved\",\"StandardCAN_FD\",\"ExtendedCAN_FD\";\n",
    );
    o.push_str("BA_DEF_DEF_ \"VFrameFormat\" \"StandardCAN\";\n");
    for l in [layout::COMMAND_FD, layout::MEASUREMENT_FD] {
        o.push_str(&format!("BA_ \"VFrameFormat\" BO_ {} 14;\n", l.id_base));
    }
    o.push_str(&format!(
        "VAL_ {} Mode 1 \"CwHeight\" 2 \"ContactForce\" ;\nVAL_ {} Mode 1 \"CwHeight\" 2 \"ContactForce\" ;\n",
        layout::ID_COMMAND,
        layout::ID_COMMAND_FD
    ));
    o
}
