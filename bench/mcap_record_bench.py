#!/usr/bin/env python3
"""Recording every wbe topic at 1 kHz: `wbe sim --dds` in real time feeding `wbe serve`, and
`wbe record` on the same loopback domain. Prints messages, lost, CPU of `wbe record` (user +
system over wall time) and file size per minute (docs/benchmarks.md, "MCAP").

    CYCLONEDDS_URI=file://$PWD/config/cyclonedds-loopback.xml \\
      python3 bench/mcap_record_bench.py build/release/service/wbe SECONDS DOMAIN OUT.mcap
"""
import os
import signal
import subprocess
import sys
import time

WBE, SECONDS, DOMAIN, OUT = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4]
SOURCE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TICK = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid):
    fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK


serve = subprocess.Popen([WBE, "serve", "--domain", DOMAIN], stderr=subprocess.DEVNULL)
record = subprocess.Popen([WBE, "record", "--out", OUT, "--domain", DOMAIN],
                          stderr=subprocess.PIPE, text=True)
time.sleep(3.0)
cpu0, t0 = cpu_seconds(record.pid), time.time()
sim = subprocess.run([WBE, "sim", "--dds", "--realtime", "--domain", DOMAIN, "--scenario",
                      os.path.join(SOURCE, "config/scenarios/demo.yaml"), "--duration",
                      str(SECONDS)], capture_output=True, text=True)
time.sleep(1.0)
cpu1, t1 = cpu_seconds(record.pid), time.time()
record.send_signal(signal.SIGINT)
_, err = record.communicate(timeout=60)
serve.send_signal(signal.SIGINT)
serve.wait(timeout=60)
size = os.path.getsize(OUT)
print(err.strip())
print(f"sim exit {sim.returncode}; recorded {SECONDS} s of simulated time in {t1 - t0:.1f} s")
print(f"wbe record CPU: {100 * (cpu1 - cpu0) / (t1 - t0):.2f} % of a core")
print(f"file: {size} bytes, {size / (t1 - t0) * 60 / 1e6:.2f} MB per minute")
