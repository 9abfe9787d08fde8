#!/usr/bin/env python3
"""The located contact over DDS (issue 12): `wbe serve` with estimator.localisation on both
arms, fed by `wbe sim --dds --lockstep` poking the left forearm (two seeded pokes drawn on its
collision surface); a Python subscriber (PyPI cyclonedds, scripts/wbe_dds_types.py) reads
rt/wbe/located/l_upper_arm (WrenchStamped), .../point (PointStamped) and the left arm's tau_e.
Checks, at full force: frame_id is l_forearm, the point within 2 cm of the truth (from the same
scenario run without DDS: the pokes are seeded), the force within 10 % of the truth's, the
wrist joints' tau_e within 0.05 N m of the truth's (l_wrist_prosup turns the forearm, so it
carries the poke; pitch and yaw are beyond it: zero); nothing located (frame_id "") before the
first poke. `wbe serve --record` records the run meanwhile; the MCAP file is then decoded by
two independent readers (mcap with mcap-ros2-support, and rosbags): every step's located
wrench and point are in it, and are exactly what the subscriber read (frame_id, values).

usage: located_test.py WBE_EXE SOURCE_DIR DOMAIN   (CYCLONEDDS_URI, PYTHONPATH from ctest)
"""

import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from wbe_test import fail  # noqa: E402

PATIENCE = 60.0
POINT_TOLERANCE = 0.02   # [m] the goal for this test
WRIST_TOLERANCE = 0.05   # [N m]
WRISTS = ["l_wrist_prosup", "l_wrist_pitch", "l_wrist_yaw"]


def main():
    wbe, source, domain = sys.argv[1], sys.argv[2], int(sys.argv[3])
    sys.path.insert(0, os.path.join(source, "scripts"))
    try:
        from cyclonedds.core import Policy, Qos
        from cyclonedds.domain import DomainParticipant
        from cyclonedds.sub import DataReader
        from cyclonedds.topic import Topic
        from cyclonedds.util import duration
        from wbe_dds_types import JointState, PointStamped, WrenchStamped
    except ImportError as e:
        fail(f"{e}: run scripts/setup.sh (it installs cyclonedds into .deps/python)")
    tmp = tempfile.mkdtemp(prefix="wbe_located_")
    # The configuration: config/icub.yaml with localisation on both arms.
    with open(os.path.join(source, "config", "icub.yaml")) as f:
        text = f.read()
    text = text.replace("\nestimator:\n", "\nestimator:\n  localisation:\n    enabled: true\n"
                        "    sub_models: [l_upper_arm, r_upper_arm]\n"
                        "    force_noise: 0.05\n    moment_noise: 0.005\n    lever: 0.6\n", 1)
    text = text.replace("\n  motors: motors.yaml\n",
                        f"\n  motors: {os.path.join(source, 'config', 'motors.yaml')}\n", 1)
    config = os.path.join(tmp, "icub.yaml")
    with open(config, "w") as f:
        f.write(text)
    # The scenario: pokes_fixed.yaml's robot, two pokes on the left forearm.
    with open(os.path.join(source, "config", "scenarios", "pokes_fixed.yaml")) as f:
        scen = f.read()
    head = scen.split("\npokes:\n")[0]
    head = head.replace("actuators: ../actuators.yaml",
                        f"actuators: {os.path.join(source, 'config', 'actuators.yaml')}")
    head = head.replace("duration: 90.0", "duration: 1.3")
    scenario = os.path.join(tmp, "poke_forearm.yaml")
    with open(scenario, "w") as f:
        f.write(head + "\npokes:\n  links: [l_forearm]\n  per_link: 2\n  seed: 3\n"
                "  start: 0.3\n  ramp: 0.05\n  hold: 0.3\n  gap: 0.1\nsensors:\n  seed: 1\n"
                "  ft: {stddev: [0.05, 0.05, 0.05, 0.005, 0.005, 0.005]}\n")
    # The truth: the same scenario without DDS (seeded: the same pokes).
    truth_log = os.path.join(tmp, "truth.jsonl")
    run = subprocess.run([wbe, "sim", "--scenario", scenario, "--log", truth_log],
                         capture_output=True, text=True, timeout=PATIENCE)
    if run.returncode != 0:
        fail(f"wbe sim: {run.stderr}")
    truth = {}
    with open(truth_log) as f:
        for line in f:
            row = json.loads(line)
            poke = row["truth"]["poke"]
            if poke is not None:
                poke["tau_e"] = row["truth"]["external_joint_torques"]
            truth[round(row["t"] * 1000)] = poke

    recording = os.path.join(tmp, "located.mcap")
    serve = subprocess.Popen([wbe, "serve", "--config", config, "--domain", str(domain),
                              "--record", recording], stderr=subprocess.PIPE, text=True)
    participant = DomainParticipant(domain)
    qos = Qos(Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
              Policy.History.KeepLast(4096),
              Policy.DataRepresentation(use_cdrv0_representation=True))
    readers = {
        "point": DataReader(participant, Topic(participant, "rt/wbe/located/l_upper_arm/point",
                                               PointStamped), qos=qos),
        "wrench": DataReader(participant, Topic(participant, "rt/wbe/located/l_upper_arm",
                                                WrenchStamped), qos=qos),
        "tau": DataReader(participant, Topic(participant, "rt/wbe/left_arm/external_torques",
                                             JointState), qos=qos),
    }
    got = {k: {} for k in readers}
    done = threading.Event()

    def pump():
        while not done.is_set():
            idle = True
            for k, r in readers.items():
                for s in r.take(N=256):
                    idle = False
                    got[k][round(1000 * (s.header.stamp.sec + 1e-9 * s.header.stamp.nanosec))] = s
            if idle:
                time.sleep(0.002)

    thread = threading.Thread(target=pump, daemon=True)
    thread.start()
    start = time.monotonic()
    while any(r.get_subscription_matched_status().current_count == 0 for r in readers.values()):
        if time.monotonic() - start > PATIENCE or serve.poll() is not None:
            fail("the subscriber never matched wbe serve's located writers", serve)
        time.sleep(0.01)
    # The live view beside it (scripts/wbe_view.py, not a terminal: one block per refresh).
    # Its output goes to a file: a pipe read only at the end would fill and block it.
    view_file = open(os.path.join(tmp, "view.txt"), "w+")
    view = subprocess.Popen([sys.executable, os.path.join(source, "scripts", "wbe_view.py"),
                             "--config", config, "--domain", str(domain), "--rate", "100"],
                            stdout=view_file, stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)  # the view's discovery
    sim = subprocess.run([wbe, "sim", "--dds", "--lockstep", "--config", config,
                          "--domain", str(domain), "--scenario", scenario],
                         capture_output=True, text=True, timeout=PATIENCE * 4)
    sys.stderr.write(sim.stderr)
    if sim.returncode != 0:
        fail(f"wbe sim --dds exited with {sim.returncode}", serve)
    steps = len(truth)
    while time.monotonic() - start < PATIENCE and any(len(g) < steps for g in got.values()):
        time.sleep(0.01)
    done.set()
    thread.join()
    time.sleep(0.2)
    view.send_signal(signal.SIGINT)
    _, view_err = view.communicate(timeout=PATIENCE)
    view_file.seek(0)
    view_out = view_file.read()
    if view.returncode != 0:
        fail(f"wbe_view.py exited with {view.returncode}: {view_err}", serve)
    # What the view showed: the arm's sub-model located on the forearm during the pokes, and
    # nothing located on it at some other refresh (the arm at rest before the first poke).
    shown = [line.split() for line in view_out.splitlines()
             if line.strip().startswith("l_upper_arm ")]
    on_forearm = sum(1 for w in shown if w[1:3] == ["on", "l_forearm"])
    nothing = sum(1 for w in shown if w[1:3] == ["nothing", "located"])
    print(f"wbe_view.py: {len(shown)} refreshes of l_upper_arm, {on_forearm} on l_forearm, "
          f"{nothing} with nothing located")
    if on_forearm == 0 or nothing == 0 or any(w[1] not in ("on", "nothing", "(nothing")
                                              for w in shown):
        fail(f"the live view did not show the located contact: {view_out[-3000:]}", serve)
    serve.send_signal(signal.SIGINT)
    serve.wait(timeout=PATIENCE)
    if serve.returncode != 0:
        fail(f"wbe serve exited with {serve.returncode}: {serve.stderr.read()}")

    at_full, quiet, worst_point, worst_wrist, worst_force = 0, 0, 0.0, 0.0, 0.0
    for ms, poke in truth.items():
        p, w, tau = got["point"].get(ms), got["wrench"].get(ms), got["tau"].get(ms)
        if p is None or w is None or tau is None:
            fail(f"no located point, wrench or tau_e for t = {ms} ms "
                 f"({[len(g) for g in got.values()]} samples of {steps})")
        if poke is None:
            if 50 <= ms < 300:  # before the first poke, after the start-up transient
                quiet += 1
                if p.header.frame_id != "":
                    fail(f"t = {ms} ms: located on {p.header.frame_id} while nothing touches")
            continue
        f_true = math.sqrt(sum(x * x for x in poke["force"]))
        before = truth.get(ms - 1)
        if before is None or before["force"] != poke["force"]:
            continue  # on a ramp: the hold is where the force stays put
        at_full += 1
        if p.header.frame_id != "l_forearm" or w.header.frame_id != "l_forearm":
            fail(f"t = {ms} ms: located on '{p.header.frame_id}', the poke is on l_forearm")
        err = math.dist([p.point.x, p.point.y, p.point.z], poke["point"])
        worst_point = max(worst_point, err)
        force = [w.wrench.force.x, w.wrench.force.y, w.wrench.force.z]
        worst_force = max(worst_force, math.dist(force, poke["force"]) / f_true)
        effort = dict(zip(tau.name, tau.effort))
        worst_wrist = max(worst_wrist, max(abs(effort[j] - poke["tau_e"][j]) for j in WRISTS))
    print(f"{at_full} samples at full force: point error <= {1000 * worst_point:.2f} mm, "
          f"force error <= {100 * worst_force:.1f} %, wrist tau_e error <= {worst_wrist:.4f} N m; "
          f"{quiet} quiet samples with nothing located")
    if at_full < 400 or quiet < 200:
        fail("too few samples checked")
    if worst_point > POINT_TOLERANCE:
        fail(f"point error {worst_point} m > {POINT_TOLERANCE}")
    if worst_force > 0.1:
        fail(f"force error {worst_force}")
    if worst_wrist > WRIST_TOLERANCE:
        fail(f"wrist tau_e {worst_wrist} N m > {WRIST_TOLERANCE}")
    check_recording(recording, got, steps)
    print("PASS")


def check_recording(path, got, steps):
    """The run as `wbe serve --record` wrote it, read by mcap + mcap-ros2-support and by
    rosbags: every step's located wrench and point, equal to what the subscriber read."""
    try:
        from mcap.reader import make_reader
        from mcap_ros2.decoder import DecoderFactory
        from pathlib import Path
        from rosbags.highlevel import AnyReader
    except ImportError as e:
        fail(f"{e}: run scripts/setup.sh (it installs mcap, mcap-ros2-support and rosbags)")
    topics = {"/wbe/located/l_upper_arm": "wrench", "/wbe/located/l_upper_arm/point": "point"}
    recorded = {k: {} for k in topics.values()}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, _, m in reader.iter_decoded_messages(topics=list(topics)):
            key = topics[channel.topic]
            want = {"wrench": "geometry_msgs/msg/WrenchStamped",
                    "point": "geometry_msgs/msg/PointStamped"}[key]
            if schema.name != want:
                fail(f"{path}: {channel.topic} has schema {schema.name}, not {want}")
            recorded[key][round(1000 * (m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec))] = m
    counts = {}
    with AnyReader([Path(path)]) as r:
        for connection, _, raw in r.messages(
                connections=[c for c in r.connections if c.topic in topics]):
            m = r.deserialize(raw, connection.msgtype)
            counts[connection.topic] = counts.get(connection.topic, 0) + 1
            key = topics[connection.topic]
            ms = round(1000 * (m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec))
            mine = recorded[key].get(ms)
            if mine is None or m.header.frame_id != mine.header.frame_id:
                fail(f"{path}: rosbags and mcap disagree on {connection.topic} at {ms} ms")
    for topic, key in topics.items():
        if len(recorded[key]) != steps or counts.get(topic) != steps:
            fail(f"{path}: {len(recorded[key])} (mcap) and {counts.get(topic)} (rosbags) "
                 f"messages on {topic}, not one per step ({steps})")
        for ms, m in recorded[key].items():
            s = got[key].get(ms)
            if s is None or m.header.frame_id != s.header.frame_id:
                fail(f"{path}: {topic} at {ms} ms: frame_id '{m.header.frame_id}' recorded, "
                     f"the subscriber read {None if s is None else repr(s.header.frame_id)}")
            if key == "point":
                same = [m.point.x, m.point.y, m.point.z] == [s.point.x, s.point.y, s.point.z]
            else:
                same = ([m.wrench.force.x, m.wrench.force.y, m.wrench.force.z,
                         m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z] ==
                        [s.wrench.force.x, s.wrench.force.y, s.wrench.force.z,
                         s.wrench.torque.x, s.wrench.torque.y, s.wrench.torque.z])
            if not same:
                fail(f"{path}: {topic} at {ms} ms: the recorded values differ from the "
                     f"subscriber's")
    located = sum(1 for m in recorded["point"].values() if m.header.frame_id == "l_forearm")
    print(f"{path}: {steps} steps of the located wrench and point, decoded by mcap and "
          f"rosbags, equal to the subscriber's; {located} located on l_forearm")


if __name__ == "__main__":
    main()
