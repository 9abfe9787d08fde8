#!/usr/bin/env python3
"""DDS Security end to end (docs/security.md; issue 15 item 1).

scripts/make_pki.sh writes a demo PKI; `wbe serve --security serve` runs fed by
`wbe sim --dds --realtime --security sim`. Then, on the same domain:
  * an intruder without an identity sends set_mode: no reply reaches it, it matches no reader
    of the command topic and receives no estimate and no status;
  * the viewer identity may not create a command writer nor a reply reader (so it cannot send
    set_mode nor see a reply), but reads tau_e;
  * the mode stays 'off' (read with `wbe echo status --security viewer`);
  * the operator identity sends set_mode torque: it gets the reply, and the mode is 'torque';
  * `wbe echo <limb>/external_torques --security viewer` prints finite tau_e.
Usage: security_test.py WBE CLIENT SOURCE_DIR DOMAIN
"""
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time

LIMB = "left_arm"
PATIENCE = 60.0  # [s] upper bound for any wait; reached only when something is broken


def fail(message, *procs):
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
            try:
                p.wait(5)
            except subprocess.TimeoutExpired:
                p.kill()
    sys.exit(f"FAIL: {message}")


def client(exe, domain, security=None, mode="torque", seconds=3.0):
    args = [exe, "--domain", domain, "--limb", LIMB, "--mode", mode, "--seconds", str(seconds)]
    if security:
        args += ["--security", security]
    run = subprocess.run(args, capture_output=True, text=True, timeout=PATIENCE)
    if run.returncode != 0:
        raise RuntimeError(f"client {security}: exit {run.returncode}: {run.stderr}")
    return json.loads(run.stdout.splitlines()[-1])


def echo(wbe, domain, topic, security, count):
    run = subprocess.run([wbe, "echo", topic, "--domain", domain, "--count", str(count),
                          "--timeout", "20", "--security", security],
                         capture_output=True, text=True, timeout=PATIENCE)
    if run.returncode != 0:
        raise RuntimeError(f"wbe echo {topic} --security {security}: exit {run.returncode}: "
                           f"{run.stderr}")
    return [json.loads(line)["data"] for line in run.stdout.splitlines()]


def mode_of(wbe, domain, pki):
    # The status is transient-local: the first sample may be an old one; take the third.
    status = echo(wbe, domain, "status", os.path.join(pki, "viewer"), 3)[-1]
    for limb in status["limbs"]:
        if limb["name"] == LIMB:
            return limb["mode"]
    raise RuntimeError(f"no limb {LIMB} in the status: {status['limbs']}")


def main():
    wbe, client_exe, source, domain = sys.argv[1:5]
    with tempfile.TemporaryDirectory(prefix="wbe_sec_") as tmp:
        pki = os.path.join(tmp, "pki")
        subprocess.run([os.path.join(source, "scripts", "make_pki.sh"), pki], check=True,
                       capture_output=True)
        serve_log = open(os.path.join(tmp, "serve.log"), "w+")
        serve = subprocess.Popen([wbe, "serve", "--domain", domain, "--security",
                                  os.path.join(pki, "serve")], stderr=serve_log)
        sim = subprocess.Popen([wbe, "sim", "--dds", "--realtime", "--domain", domain,
                                "--scenario", os.path.join(source, "config/scenarios/demo.yaml"),
                                "--duration", "600", "--security", os.path.join(pki, "sim")],
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        procs = (serve, sim)
        try:
            # The viewer sees estimates once serve and sim have found each other.
            end = time.monotonic() + PATIENCE
            viewer = None
            while time.monotonic() < end:
                if serve.poll() is not None or sim.poll() is not None:
                    serve_log.seek(0)
                    fail(f"serve/sim exited: serve {serve.poll()}, sim {sim.poll()}: "
                         f"{serve_log.read()}", *procs)
                viewer = client(client_exe, domain, os.path.join(pki, "viewer"), seconds=1.0)
                if viewer.get("estimates", 0) > 0:
                    break
            if not viewer or viewer.get("estimates", 0) == 0:
                fail(f"the viewer received no tau_e within {PATIENCE} s: {viewer}", *procs)

            intruder = client(client_exe, domain, None, seconds=3.0)
            print("intruder:", intruder)
            if intruder["participant_error"] or intruder["command_writer_error"]:
                fail(f"the intruder could not even try: {intruder}", *procs)
            if intruder["commands_sent"] == 0:
                fail(f"the intruder sent nothing: {intruder}", *procs)
            for key in ("replies", "other_replies", "estimates", "statuses",
                        "command_readers_matched"):
                if intruder[key] != 0:
                    fail(f"the intruder got {key} = {intruder[key]}: {intruder}", *procs)

            viewer = client(client_exe, domain, os.path.join(pki, "viewer"), seconds=3.0)
            print("viewer:", viewer)
            if viewer["participant_error"]:
                fail(f"the viewer could not join: {viewer}", *procs)
            if not viewer["command_writer_error"] or not viewer["reply_reader_error"]:
                fail(f"the viewer may create a command writer or a reply reader: {viewer}",
                     *procs)
            if viewer["replies"] or viewer["other_replies"] or viewer["commands_sent"]:
                fail(f"the viewer commanded or saw a reply: {viewer}", *procs)
            if viewer["estimates"] < 100 or viewer["statuses"] < 1:
                fail(f"the viewer reads too little: {viewer}", *procs)

            mode = mode_of(wbe, domain, pki)
            if mode != "off":
                fail(f"after the intruder and the viewer, {LIMB} is in mode '{mode}'", *procs)

            operator = client(client_exe, domain, os.path.join(pki, "operator"), seconds=2.0)
            print("operator:", operator)
            if operator["replies"] < 1 or not operator["reply_success"]:
                fail(f"the operator's set_mode was not answered with success: {operator}",
                     *procs)
            mode = mode_of(wbe, domain, pki)
            if mode != "torque":
                fail(f"after the operator's set_mode torque, {LIMB} is in mode '{mode}'", *procs)

            taus = echo(wbe, domain, f"{LIMB}/external_torques", os.path.join(pki, "viewer"), 5)
            if len(taus) != 5 or not all(
                    s["effort"] and all(math.isfinite(v) for v in s["effort"]) for s in taus):
                fail(f"wbe echo --security viewer printed {taus}", *procs)
            print(f"wbe echo --security viewer: {len(taus)} tau_e samples, "
                  f"first {taus[0]['effort']}")
        finally:
            for p in procs:
                if p.poll() is None:
                    p.send_signal(signal.SIGINT)
            for p in procs:
                try:
                    p.wait(10)
                except subprocess.TimeoutExpired:
                    p.kill()
        serve_log.seek(0)
        log = serve_log.read()
        if serve.returncode != 0 or "(secured)" not in log:
            fail(f"wbe serve exited with {serve.returncode}: {log}")
    print("PASS")


if __name__ == "__main__":
    main()
