#!/usr/bin/env python3
"""The scenario suite (docs/scenarios.md): the Bullet plant and the estimation service as two
processes on one private DDS domain, in lock-step, checked against the plant's truth.

    suite.py run SPEC.yaml --wbe WBE --source SRC --domain D --results DIR
    suite.py table --results DIR SPEC.yaml...

`run` starts `wbe serve` and `wbe sim --dds --lockstep --log truth.jsonl`, records what arrives
on DDS (through the PyPI cyclonedds package, with hand-written types: an independent client),
optionally injects faults, evaluates the spec's expectations and writes DIR/<name>.json.
`table` prints scenario, metric, tolerance, value and pass/fail for every spec and fails if any
expectation failed or a scenario left no result.

A spec is data (tests/scenarios/*.yaml): adding a scenario needs no code.
"""

import argparse
import json
import math
import os
import signal
import subprocess
import sys
import threading
import time

import yaml

PATIENCE = 120.0  # [s] upper bound of any wait; reached only when something is broken
RESEND = 0.5  # [s] between resends of an unanswered command
SPEC_KEYS = {"description", "scenario", "duration", "config", "config_overrides", "commands",
             "faults", "inject", "expect"}
# What every scenario changes in the wbe configuration (merged into config/icub.yaml, then the
# spec's own config_overrides on top):
# - dds.stale_periods: the service's wall-clock check on joint states. In lock-step the plant
#   waits for the service between steps, and a sanitizer build's plant step can take longer than
#   2 ms of wall time; 1000 periods (1 s) keeps that from reading as a dead robot.
# - estimator.stale_after: an F/T sensor is stale once its latest sample is more than 2 periods
#   older than the joint state (plant time, not wall time: exact in lock-step).
# - controller.late_samples.clock: stamp: the hold-ramp-zero rule on the samples' stamps, for
#   the same reason (docs/late_samples.md).
SUITE_OVERRIDES = {"dds": {"stale_periods": 1000}, "estimator": {"stale_after": 0.002},
                   "controller": {"late_samples": {"clock": "stamp"}}}
FAULT_KEYS = {"ft_dropout"}
INJECT_KEYS = {"bad_samples"}
BAD_KINDS = ("wrong_names", "wrong_count", "non_finite", "wrong_length", "time_backwards")


class SpecError(Exception):
    pass


# --- spec --------------------------------------------------------------------------------------
def load_spec(path):
    try:
        with open(path, encoding="utf-8") as f:
            spec = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        raise SpecError(f"{path}: {e}") from e
    if not isinstance(spec, dict):
        raise SpecError(f"{path}: expected a mapping at the top level")
    for key in spec:
        if key not in SPEC_KEYS:
            raise SpecError(f"{path}: unknown key '{key}' (expected one of: "
                            f"{', '.join(sorted(SPEC_KEYS))})")
    for key in ("scenario", "duration", "expect"):
        if key not in spec:
            raise SpecError(f"{path}: missing key '{key}'")
    for key in spec.get("faults", {}) or {}:
        if key not in FAULT_KEYS:
            raise SpecError(f"{path}: faults: unknown key '{key}'")
    for key in spec.get("inject", {}) or {}:
        if key not in INJECT_KEYS:
            raise SpecError(f"{path}: inject: unknown key '{key}'")
    if not isinstance(spec["expect"], list) or not spec["expect"]:
        raise SpecError(f"{path}: expect: a non-empty list of {{metric, tolerance, ...}}")
    for i, e in enumerate(spec["expect"]):
        where = f"{path}: expect[{i}]"
        if not isinstance(e, dict) or "metric" not in e or "tolerance" not in e:
            raise SpecError(f"{where}: needs 'metric' and 'tolerance'")
        if e["metric"] not in METRICS:
            raise SpecError(f"{where}: unknown metric '{e['metric']}' (known: "
                            f"{', '.join(sorted(METRICS))})")
        allowed = {"metric", "tolerance", "why", "window"} | set(METRICS[e["metric"]][1])
        for key in e:
            if key not in allowed:
                raise SpecError(f"{where}: unknown key '{key}' for metric '{e['metric']}' "
                                f"(expected one of: {', '.join(sorted(allowed))})")
        for key in METRICS[e["metric"]][1]:
            if key not in e:
                raise SpecError(f"{where}: metric '{e['metric']}' needs '{key}'")
    spec["name"] = os.path.splitext(os.path.basename(path))[0]
    return spec


def merge(base, overrides):
    """Merges mapping `overrides` into `base` in place (nested mappings merged, others replaced)."""
    for key, value in overrides.items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            merge(base[key], value)
        else:
            base[key] = value


def resolve_scenario(spec, spec_path, source):
    s = spec["scenario"]
    if os.sep in s or s.endswith(".yaml"):
        return os.path.normpath(os.path.join(os.path.dirname(spec_path), s))
    return os.path.join(source, "config", "scenarios", s + ".yaml")


# --- recording ---------------------------------------------------------------------------------
class Recorder:
    """Takes every sample of the output topics in a background thread."""

    def __init__(self, participant, config, types):
        from cyclonedds.sub import DataReader
        from cyclonedds.topic import Topic
        prefix = config["dds"].get("topic_prefix", "rt/wbe/")
        self.limbs = list(config["limbs"].keys())
        self.contacts = [c if isinstance(c, str) else c["frame"]
                         for c in config["estimator"]["contacts"]]
        deep = types.reliable_qos(200000)
        self.readers = {}
        for limb in self.limbs:
            topic = Topic(participant, f"{prefix}{limb}/external_torques", types.JointState)
            self.readers[("tau_e", limb)] = DataReader(participant, topic, qos=deep)
            topic = Topic(participant, f"{prefix}{limb}/setpoints", types.Float64MultiArray)
            self.readers[("setpoints", limb)] = DataReader(participant, topic, qos=deep)
        for frame in self.contacts:
            topic = Topic(participant, f"{prefix}contacts/{frame}", types.WrenchStamped)
            self.readers[("contact", frame)] = DataReader(participant, topic, qos=deep)
        topic = Topic(participant, f"{prefix}joint_torques", types.JointState)
        self.readers[("joint_torques", "")] = DataReader(participant, topic, qos=deep)
        topic = Topic(participant, f"{prefix}status", types.EstimatorStatus)
        self.readers[("status", "")] = DataReader(participant, topic, qos=deep)
        # After each sample's setpoints the service publishes that sample's stamp here
        # (Float64MultiArray has no header): the i-th setpoints of a limb answer the i-th stamp.
        topic = Topic(participant, f"{prefix}setpoints_done", types.Header)
        self.readers[("setpoints_done", "")] = DataReader(participant, topic, qos=deep)
        self.data = {key: {} for key in self.readers}
        self.statuses = []
        self.done_stamps = []
        self.names = {}
        self.latest_stamp = -1.0
        self.stop = threading.Event()
        self.types = types
        self.thread = threading.Thread(target=self._loop, daemon=True)

    def matched(self):
        return all(r.get_subscription_matched_status().current_count > 0
                   for key, r in self.readers.items() if key[0] not in ("status",))

    def start(self):
        self.thread.start()

    def _loop(self):
        while not self.stop.is_set():
            got = self.take_all()
            if not got:
                time.sleep(0.001)
        self.take_all()

    def take_all(self):
        got = 0
        stamp_seconds = self.types.stamp_seconds
        for key, reader in self.readers.items():
            for s in reader.take(N=512):
                got += 1
                if not isinstance(s, self.types.IdlStruct):
                    continue  # an instance-state change without data (a writer went away)
                kind, name = key
                if kind == "status":
                    self.statuses.append((time.monotonic(), s))
                    continue
                if kind == "setpoints_done":
                    self.done_stamps.append(round(s.stamp.sec + 1e-9 * s.stamp.nanosec, 6))
                    continue
                t = stamp_seconds(s.header) if kind != "setpoints" else None
                if kind in ("tau_e", "joint_torques"):
                    self.names[key] = list(s.name)
                    self.data[key][round(t, 6)] = list(s.effort)
                    self.latest_stamp = max(self.latest_stamp, t)
                elif kind == "contact":
                    w = s.wrench
                    self.data[key][round(t, 6)] = [w.force.x, w.force.y, w.force.z,
                                                   w.torque.x, w.torque.y, w.torque.z]
                else:  # setpoints carry no stamp of their own: keep arrival order
                    self.data[key][len(self.data[key])] = (time.monotonic(), list(s.data))
        return got


# --- commands ----------------------------------------------------------------------------------
def send_commands(participant, config, types, commands, log):
    """Sends each {command, limb, mode, gains, frames, samples} to the service and waits for
    its reply; a refused command fails the scenario with the service's reason."""
    from cyclonedds.pub import DataWriter
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic
    prefix = config["dds"].get("topic_prefix", "rt/wbe/")
    writer = DataWriter(participant, Topic(participant, prefix + "command", types.Command),
                        qos=types.reliable_qos(16))
    reader = DataReader(participant,
                        Topic(participant, prefix + "command_reply", types.CommandReply),
                        qos=types.reliable_qos(16))
    deadline = time.monotonic() + PATIENCE
    while (writer.get_publication_matched_status().current_count == 0 or
           reader.get_subscription_matched_status().current_count == 0):
        if time.monotonic() > deadline:
            raise RuntimeError("the service's command topics never matched")
        time.sleep(0.01)
    for i, c in enumerate(commands, start=1):
        msg = types.Command(request_id=i, command=c["command"], limb=c.get("limb", ""),
                            mode=c.get("mode", ""), gains=[float(x) for x in c.get("gains", [])],
                            frames=list(c.get("frames", [])), samples=int(c.get("samples", 0)))
        # Resent every RESEND s until answered: discovery is asymmetric, so the first sample
        # may reach a service whose reader has not yet matched this writer (or its reply a
        # reader not yet matched). The service runs each (writer, request_id) once and answers
        # a resend with the stored reply (docs/dds.md, "Commands").
        reply, next_send = None, 0.0
        while reply is None:
            now = time.monotonic()
            if now > deadline:
                raise RuntimeError(f"no reply to command {i} ({c['command']})")
            if now >= next_send:
                writer.write(msg)
                next_send = now + RESEND
            for r in reader.take(N=16):
                if isinstance(r, types.IdlStruct) and r.request_id == i:
                    reply = r
            time.sleep(0.005)
        if not reply.success:
            raise RuntimeError(f"command {i} ({c['command']}) refused: {reply.reason}")
        log(f"command {i} ({c['command']} {c.get('limb', '')} {c.get('mode', '')}): ok")


# --- fault injection ---------------------------------------------------------------------------
def inject_bad_samples(participant, config, types, recorder, each, after, log):
    """Publishes `each` malformed joint states of every kind on the service's input topic once
    the plant's time has passed `after`; returns the counts sent per kind."""
    from cyclonedds.pub import DataWriter
    from cyclonedds.topic import Topic
    topic = Topic(participant, config["dds"].get("input_prefix", "rt/icub/") + "joint_states",
                  types.JointState)
    writer = DataWriter(participant, topic, qos=types.reliable_qos(1))
    deadline = time.monotonic() + PATIENCE
    while (recorder.latest_stamp < after or ("joint_torques", "") not in recorder.names):
        if time.monotonic() > deadline:
            raise RuntimeError("bad_samples: the service published nothing to time the injection")
        time.sleep(0.002)
    names = recorder.names[("joint_torques", "")]
    n = len(names)
    sent = {k: 0 for k in BAD_KINDS}
    for _ in range(each):
        for kind in BAD_KINDS:
            t = recorder.latest_stamp + 1e-4  # later than anything accepted so far
            nm, pos, vel = list(names), [0.0] * n, [0.0] * n
            if kind == "wrong_names":
                nm[0] = "no_such_joint"
            elif kind == "wrong_count":
                nm, pos, vel = nm[:-1], pos[:-1], vel[:-1]
            elif kind == "non_finite":
                pos[0] = float("nan")
            elif kind == "wrong_length":
                vel = vel[:-1]
            elif kind == "time_backwards":
                t = 0.0
            msg = types.JointState(header=types.Header(stamp=types.stamp_of(t), frame_id=""),
                                   name=nm, position=pos, velocity=vel, effort=[])
            writer.write(msg)
            sent[kind] += 1
            time.sleep(0.001)
    log(f"bad_samples: injected {sent}")
    return sent


# --- metrics -----------------------------------------------------------------------------------
def window_of(expect, duration):
    w = expect.get("window", [0.0, duration])
    return float(w[0]), float(w[1])


def truth_steps(run, window):
    return [t for t in run["truth_t"] if window[0] <= t <= window[1]]


def metric_tau_e_error(run, e, window):
    """max over the window and the limb's joints of |tau_e(DDS) - tau_e(truth)| [N m]."""
    key = ("tau_e", e["limb"])
    names = run["rec"].names.get(key)
    if names is None:
        return math.inf
    worst = 0.0
    for t in truth_steps(run, window):
        got = run["rec"].data[key].get(t)
        if got is None:
            return math.inf
        truth = run["truth"][t]["external_joint_torques"]
        err = max(abs(g - truth[j]) for g, j in zip(got, names))
        if err > worst:
            worst, run["worst_t"] = err, t
    return worst


def metric_tau_e_abs(run, e, window):
    """max over the window and every limb's joints of |tau_e(DDS)| [N m]."""
    worst = 0.0
    for limb in run["rec"].limbs:
        for t, effort in run["rec"].data[("tau_e", limb)].items():
            if window[0] <= t <= window[1]:
                worst = max(worst, max(abs(x) for x in effort))
    return worst


def contact_error(run, e, window, part):
    key = ("contact", e["frame"])
    worst = 0.0
    for t in truth_steps(run, window):
        got = run["rec"].data[key].get(t)
        if got is None:
            return math.inf
        truth = run["truth"][t]["contact_wrenches"][e["frame"]]
        d = [got[i] - truth[i] for i in part]
        err = math.sqrt(sum(x * x for x in d))
        if err > worst:
            worst, run["worst_t"] = err, t
    return worst


def metric_contact_force_error(run, e, window):
    """max over the window of |f(DDS) - f(truth)| at the contact frame [N]."""
    return contact_error(run, e, window, range(0, 3))


def metric_contact_moment_error(run, e, window):
    """max over the window of |m(DDS) - m(truth)| at the contact frame [N m]."""
    return contact_error(run, e, window, range(3, 6))


def metric_contact_force_bias(run, e, window):
    """max over the three axes of |mean over the window of (f(DDS) - f(truth))| at the contact
    frame [N]: zero-mean noise must leave no bias."""
    key = ("contact", e["frame"])
    sums, n = [0.0, 0.0, 0.0], 0
    for t in truth_steps(run, window):
        got = run["rec"].data[key].get(t)
        if got is None:
            return math.inf
        truth = run["truth"][t]["contact_wrenches"][e["frame"]]
        for i in range(3):
            sums[i] += got[i] - truth[i]
        n += 1
    return max(abs(x) / n for x in sums) if n else math.nan


def metric_weight_error(run, e, window):
    """max over the window of |sum of the frames' normal forces - m g| / (m g)."""
    weight = run["mass"] * 9.81
    worst = 0.0
    for t in truth_steps(run, window):
        total = 0.0
        for frame in e["frames"]:
            got = run["rec"].data[("contact", frame)].get(t)
            if got is None:
                return math.inf
            total += got[2]
        worst = max(worst, abs(total - weight) / weight)
    return worst


def metric_samples_lost(run, e, window):
    """Plant steps in the window with no tau_e on some limb (lock-step: none may be lost)."""
    lost = 0
    for t in truth_steps(run, window):
        if any(t not in run["rec"].data[("tau_e", limb)] for limb in run["rec"].limbs):
            lost += 1
    return lost


def statuses_in(run, window):
    """The status messages stamped in the window and received while the plant ran (after it
    stops, the service rightly reports its inputs stale)."""
    out = []
    for arrival, s in run["rec"].statuses:
        if arrival > run["sim_end"]:
            continue
        t = s.header.stamp.sec + 1e-9 * s.header.stamp.nanosec
        if window[0] <= t <= window[1]:
            out.append(s)
    return out


def metric_valid_fraction(run, e, window):
    """Fraction of the status messages stamped in the window that say estimates_valid."""
    ss = statuses_in(run, window)
    if not ss:
        return math.nan
    return sum(1 for s in ss if s.estimates_valid) / len(ss)


def metric_invalid_fraction(run, e, window):
    """Fraction of the status messages stamped in the window that say the estimates are not
    valid."""
    v = metric_valid_fraction(run, e, window)
    return 1.0 - v if not math.isnan(v) else v


def metric_nonzero_setpoints(run, e, window):
    """Setpoint messages answering a sample stamped in the window with a non-zero voltage (the
    i-th setpoints of a limb answer the i-th stamp on setpoints_done)."""
    count = 0
    stamps = run["rec"].done_stamps
    for limb in run["rec"].limbs:
        msgs = run["rec"].data[("setpoints", limb)]
        for i in range(min(len(msgs), len(stamps))):
            if window[0] <= stamps[i] <= window[1] and any(x != 0.0 for x in msgs[i][1]):
                count += 1
                if run.get("worst_t") is None or stamps[i] < run["worst_t"]:
                    run["worst_t"] = stamps[i]  # the first one
    return count


def metric_setpoints_active(run, e, window):
    """Share of the samples stamped in the window whose setpoints for `limb` are non-zero
    (checks that a control mode is really on before a fault is injected)."""
    stamps = run["rec"].done_stamps
    msgs = run["rec"].data[("setpoints", e["limb"])]
    inside = [i for i in range(min(len(msgs), len(stamps))) if window[0] <= stamps[i] <= window[1]]
    if not inside:
        return math.nan
    return sum(1 for i in inside if any(x != 0.0 for x in msgs[i][1])) / len(inside)


def metric_dropped(run, e, window):
    """|dropped_<kind> in the last status - injected of that kind|, summed over the kinds."""
    if not run["rec"].statuses:
        return math.inf
    last = run["rec"].statuses[-1][1]
    sent = run.get("injected", {})
    return sum(abs(getattr(last, "dropped_" + k) - sent.get(k, 0)) for k in BAD_KINDS)


def metric_service_exit(run, e, window):
    """The service's exit status after SIGINT at the end (0: it stayed up and shut down)."""
    return abs(run["serve_exit"])


METRICS = {
    # name: (function, required keys)
    "tau_e_error": (metric_tau_e_error, ("limb",)),
    "tau_e_abs": (metric_tau_e_abs, ()),
    "contact_force_error": (metric_contact_force_error, ("frame",)),
    "contact_moment_error": (metric_contact_moment_error, ("frame",)),
    "contact_force_bias": (metric_contact_force_bias, ("frame",)),
    "weight_error": (metric_weight_error, ("frames",)),
    "samples_lost": (metric_samples_lost, ()),
    "valid_fraction": (metric_valid_fraction, ()),
    "invalid_fraction": (metric_invalid_fraction, ()),
    "nonzero_setpoints": (metric_nonzero_setpoints, ()),
    "setpoints_active": (metric_setpoints_active, ("limb",)),
    "dropped_mismatch": (metric_dropped, ()),
    "service_exit": (metric_service_exit, ()),
}

# Metrics that must reach at least the tolerance (the others must stay at or below it).
AT_LEAST = {"valid_fraction", "invalid_fraction", "setpoints_active"}


# --- run ---------------------------------------------------------------------------------------
def model_mass(wbe, model):
    """The robot's total mass [kg], from `wbe model-info --json`."""
    out = subprocess.run([wbe, "model-info", "--model", model, "--json"], capture_output=True,
                         text=True, timeout=PATIENCE)
    if out.returncode != 0:
        raise RuntimeError(f"wbe model-info --model {model} failed: {out.stderr.strip()}")
    return float(json.loads(out.stdout)["total_mass_kg"])


def run_scenario(args):
    spec = load_spec(args.spec)
    name = spec["name"]
    work = os.path.join(args.results, name)
    os.makedirs(work, exist_ok=True)
    log_lines = []

    def log(message):
        line = f"[{name}] {message}"
        log_lines.append(line)
        print(line, file=sys.stderr, flush=True)

    sys.path.insert(0, os.path.join(args.source, "scripts"))
    import wbe_dds_types as types
    from cyclonedds.domain import DomainParticipant

    base_config = os.path.join(args.source, spec.get("config", "config/icub.yaml"))
    with open(base_config, encoding="utf-8") as f:
        config = yaml.safe_load(f)
    merge(config, SUITE_OVERRIDES)
    merge(config, spec.get("config_overrides") or {})
    if not os.path.isabs(str(config["robot"]["model"])) and \
            str(config["robot"]["model"]).endswith(".urdf"):
        config["robot"]["model"] = os.path.join(os.path.dirname(base_config),
                                                config["robot"]["model"])
    # The copy lives elsewhere: keep the motor description the base file names.
    controller = config.get("controller") or {}
    if "motors" in controller and not os.path.isabs(str(controller["motors"])):
        controller["motors"] = os.path.join(os.path.dirname(os.path.abspath(base_config)),
                                            controller["motors"])
    config_path = os.path.join(work, "config.yaml")
    with open(config_path, "w", encoding="utf-8") as f:
        yaml.safe_dump(config, f, sort_keys=False)
    scenario = resolve_scenario(spec, args.spec, args.source)
    truth_path = os.path.join(work, "truth.jsonl")
    domain = str(args.domain)

    participant = DomainParticipant(int(domain))
    rec = Recorder(participant, config, types)
    serve_err = open(os.path.join(work, "serve.stderr"), "w", encoding="utf-8")
    serve = subprocess.Popen([args.wbe, "serve", "--config", config_path, "--domain", domain],
                             stderr=serve_err)
    result = {"scenario": name, "description": spec.get("description", ""), "rows": []}
    try:
        deadline = time.monotonic() + PATIENCE
        while not rec.matched():
            if serve.poll() is not None:
                raise RuntimeError(f"wbe serve exited with {serve.returncode} before matching "
                                   f"(see {serve_err.name})")
            if time.monotonic() > deadline:
                raise RuntimeError("the suite never matched wbe serve's writers")
            time.sleep(0.01)
        rec.start()
        if spec.get("commands"):
            send_commands(participant, config, types, spec["commands"], log)
        log("matched wbe serve; starting the plant")
        sim_cmd = [args.wbe, "sim", "--dds", "--lockstep", "--config", config_path, "--domain",
                   domain, "--scenario", scenario, "--duration", str(spec["duration"]),
                   "--log", truth_path]
        dropout = (spec.get("faults") or {}).get("ft_dropout")
        if dropout:
            sim_cmd += ["--ft-dropout", f"{dropout['start']},{dropout['duration']}"]
        sim_err = open(os.path.join(work, "sim.stderr"), "w", encoding="utf-8")
        sim = subprocess.Popen(sim_cmd, stderr=sim_err)
        bad = (spec.get("inject") or {}).get("bad_samples")
        if bad:
            result["injected"] = inject_bad_samples(participant, config, types, rec,
                                                    int(bad["each"]), float(bad["after"]), log)
        sim_exit = sim.wait(timeout=PATIENCE * 10)
        sim_end = time.monotonic()
        if sim_exit != 0:
            raise RuntimeError(f"wbe sim --dds exited with {sim_exit} (see {sim_err.name})")
        # Let the last outputs and at least two more status messages arrive.
        n0 = len(rec.statuses)
        deadline = time.monotonic() + PATIENCE
        while len(rec.statuses) < n0 + 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        serve_alive = serve.poll() is None
        serve.send_signal(signal.SIGINT)
        serve_exit = serve.wait(timeout=PATIENCE)
        if not serve_alive:
            serve_exit = serve_exit or 99
        rec.stop.set()
        rec.thread.join(timeout=PATIENCE)
    finally:
        if serve.poll() is None:
            serve.kill()
        serve_err.close()

    truth = {}
    with open(truth_path, encoding="utf-8") as f:
        for line in f:
            record = json.loads(line)
            truth[round(record["t"], 6)] = record["truth"]
    run = {"rec": rec, "truth": truth, "truth_t": sorted(truth), "serve_exit": serve_exit,
           "injected": result.get("injected", {}), "sim_end": sim_end,
           "mass": model_mass(args.wbe, config["robot"]["model"])}
    ok_all = True
    for e in spec["expect"]:
        fn = METRICS[e["metric"]][0]
        window = window_of(e, float(spec["duration"]))
        run["worst_t"] = None
        value = fn(run, e, window)
        tol = float(e["tolerance"])
        at_least = e["metric"] in AT_LEAST
        ok = (value >= tol) if at_least else (value <= tol)
        ok = ok and not math.isnan(value)
        ok_all = ok_all and ok
        label = e["metric"] + "".join(
            " " + (",".join(map(str, e[k])) if isinstance(e[k], list) else str(e[k]))
            for k in METRICS[e["metric"]][1])
        result["rows"].append({"metric": label, "tolerance": ("≥ " if at_least else "≤ ") +
                               f"{tol:g}", "value": value, "pass": ok,
                               "window": list(window), "why": e.get("why", "")})
        at = f" at t = {run['worst_t']:.3f} s" if run["worst_t"] is not None else ""
        log(f"{label}: {value:.6g}{at} (tolerance {tol:g}) {'pass' if ok else 'FAIL'}")
    result["pass"] = ok_all
    with open(os.path.join(args.results, name + ".json"), "w", encoding="utf-8") as f:
        json.dump(result, f, indent=1)
    return 0 if ok_all else 1


def print_table(args):
    rows, missing, failed = [], [], False
    for spec_path in args.specs:
        name = os.path.splitext(os.path.basename(spec_path))[0]
        path = os.path.join(args.results, name + ".json")
        if not os.path.exists(path):
            missing.append(name)
            rows.append((name, "(no result: the scenario did not finish)", "", "", "FAIL"))
            continue
        with open(path, encoding="utf-8") as f:
            result = json.load(f)
        for r in result["rows"]:
            rows.append((name, r["metric"], r["tolerance"], f"{r['value']:.4g}",
                         "pass" if r["pass"] else "FAIL"))
            failed = failed or not r["pass"]
    header = ("scenario", "metric", "tolerance", "value", "result")
    widths = [max(len(str(x[i])) for x in rows + [header]) for i in range(5)]
    line = "  ".join("{:<%d}" % w for w in widths)
    text = [line.format(*header), "  ".join("-" * w for w in widths)]
    text += [line.format(*r) for r in rows]
    print("\n".join(text))
    # scripts/test.sh prints this file after ctest, which shows a passing test's output only
    # with -V.
    with open(os.path.join(args.results, "table.txt"), "w", encoding="utf-8") as f:
        f.write("\n".join(text) + "\n")
    return 1 if failed or missing else 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("spec")
    r.add_argument("--wbe", required=True)
    r.add_argument("--source", required=True)
    r.add_argument("--domain", type=int, required=True)
    r.add_argument("--results", required=True)
    t = sub.add_parser("table")
    t.add_argument("--results", required=True)
    t.add_argument("specs", nargs="+")
    args = parser.parse_args()
    try:
        return run_scenario(args) if args.cmd == "run" else print_table(args)
    except (SpecError, RuntimeError, subprocess.TimeoutExpired, OSError) as e:
        print(f"suite: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
