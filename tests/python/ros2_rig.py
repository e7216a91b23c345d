"""A ROS 2 test rig played by Eclipse Cyclone DDS (PyPI `cyclonedds`), not by our code.

Speaks catenary's ROS 2 topics as plain DDS: the topic and type names are the ROS 2 mangled
ones (`rt/<ns>/pantograph_<i>/command`, `catenary_msgs::msg::dds_::RigCommand_`), QoS is ROS 2
sensor data (best effort, volatile, keep last 5). For every command it receives it answers with
one measurement of a lumped pantograph head (mass, damper, uplift force) pressed against the
commanded contact-wire height through a contact spring.

Cyclone is confined to the loopback interface: when CYCLONEDDS_URI is unset, cyclone_loopback.py sets it
to `lo` only (multicast on lo, unicast discovery to 127.0.0.1).

Prints one JSON object per channel on exit (counters), then exits 0; exits 2 when no command
arrived before --startup-timeout-s.
"""

import argparse
import json
import math
import os
import sys
import time
from dataclasses import dataclass

import cyclone_loopback  # noqa: E402,F401  (before cyclonedds: CYCLONEDDS_URI)

from cyclonedds.core import Policy, Qos, ReadCondition, SampleState, ViewState, InstanceState, WaitSet  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.idl import IdlStruct  # noqa: E402
from cyclonedds.idl.types import float64, uint32, uint64  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402


@dataclass
class RigCommand_(IdlStruct, typename="catenary_msgs::msg::dds_::RigCommand_"):
    seq: uint64
    timestamp_ns: uint64
    status: uint32
    pantograph: uint32
    mode: uint32
    cw_height_m: float64
    cw_velocity_mps: float64
    contact_force_n: float64


@dataclass
class RigMeasurement_(IdlStruct, typename="catenary_msgs::msg::dds_::RigMeasurement_"):
    seq: uint64
    timestamp_ns: uint64
    status: uint32
    pantograph: uint32
    head_displacement_m: float64
    head_velocity_mps: float64
    contact_force_n: float64
    actuator_position_m: float64
    actuator_acceleration_mps2: float64


VALID = 1
CW_HEIGHT = 1
CONTACT_FORCE = 2


class Head:
    """Lumped pantograph head: m x'' = F0 - c x' - F_c, F_c = k_c max(0, x - wire)."""

    MASS_KG = 8.0
    DAMPING_NS_PER_M = 60.0
    UPLIFT_N = 120.0
    CONTACT_N_PER_M = 50_000.0

    def __init__(self):
        self.x = None
        self.x_static = None
        self.v = 0.0
        self.wire_v = 0.0
        self.wire = None

    def step(self, cmd, dt_s):
        """Advances dt_s under the command.

        Returns (head displacement from its first, static height; head velocity; contact force;
        actuator position, i.e. the wire height; actuator acceleration), as catenary's simulated
        rig reports them.
        """
        if cmd.mode == CONTACT_FORCE:
            force = cmd.contact_force_n
            if self.x is None:
                self.x = 0.0
            wire = self.x
        else:
            wire = cmd.cw_height_m
            if self.x is None:
                self.x = wire + self.UPLIFT_N / self.CONTACT_N_PER_M
            force = None
        if self.x_static is None:
            self.x_static = self.x
        prev_wire = self.wire if self.wire is not None else wire
        acc = 0.0
        n = max(1, int(math.ceil(dt_s / 2e-4)))
        h = dt_s / n
        for k in range(n):
            w = prev_wire + (wire - prev_wire) * (k + 1) / n
            fc = force if force is not None else self.CONTACT_N_PER_M * max(0.0, self.x - w)
            acc = (self.UPLIFT_N - self.DAMPING_NS_PER_M * self.v - fc) / self.MASS_KG
            self.v += acc * h
            self.x += self.v * h
        fc = force if force is not None else self.CONTACT_N_PER_M * max(0.0, self.x - wire)
        wire_acc = 0.0 if self.wire is None else ((wire - prev_wire) / dt_s - self.wire_v) / dt_s
        self.wire_v = 0.0 if self.wire is None else (wire - prev_wire) / dt_s
        self.wire = wire
        return self.x - self.x_static, self.v, fc, wire, wire_acc


class Channel:
    def __init__(self, dp, ns, index, qos):
        base = f"rt{ns.rstrip('/')}/pantograph_{index}"
        self.index = index
        self.reader = DataReader(dp, Topic(dp, f"{base}/command", RigCommand_, qos=qos), qos=qos)
        self.writer = DataWriter(dp, Topic(dp, f"{base}/measurement", RigMeasurement_, qos=qos), qos=qos)
        self.head = Head()
        self.seq = 0
        self.last_cmd_seq = None
        self.counts = {"channel": index, "commands": 0, "measurements": 0, "gaps": 0, "lost": 0,
                       "duplicates_or_late": 0, "bad": 0, "first_seq": None, "last_seq": None}

    def serve(self, dt_s):
        served = 0
        for cmd in self.reader.take(N=64):
            if not isinstance(cmd, RigCommand_):
                continue
            c = self.counts
            served += 1
            c["commands"] += 1
            if c["first_seq"] is None:
                c["first_seq"] = cmd.seq
            if self.last_cmd_seq is not None:
                if cmd.seq <= self.last_cmd_seq:
                    c["duplicates_or_late"] += 1
                    continue
                if cmd.seq > self.last_cmd_seq + 1:
                    c["gaps"] += 1
                    c["lost"] += cmd.seq - self.last_cmd_seq - 1
            self.last_cmd_seq = cmd.seq
            c["last_seq"] = cmd.seq
            finite = all(math.isfinite(v) for v in (cmd.cw_height_m, cmd.cw_velocity_mps, cmd.contact_force_n))
            if not finite or cmd.mode not in (CW_HEIGHT, CONTACT_FORCE):
                c["bad"] += 1
                continue
            x, v, fc, pos, acc = self.head.step(cmd, dt_s)
            self.seq += 1
            self.writer.write(RigMeasurement_(
                seq=self.seq, timestamp_ns=time.monotonic_ns(), status=VALID,
                pantograph=self.index, head_displacement_m=x, head_velocity_mps=v,
                contact_force_n=fc, actuator_position_m=pos, actuator_acceleration_mps2=acc))
            c["measurements"] += 1
        return served


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--namespace", default="/catenary")
    p.add_argument("--channels", type=int, default=1)
    p.add_argument("--domain", type=int, default=0)
    p.add_argument("--dt-s", type=float, default=1e-3, help="model step per command")
    p.add_argument("--startup-timeout-s", type=float, default=20.0)
    p.add_argument("--idle-exit-s", type=float, default=1.0,
                   help="exit once commands have stopped for this long")
    p.add_argument("--max-s", type=float, default=120.0)
    a = p.parse_args()

    qos = Qos(Policy.Reliability.BestEffort, Policy.Durability.Volatile, Policy.History.KeepLast(5))
    dp = DomainParticipant(a.domain)
    channels = [Channel(dp, a.namespace, i, qos) for i in range(a.channels)]
    ws = WaitSet(dp)
    for ch in channels:
        ws.attach(ReadCondition(ch.reader, SampleState.Any | ViewState.Any | InstanceState.Any))
    print(json.dumps({"ready": True, "cyclonedds_uri": os.environ["CYCLONEDDS_URI"]}), flush=True)

    start = time.monotonic()
    last = None
    while True:
        ws.wait(duration(milliseconds=20))
        if sum(ch.serve(a.dt_s) for ch in channels):
            last = time.monotonic()
        now = time.monotonic()
        if last is None and now - start > a.startup_timeout_s:
            print(json.dumps({"error": "no command before the startup timeout"}), flush=True)
            return 2
        if last is not None and now - last > a.idle_exit_s:
            break
        if now - start > a.max_s:
            break
    for ch in channels:
        print(json.dumps(ch.counts), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
