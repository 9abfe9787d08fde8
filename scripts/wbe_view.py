#!/usr/bin/env python3
"""A live terminal view of a running `wbe serve`: per-limb external joint torques (tau_e), the
contact wrenches, the located contacts (with estimator.localisation on: the link touched, the
point in its frame and the force) and the service's status, refreshed about 10 times a second.
Ctrl-C quits.

    CYCLONEDDS_URI=file://$PWD/config/cyclonedds-loopback.xml PYTHONPATH=.deps/python \\
        python3 scripts/wbe_view.py [--config config/icub.yaml] [--domain N]

It subscribes like any other DDS client (PyPI cyclonedds, scripts/wbe_dds_types.py), so it also
shows that the topics can be read by code that is not wbe's.
"""

import argparse
import math
import os
import signal
import sys
import time

import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import wbe_dds_types as types  # noqa: E402

BAR = 24  # characters of a full-scale bar


def bar(value, full_scale):
    """A signed bar: '####|' to the left for negative values, '|####' to the right."""
    n = min(BAR // 2, int(round(abs(value) / full_scale * (BAR // 2))))
    left = " " * (BAR // 2 - (n if value < 0 else 0)) + ("#" * n if value < 0 else "")
    right = ("#" * n if value > 0 else "") + " " * (BAR // 2 - (n if value > 0 else 0))
    return left + "|" + right


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    here = os.path.dirname(os.path.abspath(__file__))
    parser.add_argument("--config", default=os.path.join(here, "..", "config", "icub.yaml"))
    parser.add_argument("--domain", type=int, default=None, help="overrides dds.domain_id")
    parser.add_argument("--rate", type=float, default=10.0, help="refreshes per second")
    parser.add_argument("--seconds", type=float, default=0.0, help="stop after this long (0: never)")
    args = parser.parse_args()
    with open(args.config, encoding="utf-8") as f:
        config = yaml.safe_load(f)
    dds = config.get("dds", {})
    domain = args.domain if args.domain is not None else int(dds.get("domain_id", 0))
    prefix = dds.get("topic_prefix", "rt/wbe/")
    limbs = list(config["limbs"].keys())
    contacts = [c if isinstance(c, str) else c["frame"] for c in config["estimator"]["contacts"]]
    localisation = config["estimator"].get("localisation") or {}
    located = list(localisation.get("sub_models") or []) if localisation.get("enabled") else []

    from cyclonedds.domain import DomainParticipant
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic
    participant = DomainParticipant(domain)
    qos = types.reliable_qos(1)
    readers = {}
    for limb in limbs:
        topic = Topic(participant, f"{prefix}{limb}/external_torques", types.JointState)
        readers[("tau_e", limb)] = DataReader(participant, topic, qos=qos)
    for frame in contacts:
        topic = Topic(participant, f"{prefix}contacts/{frame}", types.WrenchStamped)
        readers[("contact", frame)] = DataReader(participant, topic, qos=qos)
    for sub_model in located:
        topic = Topic(participant, f"{prefix}located/{sub_model}", types.WrenchStamped)
        readers[("located", sub_model)] = DataReader(participant, topic, qos=qos)
        topic = Topic(participant, f"{prefix}located/{sub_model}/point", types.PointStamped)
        readers[("point", sub_model)] = DataReader(participant, topic, qos=qos)
    readers[("status", "")] = DataReader(
        participant, Topic(participant, f"{prefix}status", types.EstimatorStatus), qos=qos)

    stop = []
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    latest = {}
    start = time.monotonic()
    tty = sys.stdout.isatty()
    while not stop:
        if args.seconds and time.monotonic() - start > args.seconds:
            break
        for key, reader in readers.items():
            samples = reader.take(N=64)
            if samples:
                latest[key] = samples[-1]
        out = [f"wbe live view  domain {domain}  prefix {prefix}  (Ctrl-C quits)", ""]
        status = latest.get(("status", ""))
        if status is None:
            out.append("waiting for wbe serve's status ...")
        else:
            t = types.stamp_seconds(status.header)
            dropped = sum(getattr(status, "dropped_" + k) for k in
                          ("wrong_names", "wrong_count", "non_finite", "wrong_length",
                           "time_backwards", "unknown_frame"))
            out.append(f"t = {t:9.3f} s   estimates {status.estimates:>9}   "
                       f"{'VALID' if status.estimates_valid else 'INVALID'}"
                       f"{'  inputs STALE' if status.inputs_stale else ''}   dropped {dropped}   "
                       f"cycle {status.cycle_time_mean * 1e6:6.1f} us mean, "
                       f"{status.cycle_time_max * 1e6:6.1f} max")
        out += ["", "external joint torques tau_e [N m]   (bar: +-1 N m full scale)"]
        for limb in limbs:
            s = latest.get(("tau_e", limb))
            out.append(f"  {limb}")
            if s is None:
                out.append("    (nothing yet)")
                continue
            for name, value in zip(s.name, s.effort):
                out.append(f"    {name:<18} {value:+8.3f}  {bar(value, 1.0)}")
        out += ["", "contact wrenches, in each contact's frame [N, N m]   (bar: |f|, 10 N full scale)"]
        for frame in contacts:
            s = latest.get(("contact", frame))
            if s is None:
                out.append(f"  {frame:<10} (nothing yet)")
                continue
            f, m = s.wrench.force, s.wrench.torque
            norm = math.sqrt(f.x ** 2 + f.y ** 2 + f.z ** 2)
            out.append(f"  {frame:<10} f = [{f.x:+7.2f} {f.y:+7.2f} {f.z:+7.2f}]  "
                       f"m = [{m.x:+6.2f} {m.y:+6.2f} {m.z:+6.2f}]  "
                       f"{'#' * min(BAR, int(round(norm / 10.0 * BAR)))}")
        if located:
            out += ["", "located contacts (estimator.localisation): the link touched, the point "
                    "in its frame [mm], the force [N]"]
        for sub_model in located:
            w, p = latest.get(("located", sub_model)), latest.get(("point", sub_model))
            if w is None or p is None:
                out.append(f"  {sub_model:<12} (nothing yet)")
            elif not p.header.frame_id:
                out.append(f"  {sub_model:<12} nothing located")
            else:
                f, q = w.wrench.force, p.point
                norm = math.sqrt(f.x ** 2 + f.y ** 2 + f.z ** 2)
                out.append(f"  {sub_model:<12} on {p.header.frame_id:<12} at "
                           f"[{1e3 * q.x:+7.1f} {1e3 * q.y:+7.1f} {1e3 * q.z:+7.1f}]  "
                           f"f = [{f.x:+7.2f} {f.y:+7.2f} {f.z:+7.2f}]  |f| {norm:6.2f}")
        text = "\n".join(out)
        if tty:
            sys.stdout.write("\x1b[H\x1b[2J" + text + "\n")
        else:
            sys.stdout.write(text + "\n\n")
        sys.stdout.flush()
        time.sleep(1.0 / args.rate)
    return 0


if __name__ == "__main__":
    sys.exit(main())
