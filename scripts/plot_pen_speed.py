#!/usr/bin/env python3
"""The replica's pen speed over time in tempo recordings, one panel per (task, commanded time), one line per
recording (its first trial of that condition), pen-down times shaded: where slow writing sticks and slips,
and where it stops (the judge's stall).

usage: plot_pen_speed.py OUT.png NAME=RECORDING.h5 [NAME=RECORDING.h5 ...] [--conditions A:9 B:10 C:8]
Run with Debian's /usr/bin/python3 (h5py, matplotlib)."""
import argparse
import os
import sys

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from tempo_h5 import demo_names, open_recording  # noqa: E402

TOOL = "plot_pen_speed.py"


def condition(text):
    task, _, time = text.partition(":")
    try:
        return task, float(time)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected TASK:SECONDS, e.g. A:9, got {text!r}")


def first_trial(f, task, time):
    for name in demo_names(f, TOOL):
        g = f["data"][name]
        if g.attrs["task"] == task and float(g.attrs["commanded_time_s"]) == time:
            return g
    return None


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out")
    p.add_argument("recordings", nargs="+", help="NAME=RECORDING.h5")
    p.add_argument("--conditions", nargs="+", type=condition, default=[("A", 9.0), ("B", 10.0), ("C", 8.0)])
    p.add_argument("--contact-force", type=float, default=0.05, help="pen-down threshold, N")
    p.add_argument("--window-s", type=float, default=0.02, help="central-difference span of the speed")
    a = p.parse_args()
    named = []
    for item in a.recordings:
        name, sep, path = item.partition("=")
        if not sep or not name or not path:
            sys.exit(f"{TOOL}: {item}: expected NAME=RECORDING.h5")
        named.append((name, path))
    fig, axes = plt.subplots(len(a.conditions), 1, figsize=(10, 2.7 * len(a.conditions)), squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for (name, path), colour in zip(named, colours * 10):
        with open_recording(path, TOOL) as f:
            for ax, (task, time) in zip(axes[:, 0], a.conditions):
                g = first_trial(f, task, time)
                if g is None:
                    sys.exit(f"{TOOL}: {os.path.basename(path)}: no demonstration of {task} at {time:g} s")
                t = g["t_s"][:]
                tip = g["replica/pen_tip_m"][:]
                force = g["replica/contact_force_N"][:].reshape(len(t), -1)[:, -1]
                n = max(1, int(round(0.5 * a.window_s / np.median(np.diff(t)))))
                speed = np.zeros(len(t))
                speed[n:-n] = 1e3 * np.linalg.norm(tip[2 * n:] - tip[:-2 * n], axis=1) / (t[2 * n:] - t[:-2 * n])
                ax.plot(t, speed, color=colour, lw=0.7, label=name)
                down = force > a.contact_force
                ax.fill_between(t, 0, np.where(down, 4.0, 0.0), color=colour, alpha=0.2, step="mid")
    for ax, (task, time) in zip(axes[:, 0], a.conditions):
        ax.set_title(f"{task} at {time:g} s: pen speed (mm/s); pen down shaded under 4 mm/s", fontsize=9)
        ax.set_xlabel("time, s")
        ax.set_ylim(0, 60)
        ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    tmp = a.out + ".tmp.png"
    fig.savefig(tmp, dpi=80)
    os.replace(tmp, a.out)
    print(a.out)


if __name__ == "__main__":
    main()
