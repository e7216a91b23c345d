#!/usr/bin/env python3
"""A Python peer of catenary's iceoryx2 transport (PyPI `iceoryx2==0.10.0`).

Roles:

- ``rig``: plays the test rig of ``catenary emulate --link iceoryx2[:PREFIX]``. It answers every
  command with one measurement from a lumped pantograph head (a mass pushed up by its static
  force, held by a frame spring and damper, touching the commanded contact-wire height through
  a penalty spring; in contact-force mode the commanded force acts on the head directly).
- ``monitor``: subscribes to the command and measurement services and prints a summary
  (messages, sequence gaps, duplicates, last values) every second and at the end.

Service names, payload layouts, type names and QoS match ``bridges/src/iceoryx2`` (see
``docs/transports/iceoryx2.md``): iceoryx2 refuses to connect when the type name, size,
alignment or overflow setting differ.

Examples::

    python3 examples/iceoryx2_client.py rig --prefix lab --pantographs 1
    python3 examples/iceoryx2_client.py monitor --prefix lab --duration-s 10

Ends after ``--duration-s``, after ``--idle-s`` without commands once some were seen, or on
Ctrl-C; prints a JSON summary on stdout with ``--json``.
"""

import argparse
import ctypes
import json
import math
import sys
import time

import iceoryx2 as iox2

# QoS shared with bridges/src/iceoryx2/config.rs (`qos`).
SAFE_OVERFLOW = False
HISTORY_SIZE = 0
SUBSCRIBER_MAX_BORROWED_SAMPLES = 2
MAX_PUBLISHERS = 1
MAX_SUBSCRIBERS = 4
MAX_NODES = 8
BUFFER_SIZE = 64

STATUS_VALID = 1 << 0
MODE_CW_HEIGHT = 1
MODE_CONTACT_FORCE = 2


class MeasurementSample(ctypes.Structure):
    """Rig -> emulator: `catenary::MeasurementSample`, 64 bytes, alignment 8."""

    _fields_ = [
        ("seq", ctypes.c_uint64),
        ("timestamp_ns", ctypes.c_uint64),
        ("status", ctypes.c_uint32),
        ("pantograph", ctypes.c_uint32),
        ("head_displacement_m", ctypes.c_double),
        ("head_velocity_mps", ctypes.c_double),
        ("contact_force_n", ctypes.c_double),
        ("actuator_position_m", ctypes.c_double),
        ("actuator_acceleration_mps2", ctypes.c_double),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name, as the Rust side's `#[type_name]`."""
        return "catenary::MeasurementSample"


class CommandSample(ctypes.Structure):
    """Emulator -> rig: `catenary::CommandSample`, 56 bytes, alignment 8."""

    _fields_ = [
        ("seq", ctypes.c_uint64),
        ("timestamp_ns", ctypes.c_uint64),
        ("status", ctypes.c_uint32),
        ("pantograph", ctypes.c_uint32),
        ("mode", ctypes.c_uint32),
        ("reserved", ctypes.c_uint32),
        ("cw_height_m", ctypes.c_double),
        ("cw_velocity_mps", ctypes.c_double),
        ("contact_force_n", ctypes.c_double),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name, as the Rust side's `#[type_name]`."""
        return "catenary::CommandSample"


assert ctypes.sizeof(MeasurementSample) == 64 and ctypes.alignment(MeasurementSample) == 8
assert ctypes.sizeof(CommandSample) == 56 and ctypes.alignment(CommandSample) == 8


def service_name(prefix: str, pantograph: int, topic: str) -> str:
    """`<prefix>/pantograph<i>/<topic>`, as `Iceoryx2Config::service_name`."""
    return f"{prefix}/pantograph{pantograph}/{topic}"


def open_service(node, name: str, payload):
    """Opens or creates a service with the transport's QoS."""
    return (
        node.service_builder(iox2.ServiceName.new(name))
        .publish_subscribe(payload)
        .enable_safe_overflow(SAFE_OVERFLOW)
        .history_size(HISTORY_SIZE)
        .subscriber_max_buffer_size(BUFFER_SIZE)
        .subscriber_max_borrowed_samples(SUBSCRIBER_MAX_BORROWED_SAMPLES)
        .max_publishers(MAX_PUBLISHERS)
        .max_subscribers(MAX_SUBSCRIBERS)
        .max_nodes(MAX_NODES)
        .open_or_create()
    )


def subscriber(service):
    """A subscriber with the transport's buffer size."""
    return service.subscriber_builder().buffer_size(BUFFER_SIZE).create()


def publisher(service):
    """A publisher that discards for a full subscriber instead of blocking."""
    return (
        service.publisher_builder()
        .max_loaned_samples(1)
        .backpressure_strategy(iox2.BackpressureStrategy.DiscardData)
        .create()
    )


def take_into(sub, buffer) -> bool:
    """Copies the next payload out of shared memory into `buffer` (a payload struct) and
    releases the sample at once; False when none was waiting.

    One `memmove` from the sample's address: `from_buffer_copy(sample.payload().contents)`
    builds two ctypes objects per message, which measured about 2 µs of the Python rig's
    round trip."""
    sample = sub.receive()
    if sample is None:
        return False
    ctypes.memmove(ctypes.addressof(buffer), sample.payload_ptr, ctypes.sizeof(buffer))
    sample.delete()
    return True


class Sender:
    """Sends copies of one payload struct through a publisher.

    `Publisher.send_copy` of PyPI iceoryx2 0.10.0 re-checks the payload type with
    `typing.get_origin` and four size/alignment asserts on every call (about 5 µs of the Python
    rig's round trip on the development VM). The type was checked when the service was opened
    and the struct is this script's own, so the sender loans, copies and sends through the
    binding's methods those checks wrap (`__loan_uninit`, `__assume_init`); where a binding
    lacks them it falls back to `send_copy`."""

    def __init__(self, pub, payload):
        self._pub = pub
        self._loan = getattr(pub, "__loan_uninit", None)
        self._address = ctypes.addressof(payload)
        self._payload = payload
        self._size = ctypes.sizeof(payload)

    def send(self) -> int:
        """Sends the payload struct's current contents; the number of subscribers reached."""
        if self._loan is None:
            return self._pub.send_copy(self._payload)
        sample = self._loan()
        ctypes.memmove(sample.payload_ptr, self._address, self._size)
        return getattr(sample, "__assume_init")().send()


class LumpedHead:
    """A pantograph head: mass m, static uplift F0, frame spring k_p and damper c; contact with
    the commanded wire height through the penalty spring k_c (semi-implicit Euler)."""

    def __init__(self, mass_kg=7.0, f0_n=120.0, k_p=2000.0, c=80.0, k_c=50_000.0):
        self.m, self.f0, self.k_p, self.c, self.k_c = mass_kg, f0_n, k_p, c, k_c
        self.y0 = None  # static head height [m], set by the first command
        self.y = 0.0
        self.v = 0.0
        self.a = 0.0
        self.tip = 0.0
        self.tip_v = 0.0
        self.tip_a = 0.0
        self.force = 0.0

    def step(self, cmd, dt_s: float) -> None:
        """Advances by dt_s under command `cmd` (a CommandSample)."""
        if self.y0 is None:
            base = cmd.cw_height_m if cmd.mode == MODE_CW_HEIGHT else 0.0
            self.y0 = base + self.f0 / self.k_c
            self.y = self.y0
            self.tip = cmd.cw_height_m
        if cmd.mode == MODE_CW_HEIGHT:
            v_new = (cmd.cw_height_m - self.tip) / dt_s if dt_s > 0 else 0.0
            self.tip_a = (v_new - self.tip_v) / dt_s if dt_s > 0 else 0.0
            self.tip_v = v_new
            self.tip = cmd.cw_height_m
            self.force = self.k_c * max(0.0, self.y - self.tip)
        else:
            self.force = cmd.contact_force_n
        uplift = self.f0 - self.k_p * (self.y - self.y0)
        self.a = (uplift - self.force - self.c * self.v) / self.m
        self.v += self.a * dt_s
        self.y += self.v * dt_s

    def measure_into(self, m: MeasurementSample, seq: int, pantograph: int) -> None:
        """Writes the measurement of the current state into `m` (one struct per channel,
        reused for every message instead of building one per cycle)."""
        m.seq = seq
        m.timestamp_ns = time.monotonic_ns()
        m.status = STATUS_VALID
        m.pantograph = pantograph
        m.head_displacement_m = self.y - (self.y0 or 0.0)
        m.head_velocity_mps = self.v
        m.contact_force_n = self.force
        m.actuator_position_m = self.tip
        m.actuator_acceleration_mps2 = self.tip_a


def valid_command(cmd, isfinite=math.isfinite) -> bool:
    """Known mode and finite floats (the same checks as the Rust receiver)."""
    return (
        (cmd.mode == MODE_CW_HEIGHT or cmd.mode == MODE_CONTACT_FORCE)
        and isfinite(cmd.cw_height_m)
        and isfinite(cmd.cw_velocity_mps)
        and isfinite(cmd.contact_force_n)
    )


class SeqCounter:
    """Counts messages, gaps (missing sequence numbers) and duplicates or late ones."""

    def __init__(self):
        self.messages = 0
        self.missing = 0
        self.stale = 0
        self.last = None

    def observe(self, seq: int) -> bool:
        """Counts `seq`; True when it is newer than every seen one."""
        self.messages += 1
        if self.last is not None and seq <= self.last:
            self.stale += 1
            return False
        if self.last is not None:
            self.missing += seq - self.last - 1
        self.last = seq
        return True

    def summary(self) -> dict:
        return {"messages": self.messages, "missing": self.missing, "duplicates_or_late": self.stale}


def run_rig(args, node) -> dict:
    channels = []
    for i in range(args.pantographs):
        commands = open_service(node, service_name(args.prefix, i, "command"), CommandSample)
        measurements = open_service(
            node, service_name(args.prefix, i, "measurement"), MeasurementSample
        )
        measurement = MeasurementSample()
        channels.append(
            {
                "index": i,
                # Keep the services alive as long as their ports.
                "services": (commands, measurements),
                "sub": subscriber(commands),
                "pub": Sender(publisher(measurements), measurement),
                "head": LumpedHead(),
                "command": CommandSample(),
                "measurement": measurement,
                "seq": 0,
                "commands": SeqCounter(),
                "rejected": 0,
                "unheard": 0,
                "last_ts": None,
            }
        )
    start = time.monotonic()
    last_command = None
    while True:
        now = time.monotonic()
        if args.duration_s is not None and now - start >= args.duration_s:
            break
        if last_command is not None and now - last_command >= args.idle_s:
            break
        busy = False
        for ch in channels:
            cmd = ch["command"]
            if not take_into(ch["sub"], cmd):
                continue
            busy = True
            last_command = time.monotonic()
            if not valid_command(cmd):
                ch["rejected"] += 1
                continue
            if not ch["commands"].observe(cmd.seq):
                continue
            if ch["last_ts"] is None or cmd.timestamp_ns <= ch["last_ts"]:
                dt_s = args.dt_s
            else:
                dt_s = min((cmd.timestamp_ns - ch["last_ts"]) * 1e-9, 0.01)
            ch["last_ts"] = cmd.timestamp_ns
            ch["head"].step(cmd, dt_s)
            ch["seq"] += 1
            m = ch["measurement"]
            ch["head"].measure_into(m, ch["seq"], ch["index"])
            if args.poison_every > 0 and ch["seq"] % args.poison_every == 0:
                m.contact_force_n = math.nan
            if ch["pub"].send() == 0:
                ch["unheard"] += 1
        if not busy and args.sleep_us > 0:
            time.sleep(args.sleep_us * 1e-6)
    return {
        "role": "rig",
        "prefix": args.prefix,
        "pantographs": [
            {
                "index": ch["index"],
                "commands": ch["commands"].summary(),
                "rejected": ch["rejected"],
                "measurements_sent": ch["seq"],
                "unheard": ch["unheard"],
            }
            for ch in channels
        ],
    }


def run_monitor(args, node) -> dict:
    channels = []
    for i in range(args.pantographs):
        commands = open_service(node, service_name(args.prefix, i, "command"), CommandSample)
        measurements = open_service(
            node, service_name(args.prefix, i, "measurement"), MeasurementSample
        )
        channels.append(
            {
                "index": i,
                "services": (commands, measurements),
                "cmd_sub": subscriber(commands),
                "meas_sub": subscriber(measurements),
                "buffers": {"command": CommandSample(), "measurement": MeasurementSample()},
                "commands": SeqCounter(),
                "measurements": SeqCounter(),
                "last_command": None,
                "last_measurement": None,
            }
        )
    start = time.monotonic()
    next_print = start + 1.0
    last_seen = None
    while True:
        now = time.monotonic()
        if args.duration_s is not None and now - start >= args.duration_s:
            break
        if last_seen is not None and now - last_seen >= args.idle_s:
            break
        busy = False
        for ch in channels:
            for key, sub in (("command", ch["cmd_sub"]), ("measurement", ch["meas_sub"])):
                msg = ch["buffers"][key]
                if not take_into(sub, msg):
                    continue
                busy = True
                last_seen = now
                ch[key + "s"].observe(msg.seq)
                # The buffer is overwritten by the next message: it is always the latest.
                ch["last_" + key] = msg
        if now >= next_print and not args.json:
            next_print += 1.0
            for ch in channels:
                c, m = ch["last_command"], ch["last_measurement"]
                print(
                    f"pantograph{ch['index']}: commands {ch['commands'].messages}"
                    f" (missing {ch['commands'].missing}),"
                    f" measurements {ch['measurements'].messages}"
                    f" (missing {ch['measurements'].missing})"
                    + (f", cw {c.cw_height_m:.4f} m" if c else "")
                    + (f", force {m.contact_force_n:.1f} N" if m else ""),
                    flush=True,
                )
        if not busy and args.sleep_us > 0:
            time.sleep(args.sleep_us * 1e-6)
    return {
        "role": "monitor",
        "prefix": args.prefix,
        "pantographs": [
            {
                "index": ch["index"],
                "commands": ch["commands"].summary(),
                "measurements": ch["measurements"].summary(),
            }
            for ch in channels
        ],
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("role", choices=["rig", "monitor"])
    parser.add_argument("--prefix", default="catenary", help="service-name prefix")
    parser.add_argument("--pantographs", type=int, default=1, help="channels 0..N-1")
    parser.add_argument("--duration-s", type=float, default=None, help="stop after this time")
    parser.add_argument(
        "--idle-s", type=float, default=1.0, help="stop this long after the last message"
    )
    parser.add_argument(
        "--dt-s", type=float, default=1e-3, help="rig step before command timestamps advance"
    )
    parser.add_argument(
        "--sleep-us", type=float, default=0.0, help="sleep when idle (0: busy-poll)"
    )
    parser.add_argument(
        "--poison-every",
        type=int,
        default=0,
        help="rig: every Nth measurement carries a NaN contact force (fault injection; 0: none)",
    )
    parser.add_argument("--json", action="store_true", help="print a JSON summary at the end")
    args = parser.parse_args()
    if args.pantographs < 1:
        parser.error("--pantographs must be >= 1")

    iox2.set_log_level_from_env_or(iox2.LogLevel.Warn)
    node = (
        iox2.NodeBuilder.new()
        .name(iox2.NodeName.new(f"catenary-py-{args.role}"))
        .signal_handling_mode(iox2.SignalHandlingMode.Disabled)
        .create(iox2.ServiceType.Ipc)
    )
    try:
        summary = run_rig(args, node) if args.role == "rig" else run_monitor(args, node)
    except KeyboardInterrupt:
        return 130
    if args.json:
        print(json.dumps(summary))
    else:
        print(json.dumps(summary, indent=2), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
