#!/usr/bin/env python3
"""Print the left arm's external joint torques (tau_e) from a running `wbe serve`.

An independent DDS client: it uses only the `cyclonedds` package from PyPI and the ROS 2
message layout, written by hand below (no wbe code, no generated types). If its types differ
from wbe's in any way, DDS never connects and this prints nothing.

    CYCLONEDDS_URI=file://$PWD/config/cyclonedds-loopback.xml \
        python3 docs/examples/left_arm_tau_e.py --count 10

Each sample is printed as one JSON line: {"stamp": t, "name": [...], "effort": [...]}.
Exit status 0 when --count samples arrived, 1 on --timeout.
"""

import argparse
import json
import sys
import time
from dataclasses import dataclass

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.annotations import final
from cyclonedds.idl.types import float64, int32, sequence, uint32
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration


# ROS 2's builtin_interfaces/Time, std_msgs/Header and sensor_msgs/JointState, under the DDS
# type names ROS 2 uses. @final and XCDR1 (below) are what ROS 2 and wbe put on the wire.
@final
@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


@final
@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@final
@dataclass
class JointState(IdlStruct, typename="sensor_msgs::msg::dds_::JointState_"):
    header: Header
    name: sequence[str]
    position: sequence[float64]
    velocity: sequence[float64]
    effort: sequence[float64]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--domain", type=int, default=0, help="DDS domain id (dds.domain_id)")
    parser.add_argument("--prefix", default="rt/wbe/", help="wbe's topic prefix (dds.topic_prefix)")
    parser.add_argument("--limb", default="left_arm")
    parser.add_argument("--count", type=int, default=0, help="exit after this many (0: forever)")
    parser.add_argument("--timeout", type=float, default=0.0, help="give up after this many s")
    args = parser.parse_args()

    participant = DomainParticipant(args.domain)
    topic = Topic(participant, f"{args.prefix}{args.limb}/external_torques", JointState)
    qos = Qos(
        Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
        Policy.History.KeepLast(16),
        Policy.DataRepresentation(use_cdrv0_representation=True),
    )
    reader = DataReader(participant, topic, qos=qos)
    print(f"left_arm_tau_e: subscribed to {topic.name}", file=sys.stderr, flush=True)

    received = 0
    matched = False
    start = time.monotonic()
    while args.count == 0 or received < args.count:
        if args.timeout > 0 and time.monotonic() - start > args.timeout:
            print(f"left_arm_tau_e: {received} samples in {args.timeout} s", file=sys.stderr)
            return 1
        if not matched and reader.get_subscription_matched_status().current_count > 0:
            matched = True
            print("left_arm_tau_e: matched a publisher", file=sys.stderr, flush=True)
        samples = reader.take(N=16)
        if not samples:
            time.sleep(0.002)
            continue
        for s in samples:
            stamp = s.header.stamp.sec + 1e-9 * s.header.stamp.nanosec
            print(json.dumps({"stamp": stamp, "name": list(s.name), "effort": list(s.effort)}),
                  flush=True)
            received += 1
            if args.count and received >= args.count:
                break
    return 0


if __name__ == "__main__":
    sys.exit(main())
