#!/usr/bin/env python3
"""Plots training curves from tempo-train's log.csv files: training and validation loss (normalised MSE,
log scale) against iteration, one colour per run. Run with Debian's /usr/bin/python3.

usage: plot_training.py OUT.png RUN_DIR_OR_LOG_CSV [...]"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_log(path):
    if os.path.isdir(path):
        path = os.path.join(path, "log.csv")
    try:
        with open(path) as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"plot_training.py: {path}: {e.strerror}")
    if not rows or "validation_loss" not in rows[0]:
        sys.exit(f"plot_training.py: {path}: not a tempo-train log (expected iteration,train_loss,validation_loss,...)")
    return path, rows


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    out = sys.argv[1]
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for i, arg in enumerate(sys.argv[2:]):
        path, rows = read_log(arg)
        label = os.path.basename(os.path.dirname(os.path.abspath(path)))
        it = [int(r["iteration"]) for r in rows]
        colour = f"C{i}"
        ax.plot(it, [float(r["train_loss"]) for r in rows], color=colour, alpha=0.5, lw=1, label=f"{label} training")
        ax.plot(it, [float(r["validation_loss"]) for r in rows], color=colour, lw=2, label=f"{label} validation")
    ax.set_yscale("log")
    ax.set_xlabel("iteration")
    ax.set_ylabel("MSE (normalised)")
    ax.set_title("tempo-train: loss")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"plot_training.py: wrote {out}")


if __name__ == "__main__":
    main()
