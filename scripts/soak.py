#!/usr/bin/env python3
"""The soak run behind scripts/soak.sh (see its header; docs/faults.md).

Usage: soak.py WBE SECONDS DOMAIN OUT_DIR [REPORT_LOSS]
"""
import json
import os
import re
import signal
import subprocess
import sys
import threading
import time

RSS_LIMIT_KB = 1024  # the 1 MB
SAMPLE_EVERY = 5.0   # [s]


def rss_kb(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return -1


def main():
    wbe, seconds, domain, out = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4]
    report_loss = len(sys.argv) > 5 and sys.argv[5] == "1"
    warmup = min(60.0, seconds / 10.0)
    scenario = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "config",
                            "scenarios", "demo.yaml")
    serve_log = open(os.path.join(out, "serve.log"), "w+")
    sim_log = open(os.path.join(out, "sim.log"), "w+")
    nice = ["nice", "-n", "5"]
    serve = subprocess.Popen(nice + [wbe, "serve", "--domain", domain], stderr=serve_log)
    time.sleep(1.0)
    # --rt: the plant paced at SCHED_FIFO where allowed (said once in its log when not), as a
    # robot's bridge runs: at normal priority its stalls on a busy machine come back as bursts
    # that overflow the inputs' history, which measures the plant, not the service.
    sim = subprocess.Popen(nice + [wbe, "sim", "--dds", "--realtime", "--rt", "--domain", domain,
                                   "--scenario", scenario, "--duration", str(seconds)],
                           stdout=subprocess.DEVNULL, stderr=sim_log)
    # Every status of the service (10 Hz), to count the samples lost once it has started: the
    # latest joint state's stamp against the estimates.
    statuses = []
    watcher = subprocess.Popen([wbe, "echo", "status", "--domain", domain],
                               stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)

    def watch():
        for line in watcher.stdout:
            try:
                statuses.append(json.loads(line)["data"])
            except (ValueError, KeyError):
                pass

    threading.Thread(target=watch, daemon=True).start()
    start = time.monotonic()
    samples = []  # (t [s], rss [kB])
    with open(os.path.join(out, "rss.csv"), "w") as csv:
        csv.write("t_s,serve_rss_kb\n")
        while sim.poll() is None:
            if serve.poll() is not None:
                break
            t = time.monotonic() - start
            kb = rss_kb(serve.pid)
            samples.append((t, kb))
            csv.write(f"{t:.1f},{kb}\n")
            csv.flush()
            time.sleep(SAMPLE_EVERY)
    sim.wait()
    time.sleep(0.5)
    final_rss = rss_kb(serve.pid) if serve.poll() is None else -1
    status = {}
    run = subprocess.run([wbe, "echo", "status", "--domain", domain, "--count", "1",
                          "--timeout", "10"], capture_output=True, text=True, timeout=60)
    if run.returncode == 0 and run.stdout.strip():
        status = json.loads(run.stdout.splitlines()[0])["data"]
    watcher.send_signal(signal.SIGINT)
    watcher.wait(10)
    if serve.poll() is None:
        serve.send_signal(signal.SIGINT)
    serve.wait(30)
    # From the first status with an estimate to the last: samples the plant published (by
    # stamp, 1 ms apart) that the service did not estimate.
    running = [st for st in statuses if st["estimates"] > 0]
    lost_running = None
    if len(running) >= 2:
        t0 = running[0]["header"]["stamp"]
        t1 = running[-1]["header"]["stamp"]
        span = (t1["sec"] - t0["sec"]) + 1e-9 * (t1["nanosec"] - t0["nanosec"])
        lost_running = round(span / 0.001) - (running[-1]["estimates"] - running[0]["estimates"])
    serve_log.seek(0)
    sim_log.seek(0)
    serve_text, sim_text = serve_log.read(), sim_log.read()
    steps = re.search(r"(\d+) steps \(", sim_text)
    steps = int(steps.group(1)) if steps else -1
    pacing = re.search(r"pacing: (\d+) of \d+ samples published more than one period "
                       r"\([0-9.]+ ms\) late, the worst ([0-9.]+) ms late; (\d+) stalls of "
                       r"more than \d+ periods, the clock paused ([0-9.]+) ms", sim_text)
    realtime = re.search(r"real time: (.*)", sim_text)
    after_warmup = [kb for t, kb in samples if t >= warmup]
    base = after_warmup[0] if after_warmup else -1
    dropped = sum(v for k, v in status.items() if k.startswith("dropped_"))
    result = {
        "seconds": seconds,
        "plant_steps": steps,
        "estimates": status.get("estimates", -1),
        "lost_before_first_estimate": (steps - status.get("estimates", 0)
                                       - (lost_running or 0)) if steps > 0 else None,
        "lost_after_first_estimate": lost_running,
        "statuses_seen": len(statuses),
        "dropped": dropped,
        "estimator_errors": status.get("estimator_errors", -1),
        "stale_events": status.get("stale_events", -1),
        "rss_kb_after_warmup": base,
        "rss_kb_end": final_rss,
        "rss_growth_kb": final_rss - base if base > 0 and final_rss > 0 else None,
        "rss_kb_max": max((kb for _, kb in samples), default=-1),
        "serve_exit": serve.returncode,
        "sim_exit": sim.returncode,
        "plant_realtime": realtime.group(1) if realtime else None,
        "plant_late_samples": int(pacing.group(1)) if pacing else None,
        "plant_worst_late_ms": float(pacing.group(2)) if pacing else None,
        "plant_stalls": int(pacing.group(3)) if pacing else None,
        "plant_paused_ms": float(pacing.group(4)) if pacing else None,
        "load_average": open("/proc/loadavg").read().split()[:3],
    }
    failures = []
    if sim.returncode != 0 or serve.returncode != 0:
        failures.append(f"exit codes: sim {sim.returncode}, serve {serve.returncode}")
    if not status:
        failures.append(f"no status from wbe serve: {run.stderr.strip()}")
    # Under AddressSanitizer the freed memory sits in its quarantine (up to 256 MB by design),
    # so RSS says nothing about a leak there (LeakSanitizer checks that at exit): reported only.
    sanitized = os.environ.get("WBE_SANITIZED") == "1"
    result["rss_checked"] = not sanitized
    if not sanitized and (result["rss_growth_kb"] is None
                          or result["rss_growth_kb"] > RSS_LIMIT_KB):
        failures.append(f"RSS grew by {result['rss_growth_kb']} kB (limit {RSS_LIMIT_KB})")
    if lost_running is None or (lost_running != 0 and not report_loss):
        failures.append(f"{lost_running} samples lost after the first estimate "
                        f"({result['estimates']} estimates for {steps} plant steps)")
    if dropped != 0:
        failures.append(f"{dropped} samples dropped")
    if result["estimator_errors"] != 0:
        failures.append(f"{result['estimator_errors']} estimator errors")
    result["failures"] = failures
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(result, f, indent=2)
    print(json.dumps(result))
    if failures:
        print("serve log tail:\n" + serve_text[-2000:], file=sys.stderr)
        print("sim log tail:\n" + sim_text[-2000:], file=sys.stderr)
        sys.exit("FAIL: " + "; ".join(failures))
    print("PASS")


if __name__ == "__main__":
    main()
