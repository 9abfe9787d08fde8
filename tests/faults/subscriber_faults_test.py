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
  ten        10 that take every sample
The phases are interleaved over ROUNDS rounds, so a change of the machine's load (it is shared)
hits every phase alike; a phase's latency is the median over its rounds of each run's p50. Every
run must lose no sample; each phase's latency must be within 10 % of the baseline's (with a
floor of 10 us: the resolution of a loaded 2-core machine).
Usage: subscriber_faults_test.py BENCH WBE SUBSCRIBER DOMAIN [ROUNDS] [SECONDS]
"""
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
    bench, wbe, subscriber, domain = sys.argv[1:5]
    rounds = int(sys.argv[5]) if len(sys.argv) > 5 else 2
    seconds = sys.argv[6] if len(sys.argv) > 6 else "3"
    p50 = {name: [] for name in PHASES}
    p99 = {name: [] for name in PHASES}
    failures = []
    for r in range(rounds):
        for name, specs in PHASES.items():
            subs = start_subscribers(subscriber, domain, specs)
            try:
                run = subprocess.run([bench, "--wbe", wbe, "--domain", domain, "--seconds",
                                      seconds, "--warmup", "1.5"], capture_output=True,
                                     text=True, timeout=120)
            finally:
                taken = stop(subs)
            if not run.stdout.strip():
                raise RuntimeError(f"{name}: the benchmark printed nothing: {run.stderr}")
            result = json.loads(run.stdout.strip().splitlines()[-1])
            print(f"round {r} {name}: {json.dumps(result)}; subscribers took {taken}",
                  flush=True)
            if result["lost"] != 0 or result["serve_exit"] != 0:
                failures.append(f"round {r} {name}: {result['lost']} samples lost, serve exit "
                                f"{result['serve_exit']}")
            if name == "ten" and min(taken) < 0.9 * result["samples"]:
                failures.append(f"round {r} ten: a taking subscriber took only {min(taken)} "
                                f"samples of {result['samples']} x topics")
            p50[name].append(result["latency_us"]["p50"])
            p99[name].append(result["latency_us"]["p99"])
            time.sleep(0.5)
    base = statistics.median(p50["baseline"])
    print(f"median p50 over {rounds} rounds [us]: " +
          ", ".join(f"{n} {statistics.median(v):.1f} (p99 {statistics.median(p99[n]):.1f})"
                    for n, v in p50.items()))
    for name, values in p50.items():
        m = statistics.median(values)
        if m > base + max(0.10 * base, 10.0):
            failures.append(f"{name}: median p50 {m:.1f} us vs baseline {base:.1f} us "
                            f"(> 10 %)")
    if failures:
        sys.exit("FAIL:\n  " + "\n  ".join(failures))
    print("PASS")


if __name__ == "__main__":
    main()
