#!/usr/bin/env python3
"""ctest: the built `wbe replay` on a generated, physically consistent log.

1. replay_generate writes samples.jsonl and truth.jsonl (core RNEA + SensorWrench with known
   contact wrenches, never the estimator);
2. `wbe replay` with files must exit 0 and match the truth to 1e-9 (compare_estimates.py: a
   strict json consumer, NaN rejected, exactly the spec's keys);
3. the same through stdin/stdout with a malformed line 3 of 6 must exit 1, keep the output
   aligned (6 lines, line 3 = {"t": 0.5, "error": ...}) and name line 3 on stderr.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare_estimates  # noqa: E402

SENSORS = "l_arm_ft,r_arm_ft,l_leg_ft,r_leg_ft"
CONTACTS = "root_link,l_hand,r_hand,l_sole,r_sole"


def fail(message):
    print(message, file=sys.stderr)
    sys.exit(1)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--generate", required=True)
    parser.add_argument("--wbe", required=True)
    parser.add_argument("--work-dir", required=True)
    args = parser.parse_args()
    shutil.rmtree(args.work_dir, ignore_errors=True)
    os.makedirs(args.work_dir)
    samples = os.path.join(args.work_dir, "samples.jsonl")
    truth = os.path.join(args.work_dir, "truth.jsonl")
    estimates = os.path.join(args.work_dir, "estimates.jsonl")

    subprocess.run([args.generate, "--samples", "50", "--seed", "7", "--sensors", SENSORS,
                    "--contacts", CONTACTS, "--output", samples, "--truth", truth], check=True)

    run = subprocess.run([args.wbe, "replay", "--model", "iCubGenova04", "--input", samples,
                          "--output", estimates, "--base-frame", "root_link", "--sensors",
                          SENSORS, "--contacts", CONTACTS], capture_output=True, text=True)
    if run.returncode != 0:
        fail(f"wbe replay exited {run.returncode} on a clean log:\n{run.stderr}")
    problems, worst, lines = compare_estimates.compare(estimates, truth, 1e-9)
    if problems:
        fail("estimates differ from the truth:\n" + "\n".join(problems[:20]))
    print(f"clean log: {lines} lines, largest scaled error {worst:.3g}")

    with open(samples) as f:
        good = f.read().splitlines()[:5]
    bad_input = "\n".join(good[:2] + ['{"t": 0.5, "q": '] + good[2:]) + "\n"
    run = subprocess.run([args.wbe, "replay", "--model", "iCubGenova04", "--input", "-",
                          "--output", "-", "--sensors", SENSORS, "--contacts", CONTACTS],
                         input=bad_input, capture_output=True, text=True)
    if run.returncode != 1:
        fail(f"wbe replay exited {run.returncode} (want 1) with a malformed line:\n{run.stderr}")
    if "<stdin>:3: error: malformed JSON" not in run.stderr:
        fail(f"stderr does not name line 3:\n{run.stderr}")
    out = run.stdout.splitlines()
    if len(out) != 6:
        fail(f"want 6 output lines, got {len(out)}")
    third = json.loads(out[2])
    if set(third) != {"t", "error"} or third["t"] != 0.5 or \
            not third["error"].startswith("malformed JSON at column"):
        fail(f"line 3 of the output is not its error record: {out[2]}")
    for number in (1, 2, 4, 5, 6):
        record = json.loads(out[number - 1])
        if set(record) != compare_estimates.KEYS:
            fail(f"line {number} is not an estimate: {out[number - 1][:200]}")
    print("malformed line: exit 1, aligned, line 3 named")


if __name__ == "__main__":
    main()
