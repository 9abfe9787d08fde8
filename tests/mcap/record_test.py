#!/usr/bin/env python3
"""`wbe record` and `wbe serve --record` over DDS, read by independent tools.

A short lock-step demo (`wbe sim --dds --lockstep` feeding `wbe serve`) on a loopback domain,
recorded by `wbe record` (every wbe topic) and by `wbe serve --record`, while `wbe echo`
prints the left arm's external torques and a contact. Then `mcap` with `mcap-ros2-support`
and `rosbags` decode every message of both files; the left arm's and the contact's messages
must be exactly those `wbe echo` saw (count, stamps, values), and the inputs must be one per
simulated step.

    record_test.py WBE SOURCE_DIR WORK_DIR DOMAIN
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

WBE, SOURCE, WORK, DOMAIN = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
SCENARIO = os.path.join(SOURCE, "config/scenarios/push_left_hand.yaml")
DURATION = "0.5"
failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print("FAIL:", what)


class Proc:
    def __init__(self, args, stdout=False):
        self.p = subprocess.Popen(args, stdout=subprocess.PIPE if stdout else subprocess.DEVNULL,
                                  stderr=subprocess.PIPE, text=True)
        self.out, self.err = [], []
        if stdout:
            threading.Thread(target=lambda: self.out.extend(self.p.stdout), daemon=True).start()
        threading.Thread(target=lambda: self.err.extend(self.p.stderr), daemon=True).start()

    def stop(self):
        if self.p.poll() is None:
            self.p.send_signal(signal.SIGINT)
        try:
            self.p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.p.kill()
            self.p.wait()
        time.sleep(0.2)
        return self.p.returncode


def decode_mcap(path):
    """topic -> list of decoded messages, with the mcap + mcap-ros2-support reader."""
    topics = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        check(reader.get_header().profile == "ros2", "profile ros2")
        summary = reader.get_summary()
        check(summary is not None and summary.statistics is not None, "summary and statistics")
        n = 0
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            n += 1
            # XCDR1 little-endian; the options bytes may carry the end padding (as received).
            check(message.data[:2] == b"\x00\x01", f"{channel.topic}: XCDR1 LE header")
            check(schema.encoding == "ros2msg" and channel.message_encoding == "cdr",
                  f"{channel.topic}: encodings")
            check("offered_qos_profiles" in channel.metadata, f"{channel.topic}: qos")
            topics.setdefault(channel.topic, []).append(decoded)
        check(n == summary.statistics.message_count, f"{path}: {n} decoded of "
              f"{summary.statistics.message_count}")
    return topics


def decode_rosbags(path):
    counts = {}
    with AnyReader([Path(path)]) as r:
        for connection, _, raw in r.messages():
            r.deserialize(raw, connection.msgtype)
            counts[connection.topic] = counts.get(connection.topic, 0) + 1
    return counts


def main():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    rec = os.path.join(WORK, "record.mcap")
    served = os.path.join(WORK, "serve_record.mcap")
    serve = Proc([WBE, "serve", "--domain", DOMAIN, "--record", served])
    record = Proc([WBE, "record", "--out", rec, "--domain", DOMAIN])
    echo_arm = Proc([WBE, "echo", "rt/wbe/left_arm/external_torques", "--domain", DOMAIN],
                    stdout=True)
    echo_hand = Proc([WBE, "echo", "rt/wbe/contacts/l_hand", "--domain", DOMAIN], stdout=True)
    echo_diag = Proc([WBE, "echo", "diagnostics", "--domain", DOMAIN], stdout=True)
    time.sleep(3.0)  # discovery
    log = os.path.join(WORK, "sim.jsonl")
    # --min-readers 2: step 0 waits until `wbe record`'s readers have matched the plant too
    # (the service's are checked from its status); under load the recorder can match the IMU
    # writer a few steps late and miss its first samples.
    sim = subprocess.run([WBE, "sim", "--dds", "--lockstep", "--min-readers", "2", "--domain",
                          DOMAIN, "--scenario", SCENARIO, "--duration", DURATION, "--log", log],
                         capture_output=True, text=True, timeout=300)
    check(sim.returncode == 0, f"wbe sim: {sim.stderr[-2000:]}")
    steps = len(open(log).read().splitlines())
    time.sleep(1.5)
    for p in (echo_arm, echo_hand, echo_diag, record):
        p.stop()
    check(serve.stop() == 0, "wbe serve --record exits 0: " + "".join(serve.err)[-1500:])
    print("".join(record.err).strip())
    print("".join(serve.err).strip().splitlines()[-1])
    check(record.p.returncode == 0, "wbe record exits 0: " + "".join(record.err)[-1500:])
    arm_seen = [json.loads(x)["data"] for x in echo_arm.out if x.strip()]
    hand_seen = [json.loads(x)["data"] for x in echo_hand.out if x.strip()]
    diag_seen = {}
    for x in echo_diag.out:
        if x.strip():
            d = json.loads(x)["data"]
            diag_seen[(d["header"]["stamp"]["sec"], d["header"]["stamp"]["nanosec"])] = d
    check(len(diag_seen) >= 2, f"wbe echo saw {len(diag_seen)} diagnostics arrays (1 Hz)")
    check(len(arm_seen) == steps, f"wbe echo saw {len(arm_seen)} left-arm samples of {steps}")

    for path in (rec, served):
        topics = decode_mcap(path)
        counts = decode_rosbags(path)
        check(counts == {k: len(v) for k, v in topics.items()},
              f"{path}: rosbags counts {counts}")
        arm = topics.get("/wbe/left_arm/external_torques", [])
        check(len(arm) == len(arm_seen), f"{path}: {len(arm)} left-arm messages, echo saw "
              f"{len(arm_seen)}")
        for m, e in zip(arm, arm_seen):
            check((m.header.stamp.sec, m.header.stamp.nanosec) ==
                  (e["header"]["stamp"]["sec"], e["header"]["stamp"]["nanosec"]),
                  f"{path}: stamp")
            check(list(m.name) == e["name"] and list(m.effort) == e["effort"],
                  f"{path}: values at {m.header.stamp.sec}.{m.header.stamp.nanosec}")
        hand = topics.get("/wbe/contacts/l_hand", [])
        check(len(hand) == len(hand_seen), f"{path}: {len(hand)} l_hand messages, echo saw "
              f"{len(hand_seen)}")
        for m, e in zip(hand, hand_seen):
            f = m.wrench.force
            check([f.x, f.y, f.z] == e["wrench"]["force"], f"{path}: l_hand force")
        check(len(topics.get("/icub/joint_states", [])) == steps, f"{path}: joint states")
        check(len(topics.get("/icub/imu", [])) == steps, f"{path}: imu")
        check(len(topics.get("/icub/ft/l_arm_ft", [])) == steps, f"{path}: l_arm_ft")
        check(len(topics.get("/wbe/status", [])) > 0, f"{path}: status")
        check(len(topics.get("/wbe/estimate", [])) > 0, f"{path}: the consolidated estimate")
        # /diagnostics: decoded from the ros2msg schema wbe wrote; what `wbe echo` saw of the
        # same reports (matched by stamp) is what the file holds.
        diags = topics.get("/diagnostics", [])
        check(len(diags) > 0, f"{path}: /diagnostics")
        matched = 0
        for m in diags:
            names = [s.name for s in m.status]
            check(names[0] == "wbe: joint states" and names[-1] == "wbe: estimator" and
                  all(s.level in (0, 1, 2, 3) for s in m.status), f"{path}: diagnostics {names}")
            e = diag_seen.get((m.header.stamp.sec, m.header.stamp.nanosec))
            if e is None:
                continue
            matched += 1
            check([(s.level, s.name, s.message, s.hardware_id,
                    [(kv.key, kv.value) for kv in s.values]) for s in m.status] ==
                  [(s["level"], s["name"], s["message"], s["hardware_id"],
                    [(kv["key"], kv["value"]) for kv in s["values"]]) for s in e["status"]],
                  f"{path}: a diagnostics report differs from what wbe echo saw")
        check(matched > 0, f"{path}: no recorded diagnostics report was also seen by wbe echo")
        print(f"{path}: {sum(counts.values())} messages on {len(counts)} topics")

    print(f"{len(failures)} failed" if failures else "record: all checks passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
