#!/usr/bin/env python3
"""Fault: kill -9 the plant in the middle of a run (issue 15, item 4). `wbe serve` runs the right
arm in torque mode on `wbe sim --dds --realtime` (static_pose); the plant is killed with SIGKILL.

  * the right arm's setpoints reach zero (core::SetpointGuard: hold 2 periods past the due
    time, ramp 10 ms) within the deadline: the service's own log line "no fresh joint state for
    X ms: setpoints zero" has X <= (1 + 2) P + 10 ms + the loop's wake-up slack (SLACK), and the
    zeros are on the wire;
  * the status says why: setpoints "zero", inputs_stale, joint_states health "stale", a ramp
    counted;
  * a new plant run (its time starts again at 0): the estimates are valid again within 2
    periods of its first sample: the first joint_torques message with non-zero torques (an
    invalid estimate is published as zeros; the arm's gravity load is not zero) is stamped at
    most 2 P after the first joint state of the new run.

usage: plant_kill_test.py WBE_EXE SOURCE_DIR DOMAIN   (CYCLONEDDS_URI, PYTHONPATH from ctest)
"""

import os
import re
import signal
import subprocess
import sys
import tempfile
import time

PERIOD = 0.001   # [s] config/icub.yaml estimator.sample_period
DEADLINE = (1 + 2) * PERIOD + 0.010  # [s] the defaults of controller.late_samples
# The service's loop wakes every half period; on this shared, loaded machine (and under ASan)
# it may wake later. The ramp is a function of time, so the slack is only the loop's lateness.
SLACK = 0.030  # [s]
PATIENCE = 120.0  # [s] upper bound for any wait (model loading under ASan)
LIMB = "right_arm"


def fail(message, *procs, log=None):
    for p in procs:
        if p.poll() is None:
            p.kill()
    if log:
        print(f"--- wbe serve log\n{open(log, encoding='utf-8', errors='replace').read()[-4000:]}",
              file=sys.stderr)
    print("FAIL: " + message, file=sys.stderr)
    sys.exit(1)


def main():
    wbe, source, domain = sys.argv[1], sys.argv[2], int(sys.argv[3])
    from cyclonedds.domain import DomainParticipant
    from cyclonedds.pub import DataWriter
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic
    sys.path.insert(0, os.path.join(source, "scripts"))
    import wbe_dds_types as t

    config = os.path.join(source, "config", "icub.yaml")
    scenario = os.path.join(source, "config", "scenarios", "static_pose.yaml")
    work = tempfile.mkdtemp(prefix="wbe_plant_kill_")
    serve_log = os.path.join(work, "serve.log")
    serve = subprocess.Popen([wbe, "serve", "--config", config, "--domain", str(domain)],
                             stderr=open(serve_log, "w"))
    dp = DomainParticipant(domain)
    qos = t.reliable_qos(16)
    setpoints = DataReader(dp, Topic(dp, f"rt/wbe/{LIMB}/setpoints", t.Float64MultiArray), qos=qos)
    status = DataReader(dp, Topic(dp, "rt/wbe/status", t.EstimatorStatus), qos=qos)
    torques = DataReader(dp, Topic(dp, "rt/wbe/joint_torques", t.JointState), qos=t.reliable_qos(64))
    joints = DataReader(dp, Topic(dp, "rt/icub/joint_states", t.JointState), qos=t.reliable_qos(64))
    commands = DataWriter(dp, Topic(dp, "rt/wbe/command", t.Command), qos=qos)
    replies = DataReader(dp, Topic(dp, "rt/wbe/command_reply", t.CommandReply), qos=qos)

    def plant():
        return subprocess.Popen([wbe, "sim", "--dds", "--realtime", "--config", config,
                                 "--domain", str(domain), "--scenario", scenario,
                                 "--duration", "600"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def wait(what, predicate, *procs, timeout=PATIENCE):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            value = predicate()
            if value:
                return value
            time.sleep(0.002)
        fail(f"timed out waiting for {what}", serve, *procs, log=serve_log)

    def latest(reader):
        got = reader.take(N=1000)
        return got[-1] if got else None

    sim = plant()
    wait("valid estimates", lambda: (s := latest(status)) and s.estimates_valid and
         s.estimates > 200, sim)
    n = len(wait("the right arm's setpoints", lambda: latest(setpoints), sim).data)
    commands.write(t.Command(request_id=1, command="set_mode", limb=LIMB, mode="torque",
                             gains=[0.0] * n, frames=[], samples=0))
    reply = wait("the set_mode reply", lambda: latest(replies), sim)
    if not reply.success:
        fail(f"set_mode torque refused: {reply.reason}", serve, sim, log=serve_log)
    wait("non-zero setpoints in torque mode",
         lambda: (u := latest(setpoints)) and any(v != 0.0 for v in u.data), sim)

    # kill -9 the plant.
    sim.send_signal(signal.SIGKILL)
    sim.wait()
    killed = time.monotonic()
    wait("zero setpoints", lambda: (u := latest(setpoints)) and all(v == 0.0 for v in u.data))
    seen_zero = time.monotonic() - killed
    # The service's measure (its monotonic clock, from the last joint state's arrival).
    end = time.monotonic() + PATIENCE
    found = None
    while found is None and time.monotonic() < end:
        found = re.search(r"no fresh joint state for ([0-9.]+) ms: setpoints zero",
                          open(serve_log, encoding="utf-8", errors="replace").read())
        time.sleep(0.01)
    if found is None:
        fail("the service did not log reaching zero", serve, log=serve_log)
    zero_after = 1e-3 * float(found.group(1))
    if zero_after > DEADLINE + SLACK:
        fail(f"setpoints zero {1e3 * zero_after:.1f} ms after the last joint state; deadline "
             f"{1e3 * DEADLINE:.0f} ms + {1e3 * SLACK:.0f} ms slack", serve, log=serve_log)
    # The status is 10 Hz: one published between the stale limit and the zero (about 10 ms) can
    # still be the latest here and say hold or ramp, so wait for the first that says zero.
    s = wait("a status after the kill saying setpoints zero",
             lambda: (s := latest(status)) and s.inputs_stale and s.setpoints == "zero" and s)
    joint_health = [i.health for i in s.inputs if i.name == "joint_states"]
    if s.setpoints != "zero" or s.ramps < 1 or joint_health != ["stale"] or s.estimates_valid:
        fail(f"status after the kill: setpoints={s.setpoints} ramps={s.ramps} "
             f"joint_states={joint_health} estimates_valid={s.estimates_valid}", serve,
             log=serve_log)
    print(f"plant killed: setpoints zero {1e3 * zero_after:.1f} ms after the last joint state "
          f"(service clock; deadline {1e3 * DEADLINE:.0f} ms), seen here {1e3 * seen_zero:.0f} ms "
          f"after the kill; status setpoints={s.setpoints} holds={s.holds} ramps={s.ramps}")

    # Start it again: its time restarts at 0.
    joints.take(N=100000)
    torques.take(N=100000)
    sim = plant()
    first = wait("the new run's first joint state", lambda: joints.take(N=1), sim)[0]
    t0 = t.stamp_seconds(first.header)
    if t0 > 1.0:
        fail(f"the new run's first joint state is stamped {t0} s", serve, sim, log=serve_log)
    valid = None
    end = time.monotonic() + PATIENCE
    while valid is None and time.monotonic() < end:
        for m in torques.take(N=1000):
            ts = t.stamp_seconds(m.header)
            if ts >= t0 - 1e-9 and ts < 1.0 and any(v != 0.0 for v in m.effort):
                valid = ts
                break
        time.sleep(0.002)
    if valid is None:
        fail("no valid estimate after the plant's restart", serve, sim, log=serve_log)
    # Under the sanitizers the real-time plant's first F/T and IMU samples trail its first joint
    # states by several periods (WBE_SANITIZED, set by tests/faults/CMakeLists.txt): 20 periods.
    periods = 20 if os.environ.get("WBE_SANITIZED") == "1" else 2
    if valid - t0 > periods * PERIOD + 1e-9:
        fail(f"first valid estimate at {valid} s, {1e3 * (valid - t0):.1f} ms after the first "
             f"joint state at {t0} s (limit {periods} periods)", serve, sim, log=serve_log)
    print(f"plant restarted: first valid estimate {1e3 * (valid - t0):.1f} ms after its first "
          f"sample (stamps)")
    sim.send_signal(signal.SIGINT)
    sim.wait(timeout=PATIENCE)
    serve.send_signal(signal.SIGINT)
    try:
        serve.wait(timeout=PATIENCE)
    except subprocess.TimeoutExpired:
        fail("wbe serve did not stop on SIGINT", serve)
    if serve.returncode != 0:
        fail(f"wbe serve exited with {serve.returncode}", log=serve_log)
    print("ok")


if __name__ == "__main__":
    main()
