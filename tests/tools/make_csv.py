#!/usr/bin/env python3
"""Writes demonstration N of a tempo recording as a device CSV log (the import layout of
schemas/recording.md), optionally without the pen-tip and contact-force columns, or broken on purpose.

usage: make_csv.py RECORDING.h5 DEMO OUT.csv [--no-pen] [--bom-quoted]
                   [--break nan|backwards|rate|short-row|missing-column|misspelt-column|partial-tip|jitter|gap]

--bom-quoted writes the header as a spreadsheet's "CSV UTF-8" export does: a byte order mark, quoted names."""
import argparse

import h5py
import numpy as np

p = argparse.ArgumentParser()
p.add_argument("recording")
p.add_argument("demo")
p.add_argument("out")
p.add_argument("--no-pen", action="store_true")
p.add_argument("--bom-quoted", action="store_true")
p.add_argument("--break", dest="brk")
a = p.parse_args()
with h5py.File(a.recording) as f:
    g = f["data"][a.demo]
    cols, data = ["t_s"], [g["t_s"][:]]
    for robot in ("primary", "replica"):
        for name, unit in (("q", "rad"), ("dq", "radps"), ("tau_res", "Nm"), ("tau_ref", "Nm")):
            m = g[f"{robot}/{name}_{unit}"][:]
            for j in range(3):
                cols.append(f"{robot}_{name}{j + 1}_{unit}")
                data.append(m[:, j])
    if not a.no_pen:
        for ds, prefix, unit in (("replica/pen_tip_m", "pen_tip", "m"), ("replica/contact_force_N", "contact_force", "N")):
            m = g[ds][:]
            for j, axis in enumerate("xyz"):
                cols.append(f"{prefix}_{axis}_{unit}")
                data.append(m[:, j])
table = np.column_stack(data)
if a.brk == "nan":
    table[100, 5] = np.nan
elif a.brk == "backwards":
    table[200, 0] = table[150, 0]
elif a.brk == "rate":
    table[:, 0] *= 2.0
elif a.brk == "missing-column":
    cols, table = cols[:7] + cols[8:], np.delete(table, 7, axis=1)
elif a.brk == "jitter":  # sample times off by up to 30 % of a period, as a PC clock stamps them
    table[1:-1, 0] += 3e-4 * np.sin(np.arange(1, len(table) - 1) * 1.7)
elif a.brk == "gap":  # 20 samples lost
    table = np.delete(table, range(500, 520), axis=0)
elif a.brk == "misspelt-column":
    cols[7] = cols[7].replace("tau_res", "tau_rs")
elif a.brk == "partial-tip":
    k = cols.index("pen_tip_x_m")
    cols, table = cols[:k] + cols[k + 1:], np.delete(table, k, axis=1)
with open(a.out, "w", encoding="utf-8-sig" if a.bom_quoted else "utf-8") as out:
    out.write(",".join(f'"{c}"' if a.bom_quoted else c for c in cols) + "\n")
    for i, row in enumerate(table):
        line = ",".join(repr(float(v)) if np.isfinite(v) else "nan" for v in row)
        if a.brk == "short-row" and i == 300:
            line = line.rsplit(",", 1)[0]
        out.write(line + "\n")
