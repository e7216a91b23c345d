"""A python-can rig behind catenary's socketcand server.

Connects with python-can's `socketcand` interface to HOST:PORT, decodes the
emulator's command frames with cantools from the DBC, and answers each
with a measurement of a lumped pantograph head (a mass on a spring and a
damper, pushed up by a static force, in contact with the commanded
contact-wire height through a contact spring), encoded with cantools.

    python can_socketcand_rig.py HOST PORT DBC [--fd] [--count N] [--timeout-s T]
           [--bad-lines]

Stops after N answered commands, or when no command came for T seconds (for the first
command it waits --first-timeout-s, default 60).
Prints a JSON summary on stdout. With --bad-lines it first sends a few
malformed socketcand elements and frames (to test that the server counts
them), which python-can cannot produce itself, through the raw socket.
"""
import argparse
import json
import time

import can
import cantools

K_CONTACT = 50_000.0  # N/m
M_HEAD = 8.0  # kg
K_HEAD = 5_000.0  # N/m
C_HEAD = 50.0  # N s/m
F_STATIC = 120.0  # N
DT = 1e-3  # s per answered command


def send_bad(bus, meas_a_id):
    """Malformed elements through the interface's own TCP socket (python-can
    cannot produce them), a frame of no channel and a short measurement."""
    raw = bus._SocketCanDaemonBus__socket
    raw.sendall(b"< send 12 1 0 >< bogus >< send 123 2 0 >garbage")
    bus.send(can.Message(arbitration_id=0x7F0, data=b"\x00", is_extended_id=False))
    bus.send(can.Message(arbitration_id=meas_a_id, data=b"\x00" * 3, is_extended_id=False))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("host")
    ap.add_argument("port", type=int)
    ap.add_argument("dbc")
    ap.add_argument("--fd", action="store_true")
    ap.add_argument("--count", type=int, default=0)
    ap.add_argument("--timeout-s", type=float, default=2.0)
    ap.add_argument("--first-timeout-s", type=float, default=60.0)
    ap.add_argument("--bad-lines", action="store_true")
    a = ap.parse_args()
    db = cantools.database.load_file(a.dbc)
    cmd = db.get_message_by_name("RigCommandFd" if a.fd else "RigCommand")
    outs = (
        [db.get_message_by_name("RigMeasurementFd")]
        if a.fd
        else [db.get_message_by_name("RigMeasurementA"), db.get_message_by_name("RigMeasurementB")]
    )
    bus = can.Bus(interface="socketcand", host=a.host, port=a.port, channel="can0")
    heads = {}  # channel -> [base height, z, v]
    answered = 0
    last = time.monotonic()
    counters = []
    while a.count == 0 or answered < a.count:
        try:
            msg = bus.recv(timeout=0.1)
        except (can.CanError, OSError):
            # The emulator closes the connection when its run ends (a reset if our last
            # answers were still unread): the end of the session once we have served it.
            if answered:
                break
            raise
        if msg is None:
            if time.monotonic() - last > (a.timeout_s if answered else a.first_timeout_s):
                break
            continue
        ch = msg.arbitration_id - cmd.frame_id
        if not 0 <= ch < 16 or msg.is_extended_id:
            continue
        last = time.monotonic()
        if a.bad_lines and answered == 0:
            send_bad(bus, outs[0].frame_id + ch)
        c = cmd.decode(bytes(msg.data), decode_choices=False)
        height = c["CwHeight"]
        if ch not in heads:
            # At rest against the first commanded height, pushed up by F_STATIC.
            heads[ch] = [height, height + F_STATIC / (K_CONTACT + K_HEAD), 0.0]
        base, z, v = heads[ch]
        force = max(0.0, K_CONTACT * (z - height))
        acc = (F_STATIC - force - K_HEAD * (z - base) - C_HEAD * v) / M_HEAD
        v += acc * DT
        z += v * DT
        heads[ch] = [base, z, v]
        values = {
            "Counter": c["Counter"],
            "Status": 1,
            "ContactForce": max(-655.0, min(655.0, force)),
            "HeadDisplacement": max(-0.65, min(0.65, z - base)),
            "HeadVelocity": max(-6.5, min(6.5, v)),
            "ActuatorPosition": height,
            "ActuatorAcceleration": max(-163.0, min(163.0, acc)),
        }
        try:
            for m in outs:
                data = m.encode({s.name: values[s.name] for s in m.signals}, scaling=True)
                bus.send(can.Message(arbitration_id=m.frame_id + ch, data=data,
                                     is_extended_id=False, is_fd=a.fd))
        except (can.CanError, OSError):
            break  # the emulator has gone (see above)
        counters.append(c["Counter"])
        answered += 1
    try:
        bus.shutdown()
    except (can.CanError, OSError):
        pass  # already closed by the emulator
    print(json.dumps({"answered": answered, "first_counter": counters[:1], "last_counter": counters[-1:]}))


if __name__ == "__main__":
    main()
