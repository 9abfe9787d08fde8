#!/usr/bin/env python3
"""Figures of `wbe experiment NAME --out DIR` from the CSV files it wrote (docs/experiments.md).

Usage: plot_experiment.py NAME DIR    (NAME: identify_elbow, lowpass_regulator, torque_tracking,
stiffness). Needs matplotlib (Debian: python3-matplotlib); uses only the csv module otherwise.
"""

import csv
import json
import os
import sys
import textwrap

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.exit("plot_experiment.py: matplotlib is missing (Debian: apt-get install python3-matplotlib)")

JOINTS = ["r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw", "r_elbow"]


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"plot_experiment.py: {path}: no rows")
    return rows


def col(rows, key):
    return [float(r[key]) for r in rows]


def fitted(text, width_in, fontsize):
    """`text` wrapped to lines that fit `width_in` inches at `fontsize` points (a character is
    at most about 0.6 em wide)."""
    return textwrap.fill(text, max(20, int(width_in * 72.0 / (0.6 * fontsize))))


def set_title(ax, text, fontsize=12.0):
    """An axes title that fits the axes (wrapped; tight_layout then makes room)."""
    width = ax.get_position().width * ax.figure.get_figwidth()
    ax.set_title(fitted(text, width, fontsize), fontsize=fontsize)


def set_suptitle(fig, text, fontsize=12.0):
    """A figure title that fits the figure."""
    fig.suptitle(fitted(text, 0.95 * fig.get_figwidth(), fontsize), fontsize=fontsize)


def bode(ax_mag, ax_phase, f, series, title):
    for label, mag, phase, style in series:
        ax_mag.semilogx(f, mag, style, label=label)
        ax_phase.semilogx(f, phase, style, label=label)
    ax_mag.set_ylabel("gain [dB] (N m / V)")
    ax_phase.set_ylabel("phase [deg]")
    ax_phase.set_xlabel("frequency [Hz]")
    set_title(ax_mag, title)
    for ax in (ax_mag, ax_phase):
        ax.grid(True, which="both", alpha=0.3)
        ax.set_xlim(1.0, 13.0)
    ax_mag.legend(fontsize=8)


def identify_elbow(out):
    rows = read(os.path.join(out, "identify_elbow_bode.csv"))
    f = col(rows, "frequency_hz")
    seeds = [k[: -len("_gain_db")] for k in rows[0] if k.endswith("_gain_db")]
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    bode(a1, a2, f, [(s, col(rows, s + "_gain_db"), col(rows, s + "_phase_deg"), "-") for s in seeds],
         "P(s): elbow motor voltage u -> elbow torque tau (eq.\u00a012), one line per noise seed")
    summary = json.load(open(os.path.join(out, "summary.json")))
    a1.axvline(summary["resonance_hz"], color="k", ls=":", lw=1)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "identify_elbow_bode.png"), dpi=120)
    ts = read(os.path.join(out, "identify_elbow_timeseries.csv"))
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(8, 5))
    t = col(ts, "t_s")
    a1.plot(t, col(ts, "voltage_v"), lw=0.5)
    a1.set_ylabel("u [V]")
    a2.plot(t, col(ts, "tau_eq12_nm"), lw=0.5, label="tau by eq. (12) from r_arm_ft")
    a2.plot(t, col(ts, "tau_joint_truth_nm"), lw=0.5, label="elbow joint torque (plant truth)")
    a2.set_ylabel("tau [N m]")
    a2.set_xlabel("time [s]")
    a2.legend(fontsize=8)
    set_title(a1, "Identification input and output (seed 1)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "identify_elbow_timeseries.png"), dpi=120)


def lowpass_regulator(out):
    rows = read(os.path.join(out, "lowpass_regulator_bode.csv"))
    f = col(rows, "frequency_hz")
    series = [("P", col(rows, "P_gain_db"), col(rows, "P_phase_deg"), "k-")]
    for key in rows[0]:
        if key.startswith("CP_w") and key.endswith("_gain_db"):
            name = key[: -len("_gain_db")]
            w = name[len("CP_w"):]
            series.append((f"C_w P, w = {w} Hz", col(rows, key), col(rows, name + "_phase_deg"), "-"))
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    bode(a1, a2, f, series, "C_w(s) P(s) for w = 1, 2, 3 Hz (k_p = 1)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "lowpass_regulator_bode.png"), dpi=120)


def torque_tracking(out):
    rows = read(os.path.join(out, "torque_tracking.csv"))
    t = col(rows, "t_s")
    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(8, 9))
    for ax, j in zip(axes, JOINTS):
        ax.plot(t, col(rows, j + "_tau_desired_nm"), "g-", lw=1, label="desired tau_d = k_d (q - q_d)")
        ax.plot(t, col(rows, j + "_tau_ext_nm"), "r-", lw=1, label="measured tau_ext (estimator)")
        ax.plot(t, col(rows, j + "_tau_ext_truth_nm"), "k:", lw=0.8, label="tau_ext (plant truth)")
        ax.set_ylabel(f"{j}\n[N m]", fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    set_title(axes[0], "Torque tracking under impedance (k_d = 0.6 N m/rad), right arm")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "torque_tracking.png"), dpi=120)


def stiffness(out):
    pts = read(os.path.join(out, "stiffness_points.csv"))
    fits = read(os.path.join(out, "stiffness_fit.csv"))
    kds = sorted({float(r["kd_nm_per_rad"]) for r in fits})
    # Fig. 9: per joint, torque vs displacement at the largest k_d, fit and 95 % CI.
    kd9 = max(kds)
    fig, axes = plt.subplots(2, 2, figsize=(9, 7))
    for ax, j in zip(axes.flat, JOINTS):
        p = [r for r in pts if r["joint"] == j and float(r["kd_nm_per_rad"]) == kd9]
        x = [float(r["displacement_rad"]) for r in p]
        y = [float(r["tau_ext_nm"]) for r in p]
        fit = next(r for r in fits if r["joint"] == j and float(r["kd_nm_per_rad"]) == kd9)
        k, lo, hi, c = (float(fit[n]) for n in ("k_measured", "ci_low", "ci_high", "intercept_nm"))
        xs = [min(x + [0.0]) * 1.1, max(x + [0.0]) * 1.1]
        ax.plot(x, y, "go", ms=4, label="data (plateau means)")
        ax.plot(xs, [k * v + c for v in xs], "r-", label=f"fit k = {k:.4f}")
        ax.plot(xs, [lo * v + c for v in xs], "r--", lw=0.8, label="95 % CI")
        ax.plot(xs, [hi * v + c for v in xs], "r--", lw=0.8)
        ax.plot(xs, [kd9 * v for v in xs], "k-", lw=0.8, label=f"desired k_d = {kd9}")
        set_title(ax, j, fontsize=9)
        ax.set_xlabel("q - q_d [rad]")
        ax.set_ylabel("tau_ext [N m]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    set_suptitle(fig, "Stiffness at q_d = [-30, 37, 6, 73] deg")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "stiffness_fit.png"), dpi=120)
    # Fig. 10: measured against desired for every k_d.
    fig, axes = plt.subplots(2, 2, figsize=(9, 7))
    for ax, j in zip(axes.flat, JOINTS):
        for kd, color in zip(kds, ["k", "r", "g", "b", "m"]):
            fit = next(r for r in fits if r["joint"] == j and float(r["kd_nm_per_rad"]) == kd)
            k = float(fit["k_measured"])
            xs = [-0.3, 0.3]
            ax.plot(xs, [kd * v for v in xs], color + "-", lw=1, label=f"desired {kd}")
            ax.plot(xs, [k * v for v in xs], color + "--", lw=1, label=f"measured {k:.4f}")
        set_title(ax, j, fontsize=9)
        ax.set_xlabel("q - q_d [rad]")
        ax.set_ylabel("tau [N m]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=6)
    set_suptitle(fig, "Desired (solid) and measured (dashed) stiffness")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "stiffness_lines.png"), dpi=120)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    name, out = sys.argv[1], sys.argv[2]
    plots = {"identify_elbow": identify_elbow, "lowpass_regulator": lowpass_regulator,
             "torque_tracking": torque_tracking, "stiffness": stiffness}
    if name not in plots:
        sys.exit(f"plot_experiment.py: unknown experiment '{name}' (experiments: {', '.join(plots)})")
    plots[name](out)


if __name__ == "__main__":
    main()
