#!/usr/bin/env python3
"""Issue 13's plant scenarios: the online F/T offset tracker against the plant's truth.

Runs `wbe sim --scenario S --log ... --truth ...`, then `wbe replay --track-offsets` (the
tracker) and `wbe replay` with the offsets fixed at their true value at t = 0 (a batch
calibration, off by the drift afterwards), and compares both with the truth the sim writes
(`truth.ft_offsets`: the sensor model's offset, constant + drift + random walk, without the
white noise; `truth.external_joint_torques`; `truth.pushes`). Writes the goal table
(docs/estimator.md, "Online offset tracking: the plant scenarios") as JSON and text, and, with
matplotlib, the figures: offset error against time per sensor and |tau_e| error per limb.

    scripts/offsets_figures.py --wbe build/dev/service/wbe --scenario offsets_hanging \\
        --contacts root_link,l_hand,r_hand,l_lower_leg,r_lower_leg \\
        --work /tmp/offsets --figures docs/figures --summary docs/data/offsets_hanging.json

`--check` makes it a test: exit status 1 when a goal (with the given tolerances) fails. The
analysis needs only the standard library; the figures need matplotlib (Debian:
python3-matplotlib, for /usr/bin/python3).
"""

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import time

DEC = json.JSONDecoder()
AXES = ["fx", "fy", "fz", "tx", "ty", "tz"]


def field(line, key):
    """The value of the first `"key":` in a compact JSON line (parses that value only)."""
    i = line.find('"' + key + '":')
    if i < 0:
        return None
    value, _ = DEC.raw_decode(line, i + len(key) + 3)
    return value


def run(cmd, **kw):
    print("+ " + " ".join(cmd), file=sys.stderr, flush=True)
    started = time.monotonic()
    result = subprocess.run(cmd, **kw)
    if result.returncode != 0:
        sys.exit(f"offsets_figures.py: {cmd[0]} {cmd[1]} failed with exit status {result.returncode}")
    return time.monotonic() - started


def limb_of(joint):
    side = "left" if joint.startswith("l_") else "right" if joint.startswith("r_") else None
    if side is None:
        return "torso_head"
    if any(p in joint for p in ("shoulder", "elbow", "wrist")):
        return side + "_arm"
    return side + "_leg"


def write_config(source, path, supports, ft_offsets, offsets_file):
    """config/icub.yaml with an estimator.offset_tracking block and, for the batch run, the
    per-sensor offsets; motors.yaml copied beside it (the file refers to it)."""
    with open(os.path.join(source, "config", "icub.yaml")) as f:
        text = f.read()
    block = ["  offset_tracking:"]
    block.append("    supports: [" + ", ".join(supports) + "]")
    if offsets_file:
        block.append("    offsets_file: " + offsets_file)
    text = text.replace("estimator:\n", "estimator:\n" + "\n".join(block) + "\n", 1)
    if ft_offsets:
        lines = ["ft:"]
        for sensor, values in ft_offsets.items():
            lines.append(f"  {sensor}:")
            lines.append("    offset: [" + ", ".join(repr(v) for v in values) + "]")
        if "ft: {}\n" not in text:
            sys.exit("offsets_figures.py: config/icub.yaml has no 'ft: {}' line to replace")
        text = text.replace("ft: {}\n", "\n".join(lines) + "\n", 1)
    with open(path, "w") as f:
        f.write(text)
    shutil.copy(os.path.join(source, "config", "motors.yaml"), os.path.dirname(path))


def write_oracle_log(sim_path, truth_path, out_path):
    """The sim log with every F/T reading less the sensor model's true offset of its sample."""
    with open(sim_path) as fs, open(truth_path) as ft, open(out_path, "w") as out:
        for line, truth in zip(fs, ft):
            i = line.find('"ft":')
            ft_readings, end = DEC.raw_decode(line, i + 5)
            offsets = field(truth, "ft_offsets")
            corrected = {k: [v[a] - offsets[k][a] for a in range(6)]
                         for k, v in ft_readings.items()}
            out.write(line[:i + 5] + json.dumps(corrected, separators=(",", ":")) + line[end:])


class Window:
    """A push on one sensor's leaf, from its first sample to `after` s past its last: how far
    the offset estimate moves against the truth (and in absolute terms) from the sample before."""

    def __init__(self, t, err0, est0):
        self.start = t
        self.until = None
        self.err0 = err0
        self.est0 = est0
        self.move_f = self.move_m = self.raw_f = 0.0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--wbe", required=True)
    ap.add_argument("--source", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap.add_argument("--scenario", required=True, help="a name in config/scenarios or a path")
    ap.add_argument("--duration", type=float, help="shorter than the scenario's [s]")
    ap.add_argument("--contacts", help="replay --contacts (default: the configuration's)")
    ap.add_argument("--supports", default="", help="offset_tracking.supports, comma-separated")
    ap.add_argument("--trusted-start", action="store_true",
                    help="start the tracker from the true offsets at t = 0 (an offsets file)")
    ap.add_argument("--converged-after", type=float, default=60.0, help="[s] goal 1 and 3")
    ap.add_argument("--after-push", type=float, default=1.0,
                    help="[s] a push window runs this long past the push")
    ap.add_argument("--work", required=True, help="directory for the logs (large: ~14 KB/sample)")
    ap.add_argument("--figures", help="directory for the PNG figures")
    ap.add_argument("--summary", help="JSON summary file")
    ap.add_argument("--plot-every", type=int, default=10, help="samples per plotted point")
    ap.add_argument("--keep", action="store_true", help="keep the logs in --work")
    ap.add_argument("--check", action="store_true", help="exit 1 when a goal fails")
    ap.add_argument("--max-force-error", type=float, default=1.0, help="[N] goal 1")
    ap.add_argument("--max-moment-error", type=float, default=0.1, help="[N m] goal 1")
    ap.add_argument("--max-push-move", type=float, default=0.2, help="[N] goal 2")
    ap.add_argument("--max-push-tau-e", type=float, default=0.1, help="[N m] goal 2")
    ap.add_argument("--max-false-tau-e", type=float, default=0.1, help="[N m] goal 3")
    ap.add_argument("--expect-observable", default="",
                    help="with --check: these sensors must be tracking from --converged-after on")
    ap.add_argument("--expect-unobservable", default="",
                    help="with --check: these sensors must be reported unobservable")
    ap.add_argument("--min-pushes", type=int, default=0,
                    help="with --check: pushes on every observable sensor's leaf, at least")
    args = ap.parse_args()

    scenario = args.scenario
    if not scenario.endswith(".yaml"):
        scenario = os.path.join(args.source, "config", "scenarios", scenario + ".yaml")
    name = os.path.splitext(os.path.basename(scenario))[0]
    os.makedirs(args.work, exist_ok=True)
    work = lambda f: os.path.join(args.work, f)  # noqa: E731
    supports = [s for s in args.supports.split(",") if s]

    # --- the plant ---
    sim = [args.wbe, "sim", "--scenario", scenario, "--log", work("sim.jsonl"),
           "--truth", work("truth.jsonl")]
    if args.duration:
        sim += ["--duration", str(args.duration)]
    wall = {"sim": run(sim)}
    with open(work("truth.jsonl")) as f:
        first = f.readline()
    o0 = field(first, "ft_offsets")

    info = json.loads(subprocess.run(
        [args.wbe, "model-info", "-m", "iCubGenova04", "--json",
         "--sensors", "l_arm_ft,r_arm_ft,l_leg_ft,r_leg_ft"],
        check=True, capture_output=True, text=True).stdout)
    leaf_sensor = {s["child_side_submodel"]: s["name"] for s in info["sensors"]}
    frame_sensor = {}
    for k, sm in enumerate(info["submodels"]):
        for frame in sm["contact_frames"]:
            if k in leaf_sensor:
                frame_sensor[frame] = leaf_sensor[k]
    used = [s["name"] for s in info["sensors"]]

    # --- the two estimators ---
    offsets_file = None
    if args.trusted_start:
        offsets_file = "start_offsets.yaml"
        with open(work(offsets_file), "w") as f:
            for s in used:
                f.write(f"{s}: [" + ", ".join(repr(v) for v in o0[s]) + "]\n")
    write_config(args.source, work("track.yaml"), supports, None, offsets_file)
    write_config(args.source, work("batch.yaml"), supports, {s: o0[s] for s in used}, None)
    write_config(args.source, work("oracle.yaml"), supports, None, None)
    replay = [args.wbe, "replay", "--input", work("sim.jsonl")]
    if args.contacts:
        replay += ["--contacts", args.contacts]
    quiet = {"stderr": subprocess.DEVNULL}
    wall["replay_track"] = run(replay + ["--config", work("track.yaml"), "--output",
                                         work("track.jsonl"), "--track-offsets"], **quiet)
    wall["replay_batch"] = run(replay + ["--config", work("batch.yaml"), "--output",
                                         work("batch.jsonl")], **quiet)
    # The oracle: the same noisy readings less the true offsets of each sample; its tau_e error
    # is the white noise's alone, so tau_e(tracker) - tau_e(oracle) is what the offsets add.
    started = time.monotonic()
    write_oracle_log(work("sim.jsonl"), work("truth.jsonl"), work("oracle_in.jsonl"))
    wall["oracle_log"] = time.monotonic() - started
    oracle = [args.wbe, "replay", "--input", work("oracle_in.jsonl")]
    if args.contacts:
        oracle += ["--contacts", args.contacts]
    wall["replay_oracle"] = run(oracle + ["--config", work("oracle.yaml"), "--output",
                                          work("oracle.jsonl")], **quiet)
    os.remove(work("oracle_in.jsonl"))

    # --- the comparison, streamed ---
    T = args.converged_after
    err_after = {s: [0.0, 0.0] for s in used}          # max force / moment error, t >= T
    batch_err_after = {s: [0.0, 0.0] for s in used}
    last_bad = {s: [0.0, 0.0] for s in used}            # last t with error above the goal
    status_after = {s: set() for s in used}
    windows = {s: [] for s in used}
    open_window = {s: None for s in used}
    push_tau = {}        # joint -> [tracker, batch] max |tau_e error| while a push is on
    quiet_tau = {}       # joint -> [tracker, batch] max |tau_e error|, no push, t >= T
    flagged = 0
    series = {"t": [], "err": {s: [] for s in used}, "batch_err": {s: [] for s in used},
              "tau": {}, "push": {s: [] for s in used}, "any_push": []}
    bin_tau = {}
    prev_err = {s: [0.0] * 6 for s in used}
    prev_est = {s: [0.0] * 6 for s in used}
    n = 0
    t = 0.0
    with open(work("truth.jsonl")) as ft, open(work("track.jsonl")) as fk, \
            open(work("batch.jsonl")) as fb, open(work("oracle.jsonl")) as fo:
        for tl, kl, bl, ol in zip(ft, fk, fb, fo):
            t = field(tl, "t")
            truth_off = field(tl, "ft_offsets")
            truth_tau = field(tl, "external_joint_torques")
            pushes = field(tl, "pushes")
            est_off = field(kl, "ft_offsets")
            status = field(kl, "ft_offset_status")
            tau = field(kl, "external_joint_torques")
            tau_b = field(bl, "external_joint_torques")
            tau_o = field(ol, "external_joint_torques")
            if tau is None or tau_b is None or tau_o is None or est_off is None:
                flagged += 1
                continue
            pushed = set()
            for p in pushes:
                if any(abs(x) > 0.0 for x in p["wrench"]):
                    pushed.add(frame_sensor.get(p["frame"], "base"))
            any_push = bool(pushes) and any(any(abs(x) > 0.0 for x in p["wrench"]) for p in pushes)
            plot = n % args.plot_every == 0
            if plot:
                series["t"].append(t)
                series["any_push"].append(any_push)
            for s in used:
                err = [est_off[s][a] - truth_off[s][a] for a in range(6)]
                berr = [o0[s][a] - truth_off[s][a] for a in range(6)]
                ef = max(abs(e) for e in err[:3])
                em = max(abs(e) for e in err[3:])
                if ef > args.max_force_error:
                    last_bad[s][0] = t
                if em > args.max_moment_error:
                    last_bad[s][1] = t
                if t >= T:
                    err_after[s][0] = max(err_after[s][0], ef)
                    err_after[s][1] = max(err_after[s][1], em)
                    batch_err_after[s][0] = max(batch_err_after[s][0], max(abs(e) for e in berr[:3]))
                    batch_err_after[s][1] = max(batch_err_after[s][1], max(abs(e) for e in berr[3:]))
                    status_after[s].add(status[s])
                # Push windows on this sensor's leaf.
                w = open_window[s]
                if s in pushed:
                    if w is None:
                        w = Window(t, prev_err[s], prev_est[s])
                        open_window[s] = w
                        windows[s].append(w)
                    w.until = None
                elif w is not None and w.until is None:
                    w.until = t + args.after_push
                if w is not None:
                    d = [err[a] - w.err0[a] for a in range(6)]
                    w.move_f = max(w.move_f, max(abs(x) for x in d[:3]))
                    w.move_m = max(w.move_m, max(abs(x) for x in d[3:]))
                    w.raw_f = max(w.raw_f, max(abs(est_off[s][a] - w.est0[a]) for a in range(3)))
                    if w.until is not None and t >= w.until:
                        open_window[s] = None
                prev_err[s] = err
                prev_est[s] = est_off[s]
                if plot:
                    series["err"][s].append(err)
                    series["batch_err"][s].append(berr)
                    series["push"][s].append(s in pushed)
            for j, true in truth_tau.items():
                # Against the truth (white noise included), and against the oracle (what the
                # offsets add): tracker, batch.
                e = (abs(tau[j] - true), abs(tau_b[j] - true), abs(tau[j] - tau_o[j]),
                     abs(tau_b[j] - tau_o[j]), abs(tau_o[j] - true))
                if any_push:
                    m = push_tau.setdefault(j, [0.0] * 5)
                elif t >= T:
                    m = quiet_tau.setdefault(j, [0.0] * 5)
                else:
                    m = None
                if m is not None:
                    for k in range(5):
                        m[k] = max(m[k], e[k])
                limb = limb_of(j)
                b = bin_tau.setdefault(limb, [0.0] * 5)
                for k in range(5):
                    b[k] = max(b[k], e[k])
            if plot:
                for limb, v in bin_tau.items():
                    series["tau"].setdefault(limb, []).append(v)
                bin_tau = {}
            n += 1

    # --- the goals ---
    observable = [s for s in used if status_after[s] and status_after[s] <= {"tracking"}]
    summary = {"scenario": name, "duration": t, "samples": n, "flagged": flagged,
               "converged_after": T, "wall_s": wall, "load_average": os.getloadavg(),
               "trusted_start": args.trusted_start, "supports": supports, "sensors": {}}
    failures = []
    for s in used:
        ws = windows[s]
        row = {
            "status_after": sorted(status_after[s]),
            "observable": s in observable,
            "max_force_error_after": err_after[s][0],
            "max_moment_error_after": err_after[s][1],
            "batch_max_force_error_after": batch_err_after[s][0],
            "batch_max_moment_error_after": batch_err_after[s][1],
            "within_goal_from": {"force": last_bad[s][0], "moment": last_bad[s][1]},
            "pushes": len(ws),
            "push_move_force": max((w.move_f for w in ws), default=0.0),
            "push_move_moment": max((w.move_m for w in ws), default=0.0),
            "push_raw_move_force": max((w.raw_f for w in ws), default=0.0),
        }
        summary["sensors"][s] = row
        if s in observable:
            if row["max_force_error_after"] > args.max_force_error:
                failures.append(f"{s}: force error {row['max_force_error_after']:.3g} N after {T} s")
            if row["max_moment_error_after"] > args.max_moment_error:
                failures.append(f"{s}: moment error {row['max_moment_error_after']:.3g} N m after {T} s")
            if row["push_move_force"] >= args.max_push_move:
                failures.append(f"{s}: offset moved {row['push_move_force']:.3g} N during a push")
    summary["tau_e"] = {}
    keys = ("error", "error_batch", "offset_part", "offset_part_batch", "noise_floor")
    for j in sorted(set(push_tau) | set(quiet_tau)):
        p = push_tau.get(j, [0.0] * 5)
        q = quiet_tau.get(j, [0.0] * 5)
        row = {}
        for k, key in enumerate(keys):
            row["push_" + key] = p[k]
            row["quiet_" + key] = q[k]
        summary["tau_e"][j] = row
    # tau_e goals on the joints whose tau_e comes from an observable sensor's leaf (the arm
    # and leg joints proximal to it included); a limb whose sensor is unobservable is reported.
    limb_sensor = {"left_arm": "l_arm_ft", "right_arm": "r_arm_ft", "left_leg": "l_leg_ft",
                   "right_leg": "r_leg_ft"}
    summary["limbs"] = {}
    for limb, sensor in limb_sensor.items():
        joints = [j for j in summary["tau_e"] if limb_of(j) == limb]
        if not joints:
            continue
        row = {"sensor": sensor, "observable": sensor in observable}
        for key in [w + "_" + k for w in ("push", "quiet") for k in keys]:
            worst = max(joints, key=lambda j: summary["tau_e"][j][key])
            row[key] = summary["tau_e"][worst][key]
            row[key + "_joint"] = worst
        summary["limbs"][limb] = row
        # The goals on tau_e are on what the offsets add (the oracle's noise floor is the
        # sensor's, whatever the tracker does); the error against the truth is reported beside.
        if row["observable"]:
            if row["push_offset_part"] > args.max_push_tau_e:
                failures.append(f"{limb}: tau_e error from the offsets {row['push_offset_part']:.3g}"
                                f" N m ({row['push_offset_part_joint']}) during a push")
            if row["quiet_offset_part"] > args.max_false_tau_e:
                failures.append(f"{limb}: false tau_e from the offsets "
                                f"{row['quiet_offset_part']:.3g} N m "
                                f"({row['quiet_offset_part_joint']}) outside the pushes after {T} s")
    for s in [x for x in args.expect_observable.split(",") if x]:
        if s not in observable:
            failures.append(f"{s}: expected observable, reported {sorted(status_after.get(s, []))}")
    for s in [x for x in args.expect_unobservable.split(",") if x]:
        if status_after.get(s) != {"unobservable"}:
            failures.append(f"{s}: expected unobservable, reported {sorted(status_after.get(s, []))}")
    for s in observable:
        if len(windows[s]) < args.min_pushes:
            failures.append(f"{s}: {len(windows[s])} pushes on its leaf, expected {args.min_pushes}")
    summary["failures"] = failures

    # --- the table ---
    print(f"\n{name}: {n} samples ({t:.1f} s), {flagged} flagged; goals after {T} s; "
          f"load {os.getloadavg()[0]:.1f}")
    print(f"{'sensor':10} {'status':14} {'|e_f| N':>9} {'|e_m| N m':>10} {'batch e_f':>10} "
          f"{'batch e_m':>10} {'<1N from':>9} {'push mv N':>10} {'raw mv N':>9} pushes")
    for s, r in summary["sensors"].items():
        print(f"{s:10} {','.join(r['status_after']):14} {r['max_force_error_after']:9.4f} "
              f"{r['max_moment_error_after']:10.5f} {r['batch_max_force_error_after']:10.4f} "
              f"{r['batch_max_moment_error_after']:10.5f} {r['within_goal_from']['force']:9.3f} "
              f"{r['push_move_force']:10.4f} {r['push_raw_move_force']:9.4f} {r['pushes']}")
    print("max over the limb's joints of |tau_e error| [N m]: against the truth (noise floor: "
          "the oracle's), and the offsets' part (tau_e - oracle's); tracker / batch")
    print(f"{'limb':10} {'obs':5} {'push: truth':>17} {'floor':>7} {'offsets':>17} "
          f"{'quiet: truth':>17} {'floor':>7} {'offsets':>17}")
    for limb, r in summary["limbs"].items():
        print(f"{limb:10} {str(r['observable'])[0]:5} "
              f"{r['push_error']:8.4f}/{r['push_error_batch']:8.4f} {r['push_noise_floor']:7.4f} "
              f"{r['push_offset_part']:8.4f}/{r['push_offset_part_batch']:8.4f} "
              f"{r['quiet_error']:8.4f}/{r['quiet_error_batch']:8.4f} {r['quiet_noise_floor']:7.4f} "
              f"{r['quiet_offset_part']:8.4f}/{r['quiet_offset_part_batch']:8.4f}")
    for f in failures:
        print("FAIL: " + f)
    if args.summary:
        os.makedirs(os.path.dirname(os.path.abspath(args.summary)), exist_ok=True)
        with open(args.summary, "w") as f:
            json.dump(summary, f, indent=1, sort_keys=True)
            f.write("\n")
    if args.figures:
        figures(args.figures, name, used, observable, series, summary, args)
    if not args.keep:
        for f in ("sim.jsonl", "truth.jsonl", "track.jsonl", "batch.jsonl", "oracle.jsonl"):
            os.remove(work(f))
    if args.check and failures:
        sys.exit(1)


def figures(directory, name, used, observable, series, summary, args):
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("offsets_figures.py: no matplotlib: no figures (Debian: python3-matplotlib)",
              file=sys.stderr)
        return
    os.makedirs(directory, exist_ok=True)
    t = series["t"]
    fig, axes = plt.subplots(len(used), 2, figsize=(12, 2.4 * len(used)), sharex=True)
    for row, s in enumerate(used):
        for col, (lo, unit, goal) in enumerate(((0, "N", args.max_force_error),
                                                (3, "N m", args.max_moment_error))):
            ax = axes[row][col]
            for a in range(lo, lo + 3):
                ax.plot(t, [e[a] for e in series["err"][s]], lw=0.8, label=AXES[a])
            for a in range(lo, lo + 3):
                ax.plot(t, [e[a] for e in series["batch_err"][s]], lw=0.8, ls="--", color="0.5",
                        label="batch (offsets of t = 0)" if a == lo else None)
            ax.axhline(goal, color="r", lw=0.6, ls=":")
            ax.axhline(-goal, color="r", lw=0.6, ls=":")
            ax.axvline(args.converged_after, color="k", lw=0.6, ls=":")
            push = series["push"][s]
            for i in range(len(t)):
                if push[i] and (i == 0 or not push[i - 1]):
                    j = i
                    while j < len(t) and push[j]:
                        j += 1
                    ax.axvspan(t[i], t[min(j, len(t) - 1)], color="orange", alpha=0.25, lw=0)
            ax.set_ylim(-3 * goal, 3 * goal)
            status = "observable" if s in observable else "unobservable"
            ax.set_title(f"{s} ({status}): offset error [{unit}]", fontsize=9)
            if row == len(used) - 1:
                ax.set_xlabel("t [s]")
            ax.legend(fontsize=6, loc="upper right", ncol=4)
    fig.suptitle(f"{name}: tracked offset minus truth (orange: a push on this sensor's leaf; "
                 f"red: the goal; dashed: batch calibration)", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, f"{name}_offset_error.png"), dpi=90)
    plt.close(fig)

    limbs = [l for l in ("left_arm", "right_arm", "left_leg", "right_leg") if l in series["tau"]]
    fig, axes = plt.subplots(len(limbs), 1, figsize=(12, 2.2 * len(limbs)), sharex=True)
    for ax, limb in zip(axes, limbs):
        v = series["tau"][limb]
        ax.semilogy(t, [max(x[1], 1e-5) for x in v], lw=0.6, color="0.6",
                    label="batch calibration vs truth")
        ax.semilogy(t, [max(x[0], 1e-5) for x in v], lw=0.6, label="tracker vs truth")
        ax.semilogy(t, [max(x[4], 1e-5) for x in v], lw=0.6, color="k", alpha=0.5,
                    label="exact offsets vs truth (the white noise's floor)")
        ax.semilogy(t, [max(x[2], 1e-5) for x in v], lw=0.6, color="g",
                    label="tracker vs exact offsets (the offsets' part)")
        ax.axhline(args.max_false_tau_e, color="r", lw=0.6, ls=":")
        ax.set_ylabel("N m")
        ax.set_title(f"{limb}: max over its joints and {args.plot_every} samples of the tau_e "
                     f"error (orange: a push on the robot)", fontsize=9)
        push = series["any_push"]
        for i in range(len(t)):
            if push[i] and (i == 0 or not push[i - 1]):
                j = i
                while j < len(t) and push[j]:
                    j += 1
                ax.axvspan(t[i], t[min(j, len(t) - 1)], color="orange", alpha=0.25, lw=0)
        ax.legend(fontsize=6, loc="upper left", ncol=2)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(directory, f"{name}_tau_e_error.png"), dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    main()
