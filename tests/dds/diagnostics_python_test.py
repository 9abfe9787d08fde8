#!/usr/bin/env python3
"""The diagnostics type through the independent Python DDS client (PyPI cyclonedds, the
hand-written types of scripts/wbe_dds_types.py), both ways:

* wbe -> Python: `wbe serve` publishes diagnostic_msgs/DiagnosticArray on rt/diagnostics; the
  Python reader decodes it: every input's and the estimator's status, STALE before any sample;
  after a short lock-step plant run (`wbe sim --dds --lockstep`), the estimator reports every
  step estimated and the joint states are stale (the plant has stopped).
* Python -> wbe: the Python writer publishes an array with every level, empty and non-ASCII
  strings and many key-values; `wbe echo` decodes it to exactly those values.

usage: diagnostics_python_test.py WBE_EXE SOURCE_DIR DOMAIN
(CYCLONEDDS_URI and PYTHONPATH come from ctest.)
"""

import json
import os
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from wbe_test import fail  # noqa: E402

DURATION = 0.3  # [s] simulated
PATIENCE = 60.0  # [s] upper bound of any wait; reached only when something is broken


def main():
    wbe, source, domain = sys.argv[1], sys.argv[2], int(sys.argv[3])
    sys.path.insert(0, os.path.join(source, "scripts"))
    try:
        from cyclonedds.domain import DomainParticipant
        from cyclonedds.pub import DataWriter
        from cyclonedds.sub import DataReader
        from cyclonedds.topic import Topic
    except ImportError:
        fail("the Python package cyclonedds is not installed: run scripts/setup.sh")
    import wbe_dds_types as t

    participant = DomainParticipant(domain)
    qos = t.reliable_qos(16)
    reader = DataReader(participant, Topic(participant, "rt/diagnostics", t.DiagnosticArray),
                        qos=qos)
    serve = subprocess.Popen([wbe, "serve", "--domain", str(domain)], stderr=subprocess.PIPE,
                             text=True)

    def next_report(accept, what):
        end = time.monotonic() + PATIENCE
        while time.monotonic() < end:
            for sample in reader.take(N=16):
                if isinstance(sample, t.DiagnosticArray) and accept(sample):
                    return sample
            time.sleep(0.05)
        fail(f"no diagnostics report {what} within {PATIENCE} s", serve)

    def by_name(array):
        return {s.name: s for s in array.status}

    # Before any sample: every status STALE.
    first = by_name(next_report(lambda a: True, "at all"))
    sensors = [n[len("wbe: F/T "):] for n in first if n.startswith("wbe: F/T ")]
    expected = {"wbe: joint states", "wbe: IMU", "wbe: estimator"}
    if not expected <= set(first) or len(sensors) != 4:
        fail(f"statuses {sorted(first)}: expected joint states, IMU, estimator and 4 F/T", serve)
    for name, s in first.items():
        if s.level != 3 or not s.message or not s.hardware_id:
            fail(f"{name} before any sample: level {s.level}, message '{s.message}', "
                 f"hardware_id '{s.hardware_id}'", serve)
    keys = [kv.key for kv in first["wbe: F/T " + sensors[0]].values]
    for key in ("health", "saturated samples", "offset force [N]", "offset status", "age [s]"):
        if key not in keys:
            fail(f"F/T status has no key '{key}': {keys}", serve)
    print(f"before the run: {len(first)} statuses, all STALE; F/T keys {keys}")

    # A short lock-step run: afterwards the estimator reports every step.
    scenario = os.path.join(source, "config", "scenarios", "push_left_hand.yaml")
    sim = subprocess.run([wbe, "sim", "--dds", "--lockstep", "--domain", str(domain),
                          "--scenario", scenario, "--duration", str(DURATION)],
                         capture_output=True, text=True, timeout=PATIENCE * 4)
    if sim.returncode != 0:
        fail(f"wbe sim --dds exited with {sim.returncode}: {sim.stderr[-1500:]}", serve)
    steps = round(DURATION / 0.001)

    def estimates(a):
        values = {kv.key: kv.value for kv in by_name(a)["wbe: estimator"].values}
        return int(values["estimates"])

    after = by_name(next_report(lambda a: estimates(a) == steps and
                                by_name(a)["wbe: joint states"].level == 3,
                                f"with {steps} estimates and the joint states stale"))
    joints = {kv.key: kv.value for kv in after["wbe: joint states"].values}
    if int(joints["received"]) != steps:
        fail(f"joint states received {joints['received']}, expected {steps}", serve)
    for s in sensors:
        health = {kv.key: kv.value for kv in after["wbe: F/T " + s].values}["health"]
        if health != "ok":
            fail(f"F/T {s} health after the run: {health}", serve)
    print(f"after the run: {steps} estimates; joint states: {after['wbe: joint states'].message}")

    # Python -> wbe echo: every field as written.
    topic = "rt/python/diagnostics"
    writer = DataWriter(participant, Topic(participant, topic, t.DiagnosticArray), qos=qos)
    sent = t.DiagnosticArray(
        header=t.Header(stamp=t.Time(sec=12, nanosec=345678901), frame_id="python"),
        status=[t.DiagnosticStatus(level=level, name=f"python: component {level}",
                                   message=["", "warn: 5 µs late", "error", "stale"][level],
                                   hardware_id="iCub ‑ test",
                                   values=[t.KeyValue(key=f"k{i}", value=str(i * level))
                                           for i in range(level * 3)])
                for level in range(4)])
    echo = subprocess.Popen([wbe, "echo", topic, "--domain", str(domain), "--count", "1",
                             "--timeout", str(PATIENCE)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    end = time.monotonic() + PATIENCE
    while echo.poll() is None and time.monotonic() < end:
        writer.write(sent)
        time.sleep(0.2)
    out, err = echo.communicate(timeout=PATIENCE)
    if echo.returncode != 0:
        fail(f"wbe echo {topic} exited with {echo.returncode}: {err}", serve)
    got = json.loads(out.splitlines()[0])["data"]
    want = {"header": {"stamp": {"sec": 12, "nanosec": 345678901}, "frame_id": "python"},
            "status": [{"level": s.level, "name": s.name, "message": s.message,
                        "hardware_id": s.hardware_id,
                        "values": [{"key": kv.key, "value": kv.value} for kv in s.values]}
                       for s in sent.status]}
    if got != want:
        fail(f"wbe echo decoded {got}, Python wrote {want}", serve)
    print("Python -> wbe echo: every field back")

    serve.send_signal(signal.SIGINT)
    try:
        serve.wait(timeout=PATIENCE)
    except subprocess.TimeoutExpired:
        fail("wbe serve did not stop on SIGINT", serve)
    if serve.returncode != 0:
        fail(f"wbe serve exited with {serve.returncode}: {serve.stderr.read()[-1500:]}")
    print("PASS")


if __name__ == "__main__":
    main()
