#!/usr/bin/env python3
"""`wbe serve` with online F/T offset tracking over DDS (issue 13, issue 15's restart).

A lock-step plant (`wbe sim --dds --lockstep`, tests/dds/offsets_hanging_short.yaml: fixed
base, elbows and knees moving, 20-100 N and 1-5 N m offsets with drift on all four sensors)
feeds `wbe serve` with estimator.offset_tracking enabled and an offsets file in a temporary
directory. One client (this script's DDS participant and readers) stays up through every
restart below.

  0. A bad offsets file (a non-finite value for one sensor): serve refuses to start, the error
     names the file and the sensor, the file is not touched.
  1. First run (no file): the published offsets on rt/wbe/ft_offsets (one WrenchStamped per
     sensor, frame_id = the sensor, stamp = the input's) converge toward the injected truth
     (offset + drift t): every sensor within FORCE_TOL / TORQUE_TOL at the end of the run; the
     status lists every sensor as tracking with the same offsets.
  2. SIGINT: serve exits 0 and saves the file; its values are the last published ones.
  3. Restart, new plant run: the first published offsets equal the saved ones within 0.1 N
     (issue 13's restart goal) and 0.01 N m; freeze_offsets (status: frozen, the offsets stop),
     freeze_offsets mode off (tracking), save_offsets after 3 s (the reply names the file; the
     offsets moved from the start's), reset_offsets (back to the start's, the file as loaded).
  4. kill -9 serve: the file is the one save_offsets wrote, byte for byte; serve starts again
     and the same client readers receive its status and offsets without being recreated, and
     the first offsets equal the ones save_offsets wrote within 0.1 N (and not the reset ones).

usage: offsets_serve_test.py WBE_EXE SOURCE_DIR DOMAIN   (CYCLONEDDS_URI, PYTHONPATH from ctest)
"""

import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import yaml

PATIENCE = 180.0  # [s] upper bound for any wait (model loading on a loaded machine, ASan)
SENSORS = ["l_arm_ft", "r_arm_ft", "l_leg_ft", "r_leg_ft"]
# Convergence after the short first run (8 s of plant time), per axis. The tracker starts
# untrusted: a least-squares line fit (offset and drift) over every accepted sample. Its noise
# share after N = 8000 samples is about 2 sigma / sqrt(N) = 0.007 N for sigma = 0.3 N (0.0002
# N m for 0.01 N m); the rest is the model's error against the Bullet plant (masses, inertias,
# ddq from differenced velocities in motion), which the fit absorbs as offset. Measured: 0.010 N
# and 0.0004 N m at worst (lock-step: the same on every run and build). The bounds leave a
# factor 10 over the force figure and 25 over the moment's; issue 13's goal, 1 N and 0.1 N m
# after 60 s, is ten times looser still.
FORCE_TOL = 0.1    # [N]
TORQUE_TOL = 0.01  # [N m]
RESTART_FORCE_TOL = 0.1    # [N] issue 13: "the offsets are back within 0.1 N on the first estimate"
RESTART_TORQUE_TOL = 0.01  # [N m]


def fail(message, *procs, logs=()):
    for p in procs:
        if p is not None and p.poll() is None:
            p.kill()
    for log in logs:
        try:
            print(f"--- {log}\n{open(log, encoding='utf-8', errors='replace').read()[-4000:]}",
                  file=sys.stderr)
        except OSError:
            pass
    print("FAIL: " + message, file=sys.stderr)
    sys.exit(1)


def samples(taken):
    """The data samples of a take (a writer that went away also delivers an InvalidSample)."""
    return [m for m in taken if not type(m).__name__ == "InvalidSample"]


def vec(w):
    return [w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z]


def errors(a, b):
    """(max |force error| [N], max |torque error| [N m]) between two 6-vectors."""
    return (max(abs(a[i] - b[i]) for i in range(3)), max(abs(a[i] - b[i]) for i in range(3, 6)))


def main():
    try:
        run_test()
    finally:
        for p in CHILDREN:
            if p.poll() is None:
                p.kill()


CHILDREN = []


def run_test():
    wbe, source, domain = sys.argv[1], sys.argv[2], int(sys.argv[3])
    from cyclonedds.domain import DomainParticipant
    from cyclonedds.pub import DataWriter
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic
    sys.path.insert(0, os.path.join(source, "scripts"))
    import wbe_dds_types as t

    work = tempfile.mkdtemp(prefix="wbe_offsets_serve_")
    offsets_file = os.path.join(work, "ft_offsets.yaml")
    scenario_path = os.path.join(source, "tests", "dds", "offsets_hanging_short.yaml")
    with open(scenario_path, encoding="utf-8") as f:
        scenario = yaml.safe_load(f)
    truth0 = {s: scenario["sensors"]["ft_sensors"][s]["offset"] for s in SENSORS}
    drift = {s: scenario["sensors"]["ft_sensors"][s]["drift"] for s in SENSORS}

    def truth(sensor, time_s):
        return [truth0[sensor][i] + drift[sensor][i] * time_s for i in range(6)]

    # The configuration: config/icub.yaml with tracking on, the file in `work`, and the
    # lock-step settings of tests/scenarios/suite.py (the wall-clock stale checks off: a plant
    # step on a loaded machine may take longer than 2 ms).
    base_config = os.path.join(source, "config", "icub.yaml")
    with open(base_config, encoding="utf-8") as f:
        config = yaml.safe_load(f)
    config["controller"]["motors"] = os.path.join(source, "config", "motors.yaml")
    config["controller"]["late_samples"] = {"clock": "stamp"}
    config["dds"]["stale_periods"] = 1000
    config["estimator"]["stale_after"] = 0.002
    config["estimator"]["offset_tracking"] = {"enabled": True, "offsets_file": offsets_file}
    config_path = os.path.join(work, "config.yaml")
    with open(config_path, "w", encoding="utf-8") as f:
        yaml.safe_dump(config, f, sort_keys=False)

    # The client: stays up through every restart of the service.
    dp = DomainParticipant(domain)
    offsets_reader = DataReader(dp, Topic(dp, "rt/wbe/ft_offsets", t.WrenchStamped),
                                qos=t.reliable_qos(256))
    status_reader = DataReader(dp, Topic(dp, "rt/wbe/status", t.EstimatorStatus),
                               qos=t.reliable_qos(16))
    commands = DataWriter(dp, Topic(dp, "rt/wbe/command", t.Command), qos=t.reliable_qos(16))
    replies = DataReader(dp, Topic(dp, "rt/wbe/command_reply", t.CommandReply),
                         qos=t.reliable_qos(16))
    procs = {"serve": None, "sim": None}
    logs = []
    run = [0]

    def serve_start():
        run[0] += 1
        log = os.path.join(work, f"serve{run[0]}.log")
        logs.append(log)
        procs["serve"] = subprocess.Popen(
            [wbe, "serve", "--config", config_path, "--domain", str(domain)],
            stdout=subprocess.DEVNULL, stderr=open(log, "w"))
        CHILDREN.append(procs["serve"])
        return log

    def sim_start(duration):
        log = os.path.join(work, f"sim{run[0]}.log")
        logs.append(log)
        procs["sim"] = subprocess.Popen(
            [wbe, "sim", "--dds", "--lockstep", "--lockstep-timeout", "120", "--config",
             config_path, "--domain", str(domain), "--scenario", scenario_path, "--duration",
             str(duration)], stdout=subprocess.DEVNULL, stderr=open(log, "w"))
        CHILDREN.append(procs["sim"])

    def die(message):
        fail(message, procs["serve"], procs["sim"], logs=logs)

    def wait(what, predicate, timeout=PATIENCE):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            value = predicate()
            if value:
                return value
            if procs["serve"] is not None and procs["serve"].poll() is not None:
                die(f"wbe serve exited with {procs['serve'].returncode} while waiting for {what}")
            time.sleep(0.005)
        die(f"timed out waiting for {what}")

    def take_offsets():
        """[(stamp [s], sensor, 6-vector)] received since the last call."""
        return [(t.stamp_seconds(m.header), m.header.frame_id, vec(m.wrench))
                for m in samples(offsets_reader.take(N=10000))]

    def latest_status():
        got = samples(status_reader.take(N=100))
        return got[-1] if got else None

    request = [0]

    def command(name, mode=""):
        request[0] += 1
        rid = request[0]
        end = time.monotonic() + PATIENCE
        resend = 0.0
        while time.monotonic() < end:
            if time.monotonic() >= resend:  # resend until answered (docs/dds.md, "Resending")
                commands.write(t.Command(request_id=rid, command=name, limb="", mode=mode,
                                         gains=[], frames=[], samples=0))
                resend = time.monotonic() + 0.5
            for r in samples(replies.take(N=100)):
                if r.request_id == rid:
                    return r
            time.sleep(0.005)
        die(f"no reply to {name}")

    def stop_serve(sig):
        p = procs["serve"]
        p.send_signal(sig)
        try:
            p.wait(timeout=PATIENCE)
        except subprocess.TimeoutExpired:
            die(f"wbe serve did not stop on signal {sig}")
        procs["serve"] = None
        return p.returncode

    def stop_sim():
        p = procs["sim"]
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
        p.wait(timeout=PATIENCE)
        procs["sim"] = None

    def first_per_sensor(predicate):
        """The first offsets received per sensor (a dict), the messages matching `predicate`."""
        first = {}

        def got():
            for stamp, sensor, v in take_offsets():
                if predicate(stamp) and sensor not in first:
                    first[sensor] = (stamp, v)
            return len(first) == len(SENSORS) and first
        return wait("the first offsets of every sensor", got)

    def read_file():
        with open(offsets_file, encoding="utf-8") as f:
            text = f.read()
        values = yaml.safe_load(text)
        if sorted(values) != sorted(SENSORS):
            die(f"{offsets_file} names {sorted(values)}, expected {SENSORS}")
        return text, values

    # --- 0. a bad offsets file: a startup error naming the file and the sensor ----------------
    bad = "".join(f"{s}: [0, 0, 0, 0, 0, {'.nan' if s == 'r_leg_ft' else '0'}]\n"
                  for s in SENSORS)
    with open(offsets_file, "w", encoding="utf-8") as f:
        f.write(bad)
    log = serve_start()
    try:
        code = procs["serve"].wait(timeout=PATIENCE)
    except subprocess.TimeoutExpired:
        die("wbe serve started with a non-finite offset in its offsets file")
    procs["serve"] = None
    message = open(log, encoding="utf-8").read()
    if code == 0 or offsets_file not in message or "r_leg_ft" not in message:
        die(f"bad offsets file: exit {code}, message {message!r}: expected an error naming "
            f"{offsets_file} and r_leg_ft")
    if open(offsets_file, encoding="utf-8").read() != bad:
        die("the bad offsets file was overwritten")
    print(f"bad offsets file refused: {message.strip().splitlines()[-1]}")
    os.remove(offsets_file)

    # --- 1. first run: convergence toward the injected truth ----------------------------------
    serve_start()
    duration1 = float(scenario["duration"])
    sim_start(duration1)
    received = []
    while procs["sim"].poll() is None:
        received += take_offsets()
        if procs["serve"].poll() is not None:
            die(f"wbe serve exited with {procs['serve'].returncode} during the first run")
        time.sleep(0.01)
    if procs["sim"].returncode != 0:
        die(f"the first plant run exited with {procs['sim'].returncode}")
    procs["sim"] = None
    time.sleep(0.3)
    received += take_offsets()
    last = {}
    for stamp, sensor, v in received:
        if sensor not in SENSORS:
            die(f"ft_offsets message with frame_id '{sensor}', expected one of {SENSORS}")
        last[sensor] = (stamp, v)
    if sorted(last) != sorted(SENSORS):
        die(f"ft_offsets received for {sorted(last)} only")
    stamps = sorted({stamp for stamp, _, _ in received})
    if len(stamps) < 10:
        die(f"only {len(stamps)} ft_offsets publications in the first run")
    period = (stamps[-1] - stamps[0]) / (len(stamps) - 1)
    worst = (0.0, 0.0)
    for s in SENSORS:
        stamp, v = last[s]
        ef, et = errors(v, truth(s, stamp))
        worst = (max(worst[0], ef), max(worst[1], et))
        print(f"run 1, {s} at t = {stamp:.3f} s: offset error {ef:.3f} N, {et:.4f} N m "
              f"(initial error {errors([0] * 6, truth(s, 0))[0]:.0f} N)")
        if ef > FORCE_TOL or et > TORQUE_TOL:
            die(f"{s}: offsets {v} at t = {stamp} s, truth {truth(s, stamp)}: error {ef:.3f} N, "
                f"{et:.4f} N m (tolerance {FORCE_TOL} N, {TORQUE_TOL} N m)")
    print(f"run 1: {len(stamps)} publications, every {1e3 * period:.1f} ms of plant time; "
          f"worst error at the end {worst[0]:.3f} N, {worst[1]:.4f} N m")
    status = wait("a status", latest_status)
    entries = {o.name: o for o in status.ft_offsets}
    if sorted(entries) != sorted(SENSORS) or any(o.status != "tracking" for o in entries.values()):
        die(f"status ft_offsets: {[(o.name, o.status) for o in status.ft_offsets]}")
    for s in SENSORS:  # the status holds the same offsets (the plant has stopped: no motion)
        ef, et = errors(vec(entries[s].offset), last[s][1])
        if ef > 0.05 or et > 0.005:
            die(f"status offsets of {s} {vec(entries[s].offset)} differ from the topic's "
                f"{last[s][1]}")

    # --- 2. SIGINT: saved on clean shutdown ---------------------------------------------------
    code = stop_serve(signal.SIGINT)
    if code != 0:
        die(f"wbe serve exited with {code} on SIGINT")
    if "F/T offsets saved to " + offsets_file not in open(logs[-2], encoding="utf-8").read():
        die("wbe serve did not say it saved the offsets")
    _, saved = read_file()
    for s in SENSORS:
        # The last publication came at most one publication period before the last sample.
        ef, et = errors(saved[s], last[s][1])
        if ef > 0.05 or et > 0.005:
            die(f"saved offsets of {s} {saved[s]} differ from the last published {last[s][1]}")
    print(f"SIGINT: offsets saved to {offsets_file}")

    def restart_and_compare(saved, force_bound, when, against):
        """Starts serve and the plant again; every sensor's first offsets within force_bound
        [N] and RESTART_TORQUE_TOL of `saved`; returns the worst (force, torque) errors."""
        serve_start()
        take_offsets()
        sim_start(60.0)
        first = first_per_sensor(lambda stamp: stamp < 1.0)
        worst = (0.0, 0.0)
        for s in SENSORS:
            ef, et = errors(first[s][1], saved[s])
            worst = (max(worst[0], ef), max(worst[1], et))
            if ef > force_bound or et > RESTART_TORQUE_TOL:
                die(f"{when}, the first offsets of {s} {first[s][1]} (t = {first[s][0]} s) "
                    f"differ from {against} {saved[s]} by {ef:.4f} N, {et:.5f} N m")
        return worst

    # --- 3. restart: the offsets are back; freeze, resume, reset, save -------------------------
    worst = restart_and_compare(saved, RESTART_FORCE_TOL,
                                "after the restart", "the saved")
    print(f"restart (SIGINT): first offsets within {worst[0]:.2e} N, {worst[1]:.2e} N m of the "
          f"saved ones (goal {RESTART_FORCE_TOL} N)")

    r = command("freeze_offsets")
    if not r.success:
        die(f"freeze_offsets failed: {r.reason}")
    wait("a frozen status", lambda: (s := latest_status()) and s.ft_offsets and
         all(o.status == "frozen" for o in s.ft_offsets))
    take_offsets()
    frozen = []
    # Three publications: the first may have been on its way when the command was answered.
    wait("three publications while frozen",
         lambda: (frozen.extend(take_offsets()) or True) and
         len({stamp for stamp, _, _ in frozen}) >= 3)
    late = sorted({stamp for stamp, _, _ in frozen})[1:]
    by_sensor = {}
    for stamp, sensor, v in frozen:
        if stamp in late:
            by_sensor.setdefault(sensor, []).append(v)
    for s, values in by_sensor.items():
        if any(v != values[0] for v in values):
            die(f"{s}: the offsets changed while frozen: {values}")
    r = command("freeze_offsets", mode="off")
    if not r.success:
        die(f"freeze_offsets off failed: {r.reason}")
    wait("a tracking status", lambda: (s := latest_status()) and s.ft_offsets and
         all(o.status == "tracking" for o in s.ft_offsets))
    # Let the tracker run: the new run's time starts again at 0, where the truth is the drift
    # of the first run's 8 s (0.13 N) away from the saved offsets; the trusted filter (time
    # constant 10 s) follows, so the offsets save_offsets writes differ from the start's.
    moved = []
    wait("plant time 3 s", lambda: (moved.extend(take_offsets()) or True) and
         any(stamp >= 3.0 for stamp, _, _ in moved))
    r = command("save_offsets")
    if not r.success or offsets_file not in r.result:
        die(f"save_offsets: success {r.success}, reason {r.reason!r}, result {r.result!r}")
    saved_text, saved_b = read_file()
    save_reply = r.result.splitlines()[0]
    change = max(errors(saved_b[s], saved[s])[0] for s in SENSORS)
    if change < 0.01:
        die(f"the offsets save_offsets wrote differ from the start's by {change:.4f} N only: "
            f"the tracker did not run in the second run")
    r = command("reset_offsets")
    if not r.success or offsets_file not in r.result:
        die(f"reset_offsets: success {r.success}, reason {r.reason!r}, result {r.result!r}")
    take_offsets()
    time.sleep(0.3)  # a publication on its way before the reset may still arrive: skip past it
    take_offsets()
    after_reset = first_per_sensor(lambda stamp: True)
    back = 0.0
    for s in SENSORS:
        # The start's values (the file as loaded), then the trusted updates (gain ~2T/tau) of
        # the few hundred samples before this publication: back much closer to the start's than
        # the offsets were before the reset.
        ef, et = errors(after_reset[s][1], saved[s])
        back = max(back, ef)
        if ef > 0.5 * change or et > RESTART_TORQUE_TOL:
            die(f"after reset_offsets, {s} is {after_reset[s][1]}, the start's {saved[s]} "
                f"(before the reset the offsets were up to {change:.4f} N from them)")
    print(f"freeze_offsets, freeze_offsets off, save_offsets (reply: {save_reply}; at most "
          f"{change:.3f} N from the start's), reset_offsets (then {back:.3f} N from the "
          f"start's): ok")
    saved = saved_b

    # --- 4. kill -9: the file save_offsets wrote is back, the client receives again ------------
    stop_serve(signal.SIGKILL)
    stop_sim()
    text, _ = read_file()
    if text != saved_text:
        die("the offsets file changed after save_offsets and kill -9")
    if [n for n in os.listdir(work) if n.endswith(".tmp")]:
        die(f"a temporary file was left beside the offsets file: {os.listdir(work)}")
    status_reader.take(N=1000)
    # The goal, and closer than the start's (reset) offsets are to the saved ones.
    worst = restart_and_compare(saved, min(RESTART_FORCE_TOL, 0.5 * change),
                                "after kill -9", "the ones save_offsets wrote")
    status = wait("a status from the new service", latest_status)
    if status.status_number > 1000 or not status.ft_offsets:
        die(f"status after kill -9: number {status.status_number}, "
            f"ft_offsets {status.ft_offsets}")
    print(f"restart (kill -9): the same client receives again (status number "
          f"{status.status_number}); first offsets within {worst[0]:.2e} N, {worst[1]:.2e} N m "
          f"of the ones save_offsets wrote")
    code = stop_serve(signal.SIGINT)
    stop_sim()
    if code != 0:
        die(f"wbe serve exited with {code} on SIGINT")
    shutil.rmtree(work, ignore_errors=True)  # kept on a failure, for its logs
    print("ok")


if __name__ == "__main__":
    main()
