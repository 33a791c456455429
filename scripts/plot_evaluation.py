#!/usr/bin/env python3
"""Figures of a tempo-evaluate output directory (Debian's /usr/bin/python3, matplotlib, h5py):
  completion_time.png   measured completion time against the command, per task, one colour per model,
                        trained, untrained and extrapolated commands apart (the paper's Fig. 12)
  responses_A.png       the replica's joint angles and the command's (the model's) for A at 3, 5 and 11 s,
                        first trial of each model (Fig. 13)
  torques_A.png         the same for the reaction torques (Fig. 14)
  letters_<model>.png   the letters the replica drew, first trial of every condition

usage: plot_evaluation.py EVALUATE_DIR [--task A] [--times 3 5 11]"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from tempo_h5 import open_recording  # noqa: E402

TOOL = "plot_evaluation.py"
MARKERS = {"trained": "o", "untrained": "^", "extrapolated": "s"}


def time_label(t):
    return f"{t:g}"


def completion_figure(trials, models, tasks, out):
    fig, axes = plt.subplots(1, len(tasks), figsize=(4.2 * len(tasks), 4), squeeze=False)
    for ax, task in zip(axes[0], tasks):
        top = 1.0
        for i, m in enumerate(models):
            for kind, marker in MARKERS.items():
                pts = [(t["commanded_time_s"], t["completion_time_s"]) for t in trials
                       if t["model"] == m and t["task"] == task and t["kind"] == kind and t["completion_time_s"] is not None]
                ok = [t["success"] for t in trials if t["model"] == m and t["task"] == task and t["kind"] == kind
                      and t["completion_time_s"] is not None]
                if not pts:
                    continue
                x, y = np.array(pts).T
                jitter = (i - (len(models) - 1) / 2) * 0.12
                ax.scatter(x + jitter, y, marker=marker, s=22, color=f"C{i}",
                           facecolors=[f"C{i}" if s else "none" for s in ok],
                           label=f"{m} {kind}")
                top = max(top, y.max())
        lim = max(top, max(t["commanded_time_s"] for t in trials)) + 1
        ax.plot([0, lim], [0, lim], "k--", lw=0.8)
        ax.set_xlim(0, lim)
        ax.set_ylim(0, lim)
        ax.set_xlabel("completion-time command [s]")
        ax.set_ylabel("measured completion time [s]")
        ax.set_title(f"{task} (filled: judged a success)")
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def rollout_file(root, model, task, t):
    return os.path.join(root, "rollouts", model, f"{task}_{time_label(t)}s.h5")


def response_figure(root, models, task, times, field, ylabel, out):
    fig, axes = plt.subplots(len(times), 3, figsize=(12, 2.6 * len(times)), squeeze=False)
    for r, t in enumerate(times):
        for i, m in enumerate(models):
            path = rollout_file(root, m, task, t)
            if not os.path.exists(path):
                continue
            with open_recording(path, TOOL) as f:
                d = f["data/demo_0"]
                ts = d["t_s"][()]
                rep = d[f"replica/{field}"][()]
                cmd = d[f"primary/{field}"][()]
            for j in range(3):
                ax = axes[r][j]
                ax.plot(ts, rep[:, j], color=f"C{i}", lw=1.2, label=f"{m} replica")
                ax.plot(ts, cmd[:, j], color=f"C{i}", lw=0.8, ls="--", label=f"{m} command")
        for j in range(3):
            ax = axes[r][j]
            ax.set_title(f"{task} at {time_label(t)} s: joint {j + 1}", fontsize=9)
            ax.set_xlabel("t [s]")
            ax.set_ylabel(ylabel)
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def letters_figure(root, model, tasks, times, cells, out):
    fig, axes = plt.subplots(len(tasks), len(times), figsize=(1.7 * len(times), 1.9 * len(tasks)), squeeze=False)
    for r, task in enumerate(tasks):
        for c, t in enumerate(times):
            ax = axes[r][c]
            ax.set_xticks([])
            ax.set_yticks([])
            path = rollout_file(root, model, task, t)
            cell = cells.get((task, t))
            if cell:
                ax.set_title(f"{task} {time_label(t)} s {cell['successes']}/{cell['trials']}", fontsize=7,
                             color="k" if cell["kind"] == "trained" else ("0.3" if cell["kind"] == "untrained" else "C3"))
            if not os.path.exists(path):
                continue
            with open_recording(path, TOOL) as f:
                d = f["data/demo_0"]
                tip = d["replica/pen_tip_m"][()] * 1e3
                down = d["replica/contact_force_N"][()][:, 2] > 0.05
            # As the writer sees the paper: base -y to the right, +x up.
            ax.plot(-tip[:, 1], tip[:, 0], color="0.85", lw=0.5)
            ax.plot(-tip[:, 1], np.where(down, tip[:, 0], np.nan), "k", lw=1.0)
            ax.set_aspect("equal", adjustable="datalim")
    fig.suptitle(f"{model}: first trial of each condition (title: successes/trials; red: extrapolated)", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir")
    ap.add_argument("--task", default="A")
    ap.add_argument("--times", type=float, nargs="+", default=[3, 5, 11])
    a = ap.parse_args()
    try:
        with open(os.path.join(a.dir, "summary.json")) as f:
            summary = json.load(f)
        with open(os.path.join(a.dir, "trials.json")) as f:
            trials = json.load(f)["trials"]
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"{TOOL}: {a.dir}: not a complete tempo-evaluate output ({e})")
    config = summary["config"]
    tasks = config["tasks"]
    times = config["completion_times_s"] + config["extrapolation_times_s"]
    models = [m["label"] for m in summary["models"]]
    completion_figure(trials, models, tasks, os.path.join(a.dir, "completion_time.png"))
    shown = [t for t in a.times if t in times]
    if a.task in tasks and shown:
        response_figure(a.dir, models, a.task, shown, "q_rad", "angle [rad]", os.path.join(a.dir, f"responses_{a.task}.png"))
        response_figure(a.dir, models, a.task, shown, "tau_res_Nm", "torque [N m]", os.path.join(a.dir, f"torques_{a.task}.png"))
    for m in summary["models"]:
        cells = {(c["task"], c["commanded_time_s"]): c for c in m["cells"]}
        letters_figure(a.dir, m["label"], tasks, sorted(times), cells, os.path.join(a.dir, f"letters_{m['label']}.png"))
    print(f"{TOOL}: wrote figures to {a.dir}")


if __name__ == "__main__":
    main()
