#!/usr/bin/env python3
"""Angle and torque responses of the primary and the replica for demonstrations of a tempo recording
(recording layout, schemas/recording.md), plus the replica's pen trace. One PNG per demonstration.

usage: plot_responses.py RECORDING.h5 OUT_PREFIX [--demos demo_0 demo_5 ...]
Run with Debian's /usr/bin/python3 (h5py, matplotlib)."""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from tempo_h5 import demo_names, open_recording  # noqa: E402

TOOL = "plot_responses.py"


def plot_demo(group, title, out_path):
    t = group["t_s"][:]
    fig, axes = plt.subplots(3, 3, figsize=(13, 8), constrained_layout=True)
    for j in range(3):
        ax = axes[0, j]
        ax.plot(t, group["primary/q_rad"][:, j], label="primary", lw=1.2)
        ax.plot(t, group["replica/q_rad"][:, j], "--", label="replica", lw=1.2)
        ax.set_title(f"angle q{j + 1}")
        ax.set_ylabel("rad")
        ax = axes[1, j]
        ax.plot(t, group["primary/tau_res_Nm"][:, j] * 1e3, label="primary", lw=1.0)
        ax.plot(t, -group["replica/tau_res_Nm"][:, j] * 1e3, "--", label="-replica", lw=1.0)
        ax.set_title(f"reaction torque q{j + 1}")
        ax.set_ylabel("mN m")
        ax.set_xlabel("t [s]")
    axes[0, 0].legend(loc="best", fontsize=8)
    axes[1, 0].legend(loc="best", fontsize=8)
    tip = group["replica/pen_tip_m"][:] * 1e3
    force = group["replica/contact_force_N"][:]
    down = force[:, 2] > 0
    ax = axes[2, 0]
    ax.plot(-tip[:, 1], tip[:, 0], color="0.8", lw=0.8, label="pen up")
    ax.scatter(-tip[down, 1], tip[down, 0], s=1, c="k", label="pen down")
    ax.set_aspect("equal", "datalim")
    ax.set_xlabel("-y [mm] (the writer's right)")
    ax.set_ylabel("x [mm]")
    ax.set_title("replica pen trace (seen from above)")
    ax = axes[2, 1]
    ax.plot(t, force[:, 2], lw=1.0)
    ax.set_title("pen normal force")
    ax.set_ylabel("N")
    ax.set_xlabel("t [s]")
    ax = axes[2, 2]
    err = (group["primary/q_rad"][:] - group["replica/q_rad"][:]) * 1e3
    for j in range(3):
        ax.plot(t, err[:, j], lw=0.8, label=f"q{j + 1}")
    ax.set_title("q_p - q_r")
    ax.set_ylabel("mrad")
    ax.set_xlabel("t [s]")
    ax.legend(fontsize=8)
    fig.suptitle(title)
    tmp = out_path + ".tmp.png"
    fig.savefig(tmp, dpi=90)
    plt.close(fig)
    os.replace(tmp, out_path)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("recording")
    p.add_argument("out_prefix")
    p.add_argument("--demos", nargs="*", help="demonstration groups (default: all)")
    a = p.parse_args()
    with open_recording(a.recording, TOOL) as f:
        for name in demo_names(f, TOOL, a.demos):
            g = f["data"][name]
            title = (f"{os.path.basename(a.recording)} {name}: task {g.attrs['task']}, "
                     f"commanded {g.attrs['commanded_time_s']:.2f} s, measured {g.attrs['measured_time_s']:.2f} s")
            out = f"{a.out_prefix}{name}.png"
            plot_demo(g, title, out)
            print(out)


if __name__ == "__main__":
    main()
