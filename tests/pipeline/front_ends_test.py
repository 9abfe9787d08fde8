#!/usr/bin/env python3
"""One estimation cycle for every front end (issue 11): the same sample stream, a `wbe sim` run
of push_left_hand_noisy (tests/sim/fixtures/noisy_ft_push.yaml: a 5 N push on the left hand,
F/T noise on), goes through

  1. `wbe replay` over the plant's JSONL log;
  2. `wbe serve`, fed over DDS in lock-step by `wbe sim --dds --lockstep`, read back from its
     topics by this script (the PyPI cyclonedds package: an independent client);
  3. the experiment rig's in-process front end (pipeline_rig_estimates: the plant, then
     EstimateFromPlant into core::EstimationCycle),

once with `estimator.derivatives: estimate` and once with `input`, and every joint torque,
tau_e and contact wrench of every sample is compared.

  - replay and the rig: identical (bit for bit), in both modes.
  - serve, `estimate`: identical. The filter works on q alone, which DDS carries exactly.
  - serve, `input`: identical. A ROS JointState carries no accelerations; `wbe sim --dds` sends
    the plant's on <input_prefix>dynamic_joint_states (control_msgs/DynamicJointState) with the
    joint state's stamp, and the cycle takes them as carried, as replay takes a line's ddq.
    Without them the service would differentiate dq: one step behind the plant's ddq, which is
    the forward difference of its velocity.

usage: front_ends_test.py WBE_EXE RIG_EXE SOURCE_DIR WORK_DIR DOMAIN
(CYCLONEDDS_URI and PYTHONPATH come from ctest.)
"""

import json
import os
import subprocess
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from wbe_test import fail  # noqa: E402

SCENARIO = "tests/sim/fixtures/noisy_ft_push.yaml"
DURATION = 0.6  # [s]: the push starts at 0.3 s in the fixture (ramp 0.1 s)
PATIENCE = 120.0  # [s] for any wait; reached only when something is broken


def read_jsonl(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def write_config(source, work, derivatives):
    """config/icub.yaml with estimator.derivatives set (and the model found as from source)."""
    with open(os.path.join(source, "config", "icub.yaml")) as f:
        text = f.read()
    assert "  derivatives: input\n" in text, "config/icub.yaml changed: update this test"
    text = text.replace("  derivatives: input\n", f"  derivatives: {derivatives}\n")
    # The copy lives elsewhere: its relative motor description must still be the shipped one.
    assert "  motors: motors.yaml\n" in text, "config/icub.yaml changed: update this test"
    text = text.replace("  motors: motors.yaml\n",
                        f"  motors: {os.path.join(source, 'config', 'motors.yaml')}\n")
    path = os.path.join(work, f"icub_{derivatives}.yaml")
    with open(path, "w") as f:
        f.write(text)
    return path


class Collector:
    """Subscribes to wbe serve's estimate topics and keeps every sample by stamp."""

    def __init__(self, domain, limbs, contacts):
        from cyclonedds.domain import DomainParticipant
        from cyclonedds.sub import DataReader
        from cyclonedds.topic import Topic
        sys.path.insert(0, os.path.join(SOURCE, "scripts"))
        import wbe_dds_types as t
        self.participant = DomainParticipant(int(domain))
        qos = t.reliable_qos(10000)
        self.readers = {}
        self.readers["joint_torques"] = DataReader(
            self.participant, Topic(self.participant, "rt/wbe/joint_torques", t.JointState), qos=qos)
        for limb in limbs:
            self.readers["limb:" + limb] = DataReader(
                self.participant,
                Topic(self.participant, f"rt/wbe/{limb}/external_torques", t.JointState), qos=qos)
        for frame in contacts:
            self.readers["contact:" + frame] = DataReader(
                self.participant,
                Topic(self.participant, f"rt/wbe/contacts/{frame}", t.WrenchStamped), qos=qos)
        self.samples = {key: {} for key in self.readers}
        self.stamp_seconds = t.stamp_seconds

    def matched(self):
        return all(len(r.get_matched_publications()) > 0 for r in self.readers.values())

    def drain(self):
        for key, reader in self.readers.items():
            for s in reader.take(N=100000):
                stamp = (s.header.stamp.sec, s.header.stamp.nanosec)
                if key.startswith("contact:"):
                    w = s.wrench
                    value = [w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z]
                else:
                    value = dict(zip(s.name, s.effort))
                self.samples[key][stamp] = value


def stamp_of(t):
    """The stamp wbe puts on a sample of time t (service/dds/dds.cpp ToStamp: round to ns)."""
    ns = round(t * 1e9)
    return (ns // 1000000000, ns % 1000000000)


def serve_estimates(wbe, config, domain, work, limbs, contacts):
    serve = subprocess.Popen([wbe, "serve", "--config", config, "--domain", domain],
                             stderr=subprocess.PIPE, text=True)
    serve_log = []
    threading.Thread(target=lambda: serve_log.extend(serve.stderr), daemon=True).start()
    collector = Collector(domain, limbs, contacts)
    deadline = time.time() + PATIENCE
    while not collector.matched():
        if time.time() > deadline or serve.poll() is not None:
            fail("the collector never matched wbe serve's writers:\n" + "".join(serve_log), serve)
        time.sleep(0.05)
    log = os.path.join(work, os.path.basename(config) + ".dds.jsonl")
    sim = subprocess.Popen([wbe, "sim", "--dds", "--lockstep", "--config", config, "--domain",
                            domain, "--scenario", os.path.join(SOURCE, SCENARIO), "--duration",
                            str(DURATION), "--log", log],
                           stderr=subprocess.PIPE, text=True)
    while sim.poll() is None:
        collector.drain()
        time.sleep(0.01)
    sim_err = sim.stderr.read()
    if sim.returncode != 0:
        fail(f"wbe sim --dds exited with {sim.returncode}: {sim_err}", serve)
    steps = len(read_jsonl(log))
    deadline = time.time() + PATIENCE
    while any(len(v) < steps for v in collector.samples.values()):
        if time.time() > deadline:
            counts = {k: len(v) for k, v in collector.samples.items()}
            fail(f"the collector got {counts} of {steps} samples", serve)
        collector.drain()
        time.sleep(0.01)
    serve.terminate()
    serve.wait(timeout=PATIENCE)
    return log, collector.samples


def compare(name_a, a, name_b, b, tolerance):
    """Largest difference between two replay-format streams; fails above tolerance."""
    if len(a) != len(b):
        fail(f"{name_a} has {len(a)} samples, {name_b} {len(b)}")
    worst = 0.0
    where = None
    for la, lb in zip(a, b):
        if la["t"] != lb["t"]:
            fail(f"sample times differ: {name_a} {la['t']}, {name_b} {lb['t']}")
        for key in ("joint_torques", "external_joint_torques", "contact_wrenches"):
            if key not in la or key not in lb:
                fail(f"t = {la['t']}: {key} missing ({name_a}: {sorted(la)}, {name_b}: {sorted(lb)})")
            if la[key].keys() != lb[key].keys():
                fail(f"t = {la['t']}: {key} names differ")
            for k in la[key]:
                va, vb = la[key][k], lb[key][k]
                va = va if isinstance(va, list) else [va]
                vb = vb if isinstance(vb, list) else [vb]
                for x, y in zip(va, vb):
                    if x is None or y is None:
                        if x != y:
                            fail(f"t = {la['t']}: {key}.{k}: {x} vs {y}")
                        continue
                    d = abs(x - y)
                    if d > worst:
                        worst, where = d, (la["t"], key, k, x, y)
    if worst > tolerance:
        fail(f"{name_a} and {name_b} differ by {worst:.3g} > {tolerance:.3g} at {where}")
    print(f"  {name_a} vs {name_b}: {len(a)} samples, largest difference {worst:.3g}"
          f" (tolerance {tolerance:.3g})")


def dds_as_replay(samples, log_lines, limbs):
    """The collected DDS samples in the replay format, in the log's order."""
    out = []
    for line in log_lines:
        stamp = stamp_of(line["t"])
        tau = samples["joint_torques"].get(stamp)
        if tau is None:
            fail(f"no joint torques from wbe serve for t = {line['t']}")
        tau_e = {}
        for limb in limbs:
            tau_e.update(samples["limb:" + limb][stamp])
        contacts = {key[len("contact:"):]: v[stamp] for key, v in samples.items()
                    if key.startswith("contact:")}
        out.append({"t": line["t"], "joint_torques": tau,
                    "external_joint_torques": {j: tau_e[j] for j in tau},
                    "contact_wrenches": contacts})
    return out


def main():
    global SOURCE
    wbe, rig, SOURCE, work, domain = sys.argv[1:6]
    os.makedirs(work, exist_ok=True)
    try:
        import cyclonedds  # noqa: F401
        import yaml
    except ImportError as e:
        fail(f"{e}: run scripts/setup.sh (cyclonedds into .deps/python, python3-yaml)")
    with open(os.path.join(SOURCE, "config", "icub.yaml")) as f:
        icub = yaml.safe_load(f)
    limbs = list(icub["limbs"])
    contacts = [c if isinstance(c, str) else c["frame"] for c in icub["estimator"]["contacts"]]
    for derivatives in ("estimate", "input"):
        print(f"estimator.derivatives: {derivatives}")
        config = write_config(SOURCE, work, derivatives)
        log, samples = serve_estimates(wbe, config, domain, work, limbs, contacts)
        lines = read_jsonl(log)
        replayed = os.path.join(work, f"replay_{derivatives}.jsonl")
        run = subprocess.run([wbe, "replay", "--config", config, "--input", log, "--output",
                              replayed], capture_output=True, text=True, timeout=PATIENCE)
        if run.returncode != 0:
            fail(f"wbe replay exited with {run.returncode}: {run.stderr}")
        rig_out = os.path.join(work, f"rig_{derivatives}.jsonl")
        run = subprocess.run([rig, os.path.join(SOURCE, SCENARIO), config, rig_out,
                              str(DURATION)], capture_output=True, text=True, timeout=PATIENCE)
        if run.returncode != 0:
            fail(f"the rig's front end exited with {run.returncode}: {run.stderr}")
        replay = read_jsonl(replayed)
        compare("replay", replay, "rig", read_jsonl(rig_out), 0.0)
        compare("replay", replay, "serve", dds_as_replay(samples, lines, limbs), 0.0)
    print("PASS")


if __name__ == "__main__":
    main()
