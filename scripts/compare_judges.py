#!/usr/bin/env python3
"""Table II of one grid under two judges, side by side: per model, successes per letter and over the grid
(with the Wilson 95 % interval tempo-evaluate's summary gives) and over the extrapolated commands, beside
the paper's rates; and which of the models' differences the intervals support.

usage: compare_judges.py OLD_EVALUATE_DIR NEW_EVALUATE_DIR [--names "first judge" "calibrated judge"]
  each directory holds a finished tempo-evaluate grid (summary.json) of the same models and trials.
Prints Markdown. Run with any python3."""
import argparse
import json
import os
import sys

PAPER = {"SI-TI": 16, "SL-TL": 24, "SI-TL": 74, "SL-TI": 27}  # Table II, success over the 135 trials, %


def rate(m):
    k, n = m["grid_successes"], m["grid_trials"]
    lo, hi = m["grid_success_wilson95"]
    return f"{k}/{n} ({100 * k / n:.1f} % [{100 * lo:.1f}-{100 * hi:.1f}])" if n else "-"


def load(d):
    path = os.path.join(d, "summary.json")
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        sys.exit(f"compare_judges.py: {path}: {e}")


def per_letter(m):
    out = {}
    for c in m["cells"]:
        if c["kind"] == "extrapolated":
            continue
        k, n = out.get(c["task"], (0, 0))
        out[c["task"]] = (k + c["successes"], n + c["trials"])
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("old")
    p.add_argument("new")
    p.add_argument("--names", nargs=2, default=["first judge", "calibrated judge"])
    a = p.parse_args()
    old, new = load(a.old), load(a.new)
    labels = [m["label"] for m in old["models"]]
    if labels != [m["label"] for m in new["models"]]:
        sys.exit("compare_judges.py: the two grids hold other models")
    print(f"| model | judge | A | B | C | grid [Wilson 95 %] | extrapolated | paper |")
    print("|---|---|---|---|---|---|---|---|")
    for mo, mn in zip(old["models"], new["models"]):
        for name, m in ((a.names[0], mo), (a.names[1], mn)):
            letters = per_letter(m)
            cells = " | ".join(f"{letters[t][0]}/{letters[t][1]}" if t in letters else "-" for t in "ABC")
            paper = f"{PAPER[m['variant']]} %" if m["variant"] in PAPER else "-"
            print(f"| {m['label']} | {name} | {cells} | {rate(m)} | "
                  f"{m['extrapolation_successes']}/{m['extrapolation_trials']} | {paper} |")
    for name, s in zip(a.names, (old, new)):
        ms = s["models"]
        apart = []
        for i in range(len(ms)):
            for j in range(i + 1, len(ms)):
                li, lj = ms[i]["grid_success_wilson95"], ms[j]["grid_success_wilson95"]
                if li[1] < lj[0] or lj[1] < li[0]:
                    hi, lo = (ms[i], ms[j]) if li[0] > lj[1] else (ms[j], ms[i])
                    apart.append(f"{hi['label']} > {lo['label']}")
        print(f"\n{name}: differences the intervals support: {', '.join(apart) if apart else 'none'}.")


if __name__ == "__main__":
    main()
