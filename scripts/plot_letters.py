#!/usr/bin/env python3
"""The replica's letters of a tempo recording in a grid: one row per (task, commanded time), one column
per trial; pen-down samples in black, pen-up in light grey, seen from above with the page's up upward.

usage: plot_letters.py RECORDING.h5 OUT.png [--max-columns 10] [--verdicts verdicts.json]
Run with Debian's /usr/bin/python3 (h5py, matplotlib)."""
import argparse
import json
import os
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from tempo_h5 import demo_names, open_recording  # noqa: E402

TOOL = "plot_letters.py"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("recording")
    p.add_argument("out")
    p.add_argument("--max-columns", type=int, default=10)
    p.add_argument("--contact-force", type=float, default=0.05, help="pen-down threshold, N")
    p.add_argument("--verdicts", help="JSON list of {demo, success, reason} to mark failures")
    a = p.parse_args()
    verdicts = {}
    if a.verdicts:
        with open(a.verdicts) as f:
            for v in json.load(f):
                verdicts[v["demo"]] = v
    with open_recording(a.recording, TOOL) as f:
        rows = defaultdict(list)
        for name in demo_names(f, TOOL):
            g = f["data"][name]
            rows[(g.attrs["task"], float(g.attrs["commanded_time_s"]))].append(name)
        keys = sorted(rows)
        ncols = min(a.max_columns, max(len(v) for v in rows.values()))
        fig, axes = plt.subplots(len(keys), ncols, figsize=(1.3 * ncols + 1, 1.4 * len(keys) + 0.5), squeeze=False)
        for r, key in enumerate(keys):
            for c in range(ncols):
                ax = axes[r, c]
                ax.set_xticks([])
                ax.set_yticks([])
                if c >= len(rows[key]):
                    ax.axis("off")
                    continue
                name = rows[key][c]
                g = f["data"][name]
                tip = g["replica/pen_tip_m"][:] * 1e3
                down = g["replica/contact_force_N"][:, 2] > a.contact_force
                ax.plot(-tip[:, 1], tip[:, 0], color="0.85", lw=0.6)
                ax.scatter(-tip[down, 1], tip[down, 0], s=0.3, c="k")
                ax.set_aspect("equal", "datalim")
                label = f"{g.attrs['measured_time_s']:.2f} s"
                v = verdicts.get(name)
                if v is not None and not v["success"]:
                    label += f"\n{v['reason']}"
                    for s in ax.spines.values():
                        s.set_color("red")
                ax.set_title(label, fontsize=6, color="red" if v is not None and not v["success"] else "black")
                if c == 0:
                    ax.set_ylabel(f"{key[0]} @ {key[1]:g} s", fontsize=8)
        fig.suptitle(f"{os.path.basename(a.recording)}: replica pen traces (title: measured completion time)", fontsize=9)
        fig.tight_layout()
        tmp = a.out + ".tmp.png"
        fig.savefig(tmp, dpi=110)
        plt.close(fig)
        os.replace(tmp, a.out)
        print(a.out)


if __name__ == "__main__":
    main()
