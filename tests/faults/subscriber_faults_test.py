#!/usr/bin/env python3
"""Subscriber faults (issue 15 item 4; docs/faults.md): a subscriber that never takes samples,
and 10 subscribers at once, do not change `wbe serve`'s sample -> tau_e latency by more than
10 % nor lose a sample.

Each run is wbe_bench_dds_latency (its own `wbe serve`, 1 kHz, the robot bridge and a tau_e
reader: bench/dds_latency.cpp) with, beside it, the phase's extra subscribers
(wbe_fault_subscriber processes, each its own participant, reading every tau_e, the joint
torques, the contacts and the status):
  baseline   none
  never      one that never takes (reliable keep-last 1)
  never_all  one that never takes, reliable KEEP_ALL (its history fills up and stays full)
  ten_viewers  10 that take every sample of one topic (the left arm's tau_e)
  ten        10 that take every sample of every topic above
The phases are interleaved over ROUNDS rounds, so a change of the machine's load (it is shared)
hits every phase alike; a phase's latency is the median over its rounds of each run's p50. Every
run must lose no sample; each phase's latency must be within 10 % of the baseline's (with a
floor of 10 us: the resolution of a loaded 2-core machine).
A phase that lost samples may be rerun (--retries N): a stall of the shared VM (seen here up to
130 ms) overflows the inputs' 16-sample history in any phase, baseline included, while a fault
of the service repeats. With --latency the 10 % latency criterion is asserted too. ctest does
not (house rule: no timed tests; this machine is shared): it runs at 100 Hz and asserts only
that no sample is lost and that the taking subscribers receive. The figures in docs/faults.md
come from a run by hand at 1 kHz with --latency (the command is there).
Usage: subscriber_faults_test.py BENCH WBE SUBSCRIBER DOMAIN [--rounds N] [--seconds S]
       [--rate HZ] [--latency] [--phases baseline,never,...]
"""
import argparse
import json
import signal
import statistics
import subprocess
import sys
import time

PHASES = {
    "baseline": [],
    "never": [["--take", "never"]],
    "never_all": [["--take", "never", "--keep-all"]],
    "ten_viewers": [["--take", "always", "--one-topic"]] * 10,
    "ten": [["--take", "always"]] * 10,
}


def start_subscribers(exe, domain, specs):
    procs = []
    for spec in specs:
        # Niced: on this 2-core machine ten busy clients would otherwise take the CPU from the
        # service, which measures the machine, not the service's DDS fan-out.
        p = subprocess.Popen(["nice", "-n", "19", exe, "--domain", domain] + spec,
                             stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
        procs.append(p)
    for p in procs:
        line = p.stdout.readline().strip()
        if line != "ready":
            raise RuntimeError(f"subscriber did not start: {line} {p.stderr.read()}")
    return procs


def stop(procs):
    taken = []
    for p in procs:
        p.send_signal(signal.SIGINT)
    for p in procs:
        out, err = p.communicate(timeout=20)
        if p.returncode != 0:
            raise RuntimeError(f"subscriber exited {p.returncode}: {err}")
        taken.append(int(out.split()[-1]))
    return taken


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bench")
    ap.add_argument("wbe")
    ap.add_argument("subscriber")
    ap.add_argument("domain")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--seconds", default="3")
    ap.add_argument("--rate", default="1000")
    ap.add_argument("--latency", action="store_true")
    ap.add_argument("--retries", type=int, default=0,
                    help="rerun a phase that lost samples up to N times (a stall of the shared "
                         "machine loses samples in any phase; a fault of the service repeats)")
    ap.add_argument("--phases", default=",".join(PHASES), help="comma-separated, from " +
                    ", ".join(PHASES))
    a = ap.parse_args()
    bench, wbe, subscriber, domain = a.bench, a.wbe, a.subscriber, a.domain
    rounds, seconds = a.rounds, a.seconds
    phases = {n: PHASES[n] for n in a.phases.split(",")}
    phases.setdefault("baseline", [])
    p50 = {name: [] for name in phases}
    p99 = {name: [] for name in phases}
    failures = []
    for r in range(rounds):
        for name, specs in phases.items():
            for attempt in range(a.retries + 1):
                subs = start_subscribers(subscriber, domain, specs)
                try:
                    run = subprocess.run([bench, "--wbe", wbe, "--domain", domain, "--seconds",
                                          seconds, "--warmup", "1.5", "--rate", a.rate],
                                         capture_output=True, text=True, timeout=120)
                finally:
                    taken = stop(subs)
                if not run.stdout.strip():
                    raise RuntimeError(f"{name}: the benchmark printed nothing: {run.stderr}")
                result = json.loads(run.stdout.strip().splitlines()[-1])
                # The benchmark reports each output path (setpoints, estimate, tau_e of the
                # left arm and of every limb, setpoints_done): a sample lost on any of them
                # counts; the latency is sample -> left-arm tau_e.
                result["lost"] = max(v["lost"] for v in result.values()
                                     if isinstance(v, dict) and "lost" in v)
                result["latency_us"] = result["tau_e_left_arm"]
                print(f"round {r} {name} (attempt {attempt}): {json.dumps(result)}; "
                      f"subscribers took {taken}", flush=True)
                if result["lost"] == 0:
                    break
            if result["lost"] != 0 or result["serve_exit"] != 0:
                failures.append(f"round {r} {name}: {result['lost']} samples lost, serve exit "
                                f"{result['serve_exit']}")
            if name.startswith("ten") and min(taken) < result["samples"]:
                failures.append(f"round {r} {name}: a taking subscriber took only {min(taken)} "
                                f"samples (fewer than the {result['samples']} tau_e of one "
                                f"limb alone)")
            p50[name].append(result["latency_us"]["p50"])
            p99[name].append(result["latency_us"]["p99"])
            time.sleep(0.5)
    base = statistics.median(p50["baseline"])
    print(f"median p50 over {rounds} rounds [us]: " +
          ", ".join(f"{n} {statistics.median(v):.1f} (p99 {statistics.median(p99[n]):.1f})"
                    for n, v in p50.items()))
    for name, values in p50.items():
        m = statistics.median(values)
        if a.latency and m > base + max(0.10 * base, 10.0):
            failures.append(f"{name}: median p50 {m:.1f} us vs baseline {base:.1f} us "
                            f"(> 10 %)")
    if failures:
        sys.exit("FAIL:\n  " + "\n  ".join(failures))
    print("PASS")


if __name__ == "__main__":
    main()
