#!/usr/bin/env python3
"""Closed loop against offline fit while a model trains: per variant, the successes on the paper's grid of
the model at each saved checkpoint (scripts/paper_job.sh preview's lines, with their Wilson 95 % intervals)
above its validation loss (tempo-train's log.csv). Run with Debian's /usr/bin/python3.

usage: plot_preview.py OUT.png PREVIEW.log [VARIANT=RUN_DIR_OR_LOG_CSV ...]"""
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import plot_training  # noqa: E402  (its reader of tempo-train's log.csv)

LINE = re.compile(r"^(\S+) at (\d+): (\d+)/(\d+) of the grid \(([\d.]+) % \[([\d.]+)-([\d.]+)\]\)")


def read_previews(path):
    out = {}
    try:
        with open(path) as f:
            for n, line in enumerate(f, 1):
                m = LINE.match(line)
                if not m:
                    continue
                v, step, pct, lo, hi = m.group(1), int(m.group(2)), *map(float, m.group(5, 6, 7))
                out.setdefault(v, {})[step] = (pct, lo, hi)
    except OSError as e:
        sys.exit(f"plot_preview.py: {path}: {e.strerror}")
    if not out:
        sys.exit(f"plot_preview.py: {path}: no preview lines ('VARIANT at STEP: K/N of the grid (P % [LO-HI])')")
    return out


def read_log(path):
    _, rows = plot_training.read_log(path)
    return [int(r["iteration"]) for r in rows], [float(r["validation_loss"]) for r in rows]


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    out, previews = sys.argv[1], read_previews(sys.argv[2])
    logs = {}
    for arg in sys.argv[3:]:
        if "=" not in arg:
            sys.exit(f"plot_preview.py: {arg}: expected VARIANT=RUN_DIR_OR_LOG_CSV")
        v, path = arg.split("=", 1)
        logs[v] = read_log(path)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7.5, 6), sharex=True)
    for i, v in enumerate(sorted(set(previews) | set(logs))):
        colour = f"C{i}"
        if v in previews:
            steps = sorted(previews[v])
            pct = [previews[v][s][0] for s in steps]
            err = [[previews[v][s][0] - previews[v][s][1] for s in steps],
                   [previews[v][s][2] - previews[v][s][0] for s in steps]]
            top.errorbar(steps, pct, yerr=err, color=colour, marker="o", ms=3, capsize=2, lw=1.2, label=v)
        if v in logs:
            bottom.plot(*logs[v], color=colour, lw=1.5, label=v)
    top.set_ylabel("grid successes, % of 135\n(Wilson 95 %)")
    top.set_ylim(0, 100)
    top.set_title("closed loop (the paper's grid) against offline fit, by training iteration")
    top.grid(True, alpha=0.3)
    top.legend(fontsize=8, ncol=4)
    bottom.set_yscale("log")
    bottom.set_xlabel("iteration")
    bottom.set_ylabel("validation MSE (normalised)")
    bottom.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    tmp = out + ".tmp.png"
    fig.savefig(tmp, dpi=120)
    os.replace(tmp, out)
    print(f"plot_preview.py: wrote {out}")


if __name__ == "__main__":
    main()
