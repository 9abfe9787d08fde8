#!/usr/bin/env python3
"""Byte-for-byte A/B check of two `wbe replay` runs on the same logs (docs/replay.md,
"Performance": the output must not change when the replay gets faster).

The logs: a synthetic one (replay_generate), the same with holes (a sensor missing for a while,
so it goes stale), the same against a config that saturates a sensor, a small arm log with every
kind of bad line between good ones, and a plant log (`wbe sim`, when --scenario is given). For
each, the two runs must give the same exit status, the same stdout bytes and the same stderr
(the timing at the end of the summary line aside), with 1 and with 2 threads; and B's output
with 2 threads must be B's with 1.

  A: --old WBE [--old-env K=V]   B: --new WBE [--new-env K=V]
ctest runs it on one binary: A with WBE_REPLAY_JSON=reference (the hand-written JSON reader),
B with the default (simdjson). By hand, --old can be a build of an older commit.
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys

SENSORS = "l_arm_ft,r_arm_ft,l_leg_ft,r_leg_ft"
CONTACTS = "root_link,l_hand,r_hand,l_sole,r_sole"
ICUB = ["--model", "iCubGenova04", "--sensors", SENSORS, "--contacts", CONTACTS]


def arm_line(t, extra="", q='"j1": 0.3, "j2": -0.2', ft='"arm_ft": [1, 2, -3, 0.1, 0.2, 0.3]'):
    return ('{"t": %s, "q": {%s}, "dq": {"j1": 0.1}, "ddq": {"j2": 1}, '
            '"base": {"proper_acceleration": [0, 0, 9.81]}, "ft": {%s}%s}' % (t, q, ft, extra))


# Bad lines of every kind (and a few good ones written unusually), one after each good line.
ARM_CASES = [
    '{"t": 0.002, "q": {"j1": ',
    "[1, 2, 3]", "", "   ", "\ufeff" + arm_line(0.003), " " + arm_line(0.0031),
    arm_line(0.004, q='"j1": 0.3, "j2": -0.2, "elbow": 1'),
    '{"t": 0.005, "q": {"j1": 0, "j2": 0}, "dq": {"j3": 1}, '
    '"base": {"proper_acceleration": [0, 0, 9.81]}}',
    arm_line(0.006, ft='"hand_ft": [0, 0, 0, 0, 0, 0]'),
    arm_line(0.007, q='"j1": 0.3'),
    arm_line(0.008, ft='"arm_ft": [1, 2, NaN, 0, 0, 0]'),
    arm_line(0.009, q='"j1": 1e400, "j2": -0.2'),
    arm_line(0.0091, q='"j1": 1e-400, "j2": -0'),
    arm_line(-0, q='"j1": -0, "j2": -0.0'),
    arm_line(0.0092, q='"j1": 99999999999999999999999, "j2": -9223372036854775809'),
    arm_line(0.0093, q='"j1": 18446744073709551615, "j2": -9223372036854775808'),
    arm_line(0.010, q='"j1": -Infinity, "j2": -0.2'),
    arm_line(0.011, ft='"arm_ft": [1, 2, 3, 4, 5]'),
    '{"t": 0.012, "q": {"j1": 0, "j2": 0}, "base": {"proper_acceleration": [0, 0, 9.81, 1]}}',
    arm_line(0.013, q='"j1": "0.3", "j2": -0.2'),
    '{"q": {"j1": 0, "j2": 0}, "base": {"proper_acceleration": [0, 0, 9.81]}}',
    arm_line(0.015, ', "temperature": 30'),
    arm_line(0.016, q='"j1": 0.3, "j2": -0.2, "j1": 0.4'),
    '{"q": {"nope": 1}, "t": 0.017}',
    arm_line(0.018, ', "contacts": ["base", "fingertip"]'),
    arm_line(0.019, ', "contacts": ["base"]'),
    arm_line(0.0195, ', "contacts": ["base", {"frame": "tip", "kind": "force"}]'),
    arm_line(0.0196, ', "contacts": ["base", {"frame": "tip", "kind": "force_direction", '
             '"direction": [0, 0, 2]}]'),
    '{"t": 0.020, "q": {"j1": 0, "j2": 0}}',
    arm_line(0.021, ft='"arm_ft": [1, 2, null, 0, 0, 0]'),
    arm_line(0.022, ', "base": {"proper_acceleration": [0, 0, 9.81]}'),
    arm_line(0.023) + " trailing",
    arm_line(0.0231) + ",",
    '{"t": 0.024, "q": [0.3, -0.2], "base": {"proper_acceleration": [0, 0, 9.81]}}',
    arm_line(0.025, ', "contacts": []'),
    arm_line(0.026, ', "truth": {"a": [1, {"b": null}], "c": "\\u00e9"}, "sensors": {}'),
    arm_line(0.027, ', "truth": {"a": "\\ud800"}'),
    arm_line(0.028, ', "truth": {"a": "tab\there"}'),
    arm_line(0.029, ', "truth": {"a": "\xff"}'),
    arm_line(0.030, ', "contacts": ["base", "ti\\u0070"]'),
    arm_line(0.031, ', "q\\u0000": 1'),
    arm_line(0.032, ', "truth": ' + "[" * 20 + "]" * 20),
    arm_line(0.033, ', "truth": {"x": ' + "[" * 70 + "]" * 70 + "}"),
    '{"t": 1E-2, "q": {"j1": 3e+0, "j2": -2.5E-1}, "base": {"proper_acceleration": [0, 0, 9.81]}}',
    arm_line(0.034, q='"j1": 01, "j2": 0'),
    arm_line(0.035, q='"j1": 1., "j2": 0'),
    arm_line(0.036, q='"j1": true, "j2": false'),
    '{"t":0.037,"q":{"j1":0.3,"j2":-0.2},"base":{"proper_acceleration":[0,0,9.81]}}',
    '\t{"t": 0.038, "q": {"j1": 0.3, "j2": -0.2}, "base": {"proper_acceleration": [0, 0, 9.81]}}\t',
]


def write(path, lines, crlf_last=True):
    with open(path, "w", encoding="utf-8", newline="") as f:
        for i, line in enumerate(lines):
            f.write(line + ("\r\n" if crlf_last and i == len(lines) - 1 else "\n"))


def make_logs(args, work):
    """(name, input path, flags) for each log."""
    logs = []
    synthetic = os.path.join(work, "synthetic.jsonl")
    subprocess.run([args.generate, "--samples", "300", "--seed", "11", "--sensors", SENSORS,
                    "--contacts", CONTACTS, "--output", synthetic], check=True)
    logs.append(("synthetic", synthetic, ICUB))

    # Holes: r_arm_ft absent on lines 40-199 (stale after estimator.stale_after), l_leg_ft on
    # every third line, and the base's angular terms dropped on some lines.
    with open(synthetic) as f:
        records = [json.loads(line) for line in f]
    holed = []
    for i, record in enumerate(records):
        if 40 <= i < 200:
            record["ft"].pop("r_arm_ft", None)
        if i % 3 == 0:
            record["ft"].pop("l_leg_ft", None)
        if i % 7 == 0:
            record["base"].pop("angular_acceleration", None)
        holed.append(json.dumps(record, separators=(",", ":")))
    holed_path = os.path.join(work, "holed.jsonl")
    write(holed_path, holed)
    logs.append(("holed", holed_path, ICUB))

    saturation = os.path.join(work, "saturated.yaml")
    with open(saturation, "w") as f:
        f.write("ft:\n  r_arm_ft:\n    saturation: [1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6]\n"
                "  l_leg_ft:\n    saturation: [60, 60, 60, 20, 20, 20]\n")
    logs.append(("saturated", synthetic, ICUB + ["--config", saturation]))

    arm = []
    for i, case in enumerate(ARM_CASES):
        arm.append(arm_line(0.1 + 0.001 * i))
        arm.append(case)
    arm.append(arm_line(1.0))
    arm_path = os.path.join(work, "arm_bad_lines.jsonl")
    write(arm_path, arm)
    logs.append(("arm_bad_lines", arm_path,
                 ["--model", args.arm_urdf, "--sensors", "arm_ft", "--contacts", "base,tip"]))

    if args.scenario:
        plant = os.path.join(work, "plant.jsonl")
        subprocess.run([args.new, "sim", "--scenario", args.scenario, "--log", plant],
                       check=True, capture_output=True)
        logs.append(("plant", plant, ["--config", args.config]))
    return logs


def run(wbe, env_pairs, flags, input_path, output_path, threads):
    env = dict(os.environ)
    env.pop("WBE_REPLAY_JSON", None)
    env["OMP_NUM_THREADS"] = str(threads)
    for pair in env_pairs:
        key, _, value = pair.partition("=")
        env[key] = value
    result = subprocess.run([wbe, "replay", *flags, "--input", input_path, "--output",
                             output_path], env=env, capture_output=True)
    # The summary's wall time is the only thing allowed to differ.
    err = re.sub(rb", [0-9.e+-]+ s\n$", b", <time> s\n", result.stderr)
    with open(output_path, "rb") as f:
        return result.returncode, f.read(), err


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--old", required=True, help="wbe for run A")
    parser.add_argument("--new", required=True, help="wbe for run B (also runs wbe sim)")
    parser.add_argument("--old-env", action="append", default=[], help="K=V for run A")
    parser.add_argument("--new-env", action="append", default=[], help="K=V for run B")
    parser.add_argument("--generate", required=True, help="replay_generate")
    parser.add_argument("--arm-urdf", required=True, help="tests/replay/data/two_sensor_arm.urdf")
    parser.add_argument("--scenario", help="a wbe sim scenario for the plant log")
    parser.add_argument("--config", default="config/icub.yaml", help="config of the plant log")
    parser.add_argument("--work-dir", required=True)
    args = parser.parse_args()
    shutil.rmtree(args.work_dir, ignore_errors=True)
    os.makedirs(args.work_dir)

    failures = 0
    for name, input_path, flags in make_logs(args, args.work_dir):
        by_threads = {}
        for threads in (1, 2):
            a = run(args.old, args.old_env, flags, input_path,
                    os.path.join(args.work_dir, f"{name}_{threads}_a.jsonl"), threads)
            b = run(args.new, args.new_env, flags, input_path,
                    os.path.join(args.work_dir, f"{name}_{threads}_b.jsonl"), threads)
            lines = a[1].count(b"\n")
            by_threads[threads] = b[1]
            if a == b:
                print(f"{name}, {threads} thread(s): identical ({lines} lines, exit {a[0]})")
                continue
            failures += 1
            print(f"{name}, {threads} thread(s): DIFFERENT (exit {a[0]} vs {b[0]})")
            for what, x, y in (("stdout", a[1], b[1]), ("stderr", a[2], b[2])):
                xl, yl = x.split(b"\n"), y.split(b"\n")
                for i, (p, q) in enumerate(zip(xl, yl)):
                    if p != q:
                        print(f"  {what} line {i + 1}:\n    A {p[:300]!r}\n    B {q[:300]!r}")
                        break
                if len(xl) != len(yl):
                    print(f"  {what}: {len(xl)} vs {len(yl)} lines")
        if by_threads[1] != by_threads[2]:
            failures += 1
            print(f"{name}: B's output with 2 threads differs from its output with 1")
    if failures:
        sys.exit(f"{failures} run(s) differ")
    print("all outputs byte-identical")


if __name__ == "__main__":
    main()
