#!/usr/bin/env python3
"""The independent client test: docs/examples/left_arm_tau_e.py (PyPI cyclonedds, hand-written
ROS 2 types) receives the left arm's tau_e from `wbe serve` fed by `wbe sim --dds --lockstep`
running config/scenarios/push_left_hand.yaml (5 N down on the left hand from t = 0.4 s, full
from 0.5 s). Checks: names and lengths, finite values, increasing stamps, tau_e ~ 0 before the
push and clearly non-zero under it, and that both wbe processes exit cleanly.

usage: python_client_test.py WBE_EXE SOURCE_DIR DOMAIN
(CYCLONEDDS_URI and PYTHONPATH come from ctest.)
"""

import json
import math
import os
import queue
import signal
import subprocess
import sys
import threading

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from wbe_test import fail  # noqa: E402

LEFT_ARM = ["l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw", "l_elbow",
            "l_wrist_prosup", "l_wrist_pitch", "l_wrist_yaw"]  # config/icub.yaml limbs.left_arm
DURATION = 0.9        # [s] simulated
PUSH_FULL = (0.55, 0.85)  # [s] the push is at full force (start 0.4 + ramp 0.1, margin)
QUIET = (0.05, 0.35)  # [s] before the push, after the start-up transient
# Under the push: 5 N on the hand with a lever of at least 5 cm about some arm joint.
MIN_PUSH_TORQUE = 5.0 * 0.05  # [N m]
# Before it: the model is the plant's own URDF, so only numerical noise is left.
MAX_QUIET_TORQUE = 0.05  # [N m]
PATIENCE = 60.0  # [s] upper bound for any wait; reached only when something is broken


def lines_of(stream, q):
    for line in iter(stream.readline, ""):
        q.put(line)
    q.put(None)


def main():
    wbe, source, domain = sys.argv[1], sys.argv[2], sys.argv[3]
    try:
        import cyclonedds  # noqa: F401  (the example needs it; say how to get it)
    except ImportError:
        fail("the Python package cyclonedds is not installed: run scripts/setup.sh "
             "(it installs it into .deps/python)")
    config = os.path.join(source, "config", "icub.yaml")
    scenario = os.path.join(source, "config", "scenarios", "push_left_hand.yaml")
    example = os.path.join(source, "docs", "examples", "left_arm_tau_e.py")

    serve = subprocess.Popen([wbe, "serve", "--config", config, "--domain", domain],
                             stderr=subprocess.PIPE, text=True)
    def run_once():
        """One lock-step plant run with a fresh client; returns the client's samples."""
        client = subprocess.Popen([sys.executable, example, "--domain", domain,
                                   "--timeout", str(PATIENCE)],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        out_q, err_q = queue.Queue(), queue.Queue()
        threading.Thread(target=lines_of, args=(client.stdout, out_q), daemon=True).start()
        threading.Thread(target=lines_of, args=(client.stderr, err_q), daemon=True).start()
        # Start the plant only once the client has matched wbe serve's writer.
        while True:
            try:
                line = err_q.get(timeout=PATIENCE)
            except queue.Empty:
                fail("the Python client never matched wbe serve's publisher", serve, client)
            if line is None:
                fail("the Python client exited before matching", serve)
            sys.stderr.write(line)
            if "matched a publisher" in line:
                break
        sim = subprocess.run([wbe, "sim", "--dds", "--lockstep", "--config", config,
                              "--domain", domain, "--scenario", scenario,
                              "--duration", str(DURATION)],
                             capture_output=True, text=True, timeout=PATIENCE * 4)
        sys.stderr.write(sim.stderr)
        if sim.returncode != 0:
            fail(f"wbe sim --dds exited with {sim.returncode}", serve, client)
        samples = []
        last_stamp = DURATION - 0.001 - 1e-9
        while not samples or samples[-1]["stamp"] < last_stamp:
            try:
                line = out_q.get(timeout=PATIENCE)
            except queue.Empty:
                break
            if line is None:
                break
            samples.append(json.loads(line))
        client.send_signal(signal.SIGTERM)
        client.wait(timeout=PATIENCE)
        return samples

    samples = run_once()

    # `wbe echo` prints wbe's own topics: the status (now stale: the plant has stopped) and
    # the zero setpoints the service keeps commanding while stale.
    def echo(topic):
        run = subprocess.run([wbe, "echo", topic, "--domain", domain, "--count", "1",
                              "--timeout", str(PATIENCE)], capture_output=True, text=True,
                             timeout=PATIENCE * 2)
        if run.returncode != 0:
            fail(f"wbe echo {topic} exited with {run.returncode}: {run.stderr}", serve)
        return json.loads(run.stdout.splitlines()[0])

    status = echo("status")["data"]
    if status["estimates"] != round(DURATION / 0.001) or not status["inputs_stale"]:
        fail(f"status after the run: {status}", serve)
    setpoints = echo("left_arm/setpoints")["data"]
    if setpoints["data"] != [0.0] * len(LEFT_ARM):
        fail(f"setpoints while stale: {setpoints}", serve)

    # A second run against the same service: its time starts again at 0 (accepted after the
    # stale spell), and lock-step makes it repeat the first run exactly, step 0 included: the
    # plant starts only once the service's status shows that its readers have matched the
    # plant's writers (DDS discovery is asymmetric; docs/dds.md, "Lock-step protocol").
    again = run_once()
    if len(again) != len(samples) or again != samples:
        diffs = [(a["stamp"], a["effort"], b["effort"])
                 for a, b in zip(samples, again) if a != b][:2]
        fail(f"the second lock-step run differs ({len(samples)} vs {len(again)} samples; "
             f"first differences at {diffs})", serve)
    serve.send_signal(signal.SIGINT)
    try:
        serve.wait(timeout=PATIENCE)
    except subprocess.TimeoutExpired:
        fail("wbe serve did not stop on SIGINT", serve)
    serve_log = serve.stderr.read()
    sys.stderr.write(serve_log)
    if serve.returncode != 0:
        fail(f"wbe serve exited with {serve.returncode} after SIGINT")
    if "stopped:" not in serve_log:
        fail("wbe serve printed no shutdown summary")

    if not samples:
        fail("the Python client received no tau_e")
    print(f"received {len(samples)} samples, stamps {samples[0]['stamp']} .. "
          f"{samples[-1]['stamp']}")
    previous = -math.inf
    quiet_max, push_norms = 0.0, []
    for s in samples:
        if s["name"] != LEFT_ARM:
            fail(f"names {s['name']} are not the left arm's")
        if len(s["effort"]) != len(LEFT_ARM) or not all(math.isfinite(v) for v in s["effort"]):
            fail(f"bad effort {s['effort']} at {s['stamp']}")
        if not s["stamp"] > previous:
            fail(f"stamp {s['stamp']} after {previous}")
        previous = s["stamp"]
        if QUIET[0] < s["stamp"] < QUIET[1]:
            quiet_max = max(quiet_max, max(abs(v) for v in s["effort"]))
        if PUSH_FULL[0] < s["stamp"] < PUSH_FULL[1]:
            push_norms.append(math.sqrt(sum(v * v for v in s["effort"])))
    # Lock-step: every step was estimated and the client (matched before the start) saw each.
    expected = round(DURATION / 0.001)
    if len(samples) != expected:
        fail(f"expected {expected} samples (one per step), got {len(samples)}")
    if not push_norms:
        fail("no sample under the push")
    print(f"max |tau_e| before the push: {quiet_max:.3g} N m; "
          f"|tau_e| under it: {min(push_norms):.3g} .. {max(push_norms):.3g} N m")
    if quiet_max > MAX_QUIET_TORQUE:
        fail(f"tau_e before the push reaches {quiet_max} N m > {MAX_QUIET_TORQUE}")
    if min(push_norms) < MIN_PUSH_TORQUE:
        fail(f"tau_e under the push drops to {min(push_norms)} N m < {MIN_PUSH_TORQUE}")
    print("PASS")


if __name__ == "__main__":
    main()
