#!/usr/bin/env python3
"""`wbe replay --input bag.mcap` against the JSONL replay, with independent MCAP tools.

  1. `wbe sim` logs a short scenario (JSONL: q, dq, ddq, base, ft per step).
  2. mcap-ros2-support's writer (not wbe) turns the log into a ROS 2 bag: JointState, Imu and
     one WrenchStamped per F/T sensor on /icub/..., every message stamped with its step's time.
  3. The JSONL reference: the same samples, with ddq and the angular acceleration replaced by
     the backward differences a ROS bag implies (serve's rule: a JointState carries no
     accelerations) and t by the stamp's seconds.
  4. `wbe replay --input bag.mcap` must equal `wbe replay --input reference.jsonl` (<= 1e-12),
     line for line.
  5. `wbe replay --input bag.mcap --output est.mcap`: the MCAP wbe writes is read by `mcap`
     with `mcap-ros2-support` and by `rosbags`; every message decodes, its stamps are the joint
     states', its values those of the JSONL output.
  6. A cut copy of the bag is read as far as it is valid, with the rest reported; a bag whose
     joint-state topic has the wrong type is an error naming the topic.

    bag_replay_test.py WBE SOURCE_DIR WORK_DIR
"""
import json
import math
import os
import shutil
import subprocess
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from mcap_ros2.writer import Writer

WBE, SOURCE, WORK = sys.argv[1], sys.argv[2], sys.argv[3]
SCENARIO = os.path.join(SOURCE, "config/scenarios/push_left_hand.yaml")
CONFIG = os.path.join(SOURCE, "config/icub.yaml")
DURATION = "0.6"
SEP = "=" * 80

# ROS 2 interface field lists (what rosbag2 stores as ros2msg), written for this test.
HEADER = "builtin_interfaces/Time stamp\nstring frame_id\n"
TIME = "int32 sec\nuint32 nanosec\n"
VEC3 = "float64 x\nfloat64 y\nfloat64 z\n"
QUAT = "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"


def msgdef(body, deps):
    return body + "".join(f"{SEP}\nMSG: {name}\n{text}" for name, text in deps)


JOINT_STATE = msgdef("std_msgs/Header header\nstring[] name\nfloat64[] position\n"
                     "float64[] velocity\nfloat64[] effort\n",
                     [("std_msgs/msg/Header", HEADER), ("builtin_interfaces/msg/Time", TIME)])
IMU = msgdef("std_msgs/Header header\ngeometry_msgs/Quaternion orientation\n"
             "float64[9] orientation_covariance\ngeometry_msgs/Vector3 angular_velocity\n"
             "float64[9] angular_velocity_covariance\ngeometry_msgs/Vector3 linear_acceleration\n"
             "float64[9] linear_acceleration_covariance\n",
             [("std_msgs/msg/Header", HEADER), ("builtin_interfaces/msg/Time", TIME),
              ("geometry_msgs/msg/Quaternion", QUAT), ("geometry_msgs/msg/Vector3", VEC3)])
WRENCH = msgdef("std_msgs/Header header\ngeometry_msgs/Wrench wrench\n",
                [("std_msgs/msg/Header", HEADER), ("builtin_interfaces/msg/Time", TIME),
                 ("geometry_msgs/msg/Wrench", "geometry_msgs/Vector3 force\n"
                  "geometry_msgs/Vector3 torque\n"),
                 ("geometry_msgs/msg/Vector3", VEC3)])

failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print("FAIL:", what)


def run(args, expect=0):
    p = subprocess.run(args, capture_output=True, text=True, timeout=600)
    if expect is not None and p.returncode != expect:
        print(p.stderr[-3000:])
        raise SystemExit(f"{args[:3]} exited {p.returncode}, expected {expect}")
    return p


def stamp_of(t):
    sec = math.floor(t)
    nsec = int(round((t - sec) * 1e9))
    if nsec >= 1_000_000_000:
        sec, nsec = sec + 1, nsec - 1_000_000_000
    return sec, nsec


def seconds(sec, nsec):
    return float(sec) + 1e-9 * float(nsec)  # as wbe's FromStamp


def vec(v):
    return {"x": v[0], "y": v[1], "z": v[2]}


def write_bag(samples, path, joint_schema_text=JOINT_STATE,
              joint_type="sensor_msgs/msg/JointState", chunk_size=1024 * 1024):
    with open(path, "wb") as f:
        w = Writer(f, chunk_size=chunk_size)
        js = w.register_msgdef(joint_type, joint_schema_text)
        imu = w.register_msgdef("sensor_msgs/msg/Imu", IMU)
        wr = w.register_msgdef("geometry_msgs/msg/WrenchStamped", WRENCH)
        for i, s in enumerate(samples):
            sec, nsec = stamp_of(s["t"])
            ns = sec * 1_000_000_000 + nsec
            header = {"stamp": {"sec": sec, "nanosec": nsec}, "frame_id": ""}
            base = s["base"]
            w.write_message("/icub/imu", imu, {
                "header": header, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
                "orientation_covariance": [-1.0] + [0.0] * 8,
                "angular_velocity": vec(base.get("angular_velocity", [0, 0, 0])),
                "angular_velocity_covariance": [0.0] * 9,
                "linear_acceleration": vec(base["proper_acceleration"]),
                "linear_acceleration_covariance": [0.0] * 9}, ns, ns, i)
            for sensor, v in s["ft"].items():
                w.write_message(f"/icub/ft/{sensor}", wr, {
                    "header": header, "wrench": {"force": vec(v[:3]), "torque": vec(v[3:])}},
                    ns, ns, i)
            names = list(s["q"])
            w.write_message("/icub/joint_states", js, {
                "header": header, "name": names, "position": [s["q"][n] for n in names],
                "velocity": [s["dq"].get(n, 0.0) for n in names], "effort": []}, ns, ns, i)
        w.finish()


def reference(samples, path):
    """The JSONL a ROS bag of these samples stands for: stamps' t, differenced ddq and dw."""
    prev = None
    with open(path, "w") as out:
        for s in samples:
            t = seconds(*stamp_of(s["t"]))
            dq = {n: s["dq"].get(n, 0.0) for n in s["q"]}
            w = list(s["base"].get("angular_velocity", [0.0, 0.0, 0.0]))
            if prev is None or not t > prev[0]:
                ddq = {n: 0.0 for n in dq}
                dw = [0.0, 0.0, 0.0]
            else:
                ddq = {n: (dq[n] - prev[1][n]) / (t - prev[0]) for n in dq}
                dw = [(w[k] - prev[2][k]) / (t - prev[0]) for k in range(3)]
            prev = (t, dq, w)
            line = {"t": t, "q": s["q"], "dq": dq, "ddq": ddq,
                    "base": {"proper_acceleration": s["base"]["proper_acceleration"],
                             "angular_velocity": w, "angular_acceleration": dw},
                    "ft": s["ft"]}
            out.write(json.dumps(line) + "\n")


def compare(a_path, b_path, tolerance):
    a = [json.loads(x) for x in open(a_path).read().splitlines()]
    b = [json.loads(x) for x in open(b_path).read().splitlines()]
    check(len(a) == len(b) and len(a) > 0, f"{len(a)} lines from the bag, {len(b)} from JSONL")
    worst = 0.0
    for i, (x, y) in enumerate(zip(a, b)):
        check(x["t"] == y["t"], f"line {i + 1}: t {x['t']} != {y['t']}")
        check(set(x) == set(y), f"line {i + 1}: keys {sorted(x)} != {sorted(y)}")
        for key in ("joint_torques", "external_joint_torques", "contact_wrenches"):
            for name, want in y.get(key, {}).items():
                got = x[key][name]
                pairs = zip(got, want) if isinstance(want, list) else [(got, want)]
                for g, wv in pairs:
                    if g is None or wv is None:
                        check(g is None and wv is None, f"line {i + 1}: {key}.{name} null")
                        continue
                    worst = max(worst, abs(g - wv))
    check(worst <= tolerance, f"largest difference {worst} > {tolerance}")
    return worst, len(a)


def main():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    log = os.path.join(WORK, "sim.jsonl")
    run([WBE, "sim", "--scenario", SCENARIO, "--log", log, "--duration", DURATION, "--fast"])
    samples = [json.loads(x) for x in open(log).read().splitlines()]
    bag = os.path.join(WORK, "run.mcap")
    write_bag(samples, bag)
    ref = os.path.join(WORK, "reference.jsonl")
    reference(samples, ref)

    est_bag = os.path.join(WORK, "from_bag.jsonl")
    est_ref = os.path.join(WORK, "from_jsonl.jsonl")
    run([WBE, "replay", "--config", CONFIG, "--input", bag, "--output", est_bag])
    run([WBE, "replay", "--config", CONFIG, "--input", ref, "--output", est_ref])
    worst, n = compare(est_bag, est_ref, 1e-12)
    print(f"bag vs JSONL replay: {n} lines, largest difference {worst:.3g}")

    # A rosbag2 directory holding the same file.
    bagdir = os.path.join(WORK, "bagdir")
    os.makedirs(bagdir)
    shutil.copy(bag, os.path.join(bagdir, "run_0.mcap"))
    with open(os.path.join(bagdir, "metadata.yaml"), "w") as f:
        f.write("rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: mcap\n"
                "  relative_file_paths:\n    - run_0.mcap\n")
    est_dir = os.path.join(WORK, "from_dir.jsonl")
    run([WBE, "replay", "--config", CONFIG, "--input", bagdir, "--output", est_dir])
    check(open(est_dir).read() == open(est_bag).read(), "the rosbag2 directory replays the same")

    # wbe's own MCAP output, read by the independent readers.
    out_mcap = os.path.join(WORK, "estimates.mcap")
    run([WBE, "replay", "--config", CONFIG, "--input", bag, "--output", out_mcap])
    jsonl = [json.loads(x) for x in open(est_bag).read().splitlines()]
    stamps = [stamp_of(s["t"]) for s in samples]
    limbs = {}
    with open(out_mcap, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        check(header.profile == "ros2", f"profile {header.profile}")
        summary = reader.get_summary()
        check(summary is not None and summary.statistics is not None, "a summary with statistics")
        check(len(summary.chunk_indexes) > 0, "chunk indexes in the summary")
        count = 0
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            count += 1
            check(channel.message_encoding == "cdr" and schema.encoding == "ros2msg",
                  f"{channel.topic}: encodings")
            check("offered_qos_profiles" in channel.metadata, f"{channel.topic}: qos metadata")
            limbs.setdefault(channel.topic, []).append(decoded)
        check(count == summary.statistics.message_count, "every message decoded")
    left = limbs.get("/wbe/left_arm/external_torques", [])
    check(len(left) == len(jsonl), f"{len(left)} left-arm messages for {len(jsonl)} estimates")
    for i, (m, est) in enumerate(zip(left, jsonl)):
        check((m.header.stamp.sec, m.header.stamp.nanosec) == stamps[i], f"stamp {i}")
        for name, value in zip(m.name, m.effort):
            want = est["external_joint_torques"][name]
            check(want is not None and value == want, f"message {i}: {name} {value} != {want}")
    contacts = limbs.get("/wbe/contacts/l_hand", [])
    check(len(contacts) == len(jsonl), "one l_hand contact per estimate")
    if contacts:
        f = contacts[-1].wrench.force
        check([f.x, f.y, f.z] == jsonl[-1]["contact_wrenches"]["l_hand"][:3], "l_hand force")

    # rosbags reads the same file.
    from rosbags.highlevel import AnyReader
    from pathlib import Path
    rb_count = 0
    with AnyReader([Path(out_mcap)]) as r:
        for connection, timestamp, raw in r.messages():
            msg = r.deserialize(raw, connection.msgtype)
            rb_count += 1
            if connection.topic == "/wbe/joint_torques" and rb_count < 50:
                check(len(msg.effort) == len(msg.name) > 20, "rosbags: joint torques")
    check(rb_count == count, f"rosbags read {rb_count} of {count} messages")

    # A cut bag (of small chunks): read as far as valid, the rest reported, exit 1.
    chunked = os.path.join(WORK, "chunked.mcap")
    write_bag(samples, chunked, chunk_size=32 * 1024)
    data = open(chunked, "rb").read()
    cut = os.path.join(WORK, "cut.mcap")
    with open(cut, "wb") as f:
        f.write(data[: len(data) * 2 // 3])
    p = run([WBE, "replay", "--config", CONFIG, "--input", cut, "--output",
             os.path.join(WORK, "cut.jsonl")], expect=1)
    lines = open(os.path.join(WORK, "cut.jsonl")).read().splitlines()
    check(0 < len(lines) < len(jsonl), f"cut bag: {len(lines)} lines")
    check("is cut" in p.stderr or "cut record" in p.stderr, "cut bag: reported")
    check(lines == open(est_bag).read().splitlines()[: len(lines)], "cut bag: same estimates")

    # The wrong type on the joint-state topic: an error naming the topic.
    wrong = os.path.join(WORK, "wrong.mcap")
    write_bag(samples[:5], wrong, joint_schema_text=IMU, joint_type="sensor_msgs/msg/Imu")
    p = run([WBE, "replay", "--config", CONFIG, "--input", wrong, "--output", os.devnull],
            expect=2)
    check("/icub/joint_states" in p.stderr and "sensor_msgs/msg/JointState" in p.stderr,
          f"wrong type: {p.stderr.strip()}")

    print(f"{len(failures)} failed" if failures else "bag replay: all checks passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
