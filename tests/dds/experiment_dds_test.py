#!/usr/bin/env python3
"""`wbe experiment --dds` (docs/experiments.md, "Over DDS"): the paper's experiments run with the
plant in `wbe experiment` and the estimator and controller in a separate `wbe serve` process,
over DDS in lock-step. Short runs of identify_elbow and stiffness; each is checked against the
paper's targets and against the same run in-process:
  - identify_elbow: the resonance over DDS within one frequency bin of the in-process one and
    between 3.5 and 6 Hz;
  - stiffness (k_d = 0.3, 6 pushes): every joint's k within 10 % of k_d, and its 95 %
    interval overlapping the in-process one. The two rigs step the same plant with the same
    law, but the service's ddq is a finite difference of the velocities (in-process: the
    plant's), and the joints' stiction makes the rest position depend on the path: the points
    shift along the line, so the fits agree within their intervals, not to rounding.
  - torque_tracking (quick): tau_e follows tau_d = K_d (q - q_d) over DDS as in-process: per
    joint an RMS error below half the RMS of tau_d and within 25 % (+ 0.005 N m) of the
    in-process one (a sign or mapping error in the DDS path shows as several times larger).
Also: `wbe serve` must stop cleanly, with every step estimated and no sample dropped.

usage: experiment_dds_test.py WBE_EXE DOMAIN
(CYCLONEDDS_URI comes from ctest.)
"""

import json
import os
import signal
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from wbe_test import fail  # noqa: E402

PATIENCE = 600.0  # [s] upper bound of one experiment; reached only when something is broken
KD = 0.3  # [N m/rad]
PUSHES = 6


def experiment(wbe, name, out, extra, serve=None):
    cmd = [wbe, "experiment", name, "--quick", "--no-plot", "--out", out] + extra
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=PATIENCE)
    sys.stderr.write(run.stderr)
    if run.returncode != 0:
        fail(f"{' '.join(cmd)} exited with {run.returncode}:\n{run.stdout}{run.stderr}",
             *([serve] if serve else []))
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def main():
    wbe, domain = sys.argv[1], sys.argv[2]
    work = tempfile.mkdtemp(prefix="wbe_experiment_dds_")
    # A lock-step plant: the hold-ramp-zero rule on the samples' stamps (docs/late_samples.md).
    serve = subprocess.Popen([wbe, "serve", "--domain", domain, "--late-samples-clock", "stamp"],
                             stderr=subprocess.PIPE, text=True)
    dds = ["--dds", "--domain", domain]
    stiffness = ["--kd", str(KD), "--pushes", str(PUSHES)]
    id_dds = experiment(wbe, "identify_elbow", os.path.join(work, "id_dds"), dds, serve)
    st_dds = experiment(wbe, "stiffness", os.path.join(work, "st_dds"), dds + stiffness, serve)
    tt_dds = experiment(wbe, "torque_tracking", os.path.join(work, "tt_dds"), dds, serve)
    serve.send_signal(signal.SIGINT)
    try:
        serve.wait(timeout=60)
    except subprocess.TimeoutExpired:
        fail("wbe serve did not stop on SIGINT", serve)
    log = serve.stderr.read()
    if serve.returncode != 0:
        fail(f"wbe serve exited with {serve.returncode}:\n{log}")
    summary_line = [line for line in log.splitlines() if "stopped:" in line]
    if not summary_line:
        fail(f"wbe serve printed no shutdown summary:\n{log}")
    print(summary_line[-1])
    if " 0 samples dropped, 0 estimator errors" not in summary_line[-1]:
        fail(f"wbe serve dropped samples or rejected estimates: {summary_line[-1]}")

    id_local = experiment(wbe, "identify_elbow", os.path.join(work, "id_local"), [])
    st_local = experiment(wbe, "stiffness", os.path.join(work, "st_local"), stiffness)
    tt_local = experiment(wbe, "torque_tracking", os.path.join(work, "tt_local"), [])

    for s in (id_dds, st_dds, tt_dds):
        if s.get("transport") != "dds" or s.get("dds_domain") != int(domain):
            fail(f"summary.json does not say it ran over DDS on domain {domain}: {s}")
    f_dds, f_local = id_dds["resonance_hz"], id_local["resonance_hz"]
    bin_hz = id_dds["frequency_resolution_hz"]
    print(f"identify_elbow: resonance {f_dds:.3f} Hz over DDS, {f_local:.3f} Hz in-process "
          f"(bins of {bin_hz:.3f} Hz)")
    if not 3.5 <= f_dds <= 6.0:
        fail(f"the resonance over DDS is {f_dds} Hz, not near 5 Hz")
    if abs(f_dds - f_local) > bin_hz + 1e-9:
        fail(f"the resonance over DDS ({f_dds} Hz) is more than one bin from in-process "
             f"({f_local} Hz)")

    joints_dds = st_dds["stiffness"][0]["joints"]
    joints_local = st_local["stiffness"][0]["joints"]
    if st_dds["stiffness"][0]["kd"] != KD or set(joints_dds) != set(joints_local):
        fail(f"stiffness summaries do not match: {st_dds['stiffness']} vs {st_local['stiffness']}")
    for joint, fit in joints_dds.items():
        k, k_local = fit["k_measured"], joints_local[joint]["k_measured"]
        local = joints_local[joint]
        print(f"stiffness {joint}: k = {k:.4f} [{fit['ci_low']:.4f}, {fit['ci_high']:.4f}] over "
              f"DDS, {k_local:.4f} [{local['ci_low']:.4f}, {local['ci_high']:.4f}] in-process, "
              f"k_d = {KD}")
        if abs(k / KD - 1.0) > 0.10:
            fail(f"{joint}: k = {k} over DDS is not within 10 % of k_d = {KD}")
        if fit["ci_low"] > local["ci_high"] or local["ci_low"] > fit["ci_high"]:
            fail(f"{joint}: the 95 % intervals over DDS and in-process do not overlap")

    for joint, e in tt_dds["joints"].items():
        local = tt_local["joints"][joint]
        print(f"torque_tracking {joint}: RMS error {e['rms_error_nm']:.4f} N m over DDS, "
              f"{local['rms_error_nm']:.4f} in-process (RMS tau_d {e['rms_tau_desired_nm']:.4f})")
        if not e["rms_error_nm"] < 0.5 * e["rms_tau_desired_nm"]:
            fail(f"{joint}: tau_e does not follow tau_d over DDS")
        if e["rms_error_nm"] > 1.25 * local["rms_error_nm"] + 0.005:
            fail(f"{joint}: the tracking error over DDS is well above the in-process one")
    print("PASS")


if __name__ == "__main__":
    main()
