"""Cyclone DDS peer watching a Rust node (tests/src/bin/runtime_probe.rs) from outside:

- writes rosgraph_msgs/Clock on rt/clock (best effort, 10 Hz) at 1234.5 s simulated time;
- reads rcl_interfaces/Log on rt/rosout and waits for the node's `PROBE_LOG` line;
- then watches the Clock writer's matched readers: when the node leaves (SIGTERM → clean
  drop) the count must fall to zero well before a DDS lease would expire.

Prints `OK rosout <msg>` and `OK left <seconds>`; exit 0 when both happen, 1 on a wrong value,
2 on timeout (25 s).
"""
import sys
import time
from dataclasses import dataclass

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl import types
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from ros_types import Time, domain_id


@dataclass
class Clock(IdlStruct, typename="rosgraph_msgs::msg::dds_::Clock_"):
    clock: Time


@dataclass
class Log(IdlStruct, typename="rcl_interfaces::msg::dds_::Log_"):
    stamp: Time
    level: types.uint8
    name: str
    msg: str
    file: str
    function: str
    line: types.uint32


DEADLINE = time.time() + 25.0
dp = DomainParticipant(domain_id())
clock_writer = DataWriter(
    dp,
    Topic(dp, "rt/clock", Clock),
    qos=Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(1)),
)
log_reader = DataReader(
    dp,
    Topic(dp, "rt/rosout", Log),
    qos=Qos(
        Policy.Reliability.Reliable(duration(seconds=1)),
        Policy.Durability.Volatile,
        Policy.History.KeepLast(100),
    ),
)
print("READY", flush=True)

seen_log = None
seen_match = False
while time.time() < DEADLINE:
    clock_writer.write(Clock(clock=Time(sec=1234, nanosec=500_000_000)))
    for s in log_reader.take(50):
        if "PROBE_LOG" in s.msg:
            if s.name != "runtime_probe" or s.level != 20:
                print(f"BAD rosout name={s.name!r} level={s.level}", flush=True)
                sys.exit(1)
            if "1234.5" not in s.msg:
                print(f"BAD rosout msg {s.msg!r}", flush=True)
                sys.exit(1)
            if seen_log is None:
                seen_log = time.time()
                print(f"OK rosout {s.msg}", flush=True)
    matched = len(clock_writer.get_matched_subscriptions())
    if matched > 0:
        seen_match = True
    if seen_log is not None and seen_match and matched == 0:
        print(f"OK left {time.time() - seen_log:.2f}", flush=True)
        sys.exit(0)
    time.sleep(0.1)
print(f"TIMEOUT seen_log={seen_log is not None} seen_match={seen_match}", flush=True)
sys.exit(2)
