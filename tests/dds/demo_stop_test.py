#!/usr/bin/env python3
"""scripts/run.sh stops cleanly (issue 17): the demo's three processes (wbe serve, the restart
loop of `wbe sim --dds --realtime` on a 2 s scenario, scripts/wbe_view.py) started by run.sh
itself on their own DDS domain, then either

  sigint      SIGINT to run.sh's process group (what Ctrl-C sends), or
  view_exits  the view ending first (SIGTERM to the view alone),

and every process of run.sh's session must be gone within 2 s, each wbe having stopped on SIGINT
(its summary in the logs), nothing killed.

    demo_stop_test.py RUN_SH WBE DOMAIN sigint|view_exits
"""

import os
import signal
import subprocess
import sys
import tempfile
import time

PATIENCE = 180.0  # [s] for startup (model loading under ASan)
STOP_WITHIN = 2.0  # [s]


def fail(message, logs=None):
    print(f"FAIL: {message}", file=sys.stderr)
    if logs:
        for name in sorted(os.listdir(logs)):
            with open(os.path.join(logs, name), encoding="utf-8", errors="replace") as f:
                print(f"--- {name} (last 3000 characters)\n{f.read()[-3000:]}", file=sys.stderr)
    sys.exit(1)


def session_processes(sid):
    """Live (not zombie) processes of session `sid`: [(pid, command)]."""
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat", encoding="utf-8") as f:
                stat = f.read()
            with open(f"/proc/{entry}/cmdline", "rb") as f:
                command = f.read().replace(b"\0", b" ").decode(errors="replace").strip()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2:].split()  # state ppid pgrp session ...
        if fields[0] != "Z" and int(fields[3]) == sid:
            found.append((int(entry), command))
    return found


def read(path):
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            return f.read()
    except OSError:
        return ""


def wait_for(predicate, seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.05)
    return False


def main():
    run_sh, wbe, domain, mode = sys.argv[1:5]
    work = tempfile.mkdtemp(prefix=f"wbe_demo_stop_{mode}_")
    logs = os.path.join(work, "logs")
    args = ["bash", run_sh, "--wbe", wbe, "--domain", domain, "--duration", "2", "--logs", logs]
    out = open(os.path.join(work, "run.stdout"), "w", encoding="utf-8")
    err_path = os.path.join(work, "run.stderr")
    err = open(err_path, "w", encoding="utf-8")
    run = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=out, stderr=err,
                           start_new_session=True)
    sid = run.pid
    serve_log = os.path.join(logs, "serve.log")
    sim_log = os.path.join(logs, "sim.log")
    try:
        # Running: the service up, and the second sim run (the loop restarted it) publishing
        # since 0.3 s of its 2 s: mid-run, not between two runs.
        started = wait_for(lambda: "wbe serve:" in read(serve_log) and
                           read(sim_log).count(" on domain ") >= 2, PATIENCE)
        if not started:
            fail("the demo did not start (serve and two sim runs)", logs)
        time.sleep(0.3)
        running = session_processes(sid)
        print("running:\n  " + "\n  ".join(c for _, c in running))
        if mode == "sigint":
            os.killpg(sid, signal.SIGINT)
        else:
            views = [pid for pid, c in running if "wbe_view.py" in c]
            if len(views) != 1:
                fail(f"expected one wbe_view.py among {running}", logs)
            os.kill(views[0], signal.SIGTERM)
        start = time.monotonic()
        gone = wait_for(lambda: run.poll() is not None and not session_processes(sid),
                        STOP_WITHIN)
        elapsed = time.monotonic() - start
        if not gone:
            left = session_processes(sid)
            fail(f"{len(left)} processes still running {STOP_WITHIN} s after "
                 f"{'SIGINT' if mode == 'sigint' else 'the view ended'}: {left}", logs)
        print(f"every process gone {elapsed:.2f} s after "
              f"{'SIGINT' if mode == 'sigint' else 'the view ended'}")
    finally:
        for pid, _ in session_processes(sid):
            os.kill(pid, signal.SIGKILL)
        if run.poll() is None:
            run.kill()
            run.wait()
        out.close()
        err.close()

    if run.returncode != 0:
        fail(f"run.sh exited with {run.returncode}: {read(err_path)}", logs)
    if "did not stop" in read(err_path):
        fail(f"run.sh had to SIGKILL: {read(err_path)}", logs)
    if "wbe serve: stopped: SIGINT" not in read(serve_log):
        fail("wbe serve printed no 'stopped: SIGINT' summary", logs)
    sim = read(sim_log)
    if "wbe sim --dds: demo: stopped by SIGINT after " not in sim:
        fail("the last wbe sim --dds printed no 'stopped by SIGINT' summary", logs)
    print(f"OK: {sim.count(' on domain ')} sim runs; logs in {logs}")


if __name__ == "__main__":
    main()
