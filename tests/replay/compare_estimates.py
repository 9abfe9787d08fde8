#!/usr/bin/env python3
"""Compares `wbe replay` output with the expected output, line by line, as a strict consumer.

Every line must be a JSON object (NaN/Infinity rejected) with exactly the keys of the replay
format (t, joint_torques, external_joint_torques, contact_wrenches), the same joint and contact
names as the truth, and values within --tolerance of it (absolute, scaled by max(1, |truth|)).
Prints the largest error; exits 1 on any mismatch.

    compare_estimates.py estimates.jsonl truth.jsonl [--tolerance 1e-9]
"""
import argparse
import json
import sys

KEYS = {"t", "joint_torques", "external_joint_torques", "contact_wrenches"}


def _reject_constant(name):
    raise ValueError(f"non-JSON constant {name}")


def compare(estimates_path, truth_path, tolerance):
    """Returns (problems, largest scaled error, number of lines)."""
    worst = 0.0
    problems = []
    with open(estimates_path) as est_file, open(truth_path) as truth_file:
        est_lines = est_file.read().splitlines()
        truth_lines = truth_file.read().splitlines()
    if len(est_lines) != len(truth_lines):
        problems.append(f"{len(est_lines)} output lines for {len(truth_lines)} expected")
    for number, (est_text, truth_text) in enumerate(zip(est_lines, truth_lines), start=1):
        est = json.loads(est_text, parse_constant=_reject_constant)
        truth = json.loads(truth_text)
        if set(est) != KEYS:
            problems.append(f"line {number}: keys {sorted(est)}")
            continue
        if est["t"] != truth["t"]:
            problems.append(f"line {number}: t {est['t']} != {truth['t']}")
        for key in ("joint_torques", "external_joint_torques", "contact_wrenches"):
            if set(est[key]) != set(truth[key]):
                problems.append(f"line {number}: {key} names {sorted(est[key])}")
                continue
            for name, want in truth[key].items():
                got = est[key][name]
                if isinstance(want, list):
                    if not isinstance(got, list) or len(got) != len(want):
                        problems.append(f"line {number}: {key}.{name} = {got}")
                        continue
                    pairs = zip(got, want)
                else:
                    pairs = [(got, want)]
                for g, w in pairs:
                    if not isinstance(g, (int, float)):
                        problems.append(f"line {number}: {key}.{name}: {g} is not a number")
                        continue
                    error = abs(g - w) / max(1.0, abs(w))
                    worst = max(worst, error)
                    if error > tolerance:
                        problems.append(f"line {number}: {key}.{name}: {g} != {w}")
    return problems, worst, len(est_lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("estimates")
    parser.add_argument("truth")
    parser.add_argument("--tolerance", type=float, default=1e-9)
    args = parser.parse_args()
    problems, worst, lines = compare(args.estimates, args.truth, args.tolerance)
    for problem in problems[:20]:
        print(problem, file=sys.stderr)
    print(f"{lines} lines, largest scaled error {worst:.3g}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
