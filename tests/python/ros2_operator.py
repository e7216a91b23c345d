"""An operator of catenary's ROS 2 emulator played by Eclipse Cyclone DDS (PyPI `cyclonedds`).

Calls the emulator's `std_srvs/srv/Trigger` services `<ns>/start` and `<ns>/stop` as
`rmw_cyclonedds` does (DDS topics `rq/<ns>/startRequest` and `rr/<ns>/startReply`, types
`std_srvs::srv::dds_::Trigger_Request_` and `..._Response_`, the request id in a 16-byte header
of the payload: the client's GUID (8 bytes) and a sequence number), and reads the latched state
topic `<ns>/state` (`catenary_msgs/msg/EmulatorState`).

The script waits for the state `armed`, calls start (again every 0.1 s while it is refused: the
emulator accepts it once its arm time has passed and every rig has answered), calls start again (which must be refused:
the run is running), waits --run-s, calls stop, and prints one JSON object: every state seen and
every call's response.

Cyclone is confined to the loopback interface (cyclone_loopback.py sets CYCLONEDDS_URI).
"""

import argparse
import json
import random
import sys
import time
from dataclasses import dataclass

import cyclone_loopback  # noqa: E402,F401  (before cyclonedds: CYCLONEDDS_URI)

from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.idl import IdlStruct  # noqa: E402
from cyclonedds.idl.types import int64, uint8, uint64  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402


@dataclass
class Trigger_Request_(IdlStruct, typename="std_srvs::srv::dds_::Trigger_Request_"):
    # rmw_cyclonedds's request header, then the (empty) request.
    client_guid: uint64
    seq: int64
    structure_needs_at_least_one_member: uint8


@dataclass
class Trigger_Response_(IdlStruct, typename="std_srvs::srv::dds_::Trigger_Response_"):
    client_guid: uint64
    seq: int64
    success: bool
    message: str


@dataclass
class EmulatorState_(IdlStruct, typename="catenary_msgs::msg::dds_::EmulatorState_"):
    cycle: uint64
    state: str
    reason: str


class Service:
    """A `std_srvs/srv/Trigger` client of one service, rmw_cyclonedds style."""

    def __init__(self, dp, ns, name, guid):
        qos = Qos(Policy.Reliability.Reliable(duration(seconds=1)),
                  Policy.Durability.Volatile, Policy.History.KeepLast(10))
        base = f"{ns.rstrip('/')}/{name}"
        self.name = name
        self.guid = guid
        self.seq = 0
        self.writer = DataWriter(dp, Topic(dp, f"rq{base}Request", Trigger_Request_, qos=qos), qos=qos)
        self.reader = DataReader(dp, Topic(dp, f"rr{base}Reply", Trigger_Response_, qos=qos), qos=qos)

    def matched(self):
        return bool(self.writer.get_matched_subscriptions()) and bool(self.reader.get_matched_publications())

    def call(self, timeout_s):
        self.seq += 1
        sent = time.monotonic()
        self.writer.write(Trigger_Request_(client_guid=self.guid, seq=self.seq,
                                           structure_needs_at_least_one_member=0))
        while time.monotonic() - sent < timeout_s:
            for r in self.reader.take(N=16):
                if isinstance(r, Trigger_Response_) and r.client_guid == self.guid and r.seq == self.seq:
                    return {"service": self.name, "success": r.success, "message": r.message,
                            "latency_ms": round(1e3 * (time.monotonic() - sent), 3)}
            time.sleep(0.002)
        return {"service": self.name, "success": None, "message": "no response", "latency_ms": None}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--namespace", default="/catenary")
    p.add_argument("--domain", type=int, default=0)
    p.add_argument("--run-s", type=float, default=1.0, help="time between start and stop")
    p.add_argument("--timeout-s", type=float, default=120.0, help="wait for the armed state")
    a = p.parse_args()

    dp = DomainParticipant(a.domain)
    ns = a.namespace.rstrip("/")
    latched = Qos(Policy.Reliability.Reliable(duration(seconds=1)),
                  Policy.Durability.TransientLocal, Policy.History.KeepLast(1))
    states = DataReader(dp, Topic(dp, f"rt{ns}/state", EmulatorState_, qos=latched), qos=latched)
    guid = random.getrandbits(63)
    start, stop = Service(dp, ns, "start", guid), Service(dp, ns, "stop", guid)
    out = {"states": [], "calls": []}

    def read_states():
        for s in states.take(N=16):
            if isinstance(s, EmulatorState_):
                out["states"].append({"cycle": s.cycle, "state": s.state, "reason": s.reason})

    t0 = time.monotonic()
    while not (out["states"] and out["states"][-1]["state"] == "armed" and start.matched() and stop.matched()):
        if time.monotonic() - t0 > a.timeout_s:
            out["error"] = "the emulator was not seen armed (with its services) before the timeout"
            print(json.dumps(out), flush=True)
            return 2
        time.sleep(0.01)
        read_states()
    # A start is refused until the arm time has passed and every rig has answered: retry.
    first = start.call(5.0)
    out["start_attempts"] = 1
    while first["success"] is False and time.monotonic() - t0 < a.timeout_s:
        time.sleep(0.1)
        first = start.call(5.0)
        out["start_attempts"] += 1
    out["calls"].append(first)
    out["calls"].append(start.call(5.0))
    end = time.monotonic() + a.run_s
    while time.monotonic() < end:
        time.sleep(0.01)
        read_states()
    out["calls"].append(stop.call(5.0))
    end = time.monotonic() + 1.0
    while time.monotonic() < end and not (out["states"] and out["states"][-1]["state"] == "stopped"):
        time.sleep(0.01)
        read_states()
    print(json.dumps(out), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
