#!/usr/bin/env python3
"""Prints one table from Google Benchmark JSON files: each benchmark, tempo's figure, the reference figure
measured in the same run where there is one, and the ratio.

usage: bench_table.py BENCH.json [BENCH.json ...]"""
import json
import sys

# Benchmarks whose figure is a counter rather than a time, and the reference each is compared against.
# A reference "real time" means the figure is itself a ratio to the wall clock.
COUNTERS = {"realtime_factor": ("x real time", "real time", 1.0)}
# Benchmarks measured against another benchmark of the same run: tempo's name -> the reference's name. The
# figure is the median_us counter where there is one.
REFERENCES = {"BM_ModelStepTempoEngine": "BM_ModelStepLibtorch"}


def main():
    rows = []
    for path in sys.argv[1:]:
        try:
            with open(path) as f:
                doc = json.load(f)
        except (OSError, ValueError) as e:
            sys.exit(f"bench_table.py: {path}: {e}")
        for b in doc.get("benchmarks", []):
            if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
                continue
            name = b["name"].replace("/min_time:1.000", "")
            for counter, (unit, ref_name, ref_value) in COUNTERS.items():
                if counter in b:
                    rows.append((name, f"{b[counter]:.0f} {unit}", f"{ref_value:g} ({ref_name})", f"{b[counter] / ref_value:.0f}x"))
                    break
            else:
                if "median_us" in b:
                    rows.append((name, f"{b['median_us']:.2f} us median, {b['p99_us']:.2f} us p99", "-", "-"))
                else:
                    rows.append((name, f"{b['real_time']:.1f} {b['time_unit']}", "-", "-"))
    # Pair each benchmark with its reference from the same run.
    by_name = {r[0]: i for i, r in enumerate(rows)}
    medians = {}
    for path in sys.argv[1:]:
        with open(path) as f:
            for b in json.load(f).get("benchmarks", []):
                if "median_us" in b:
                    medians[b["name"].replace("/min_time:1.000", "")] = (b["median_us"], b["p99_us"])
    for ours, ref in REFERENCES.items():
        if ours in medians and ref in medians and ours in by_name:
            (m, p), (rm, rp) = medians[ours], medians[ref]
            rows[by_name[ours]] = (ours, f"{m:.2f} us median, {p:.2f} us p99", f"{rm:.1f} us median, {rp:.1f} us p99 ({ref})",
                                   f"{rm / m:.0f}x")
            rows = [r for r in rows if r[0] != ref]
            by_name = {r[0]: i for i, r in enumerate(rows)}
    header = ("benchmark", "tempo", "reference", "ratio")
    widths = [max(len(r[i]) for r in rows + [header]) for i in range(4)]
    fmt = "  ".join("{:<%d}" % w for w in widths)
    print(fmt.format(*header))
    print(fmt.format(*("-" * w for w in widths)))
    for r in rows:
        print(fmt.format(*r))


if __name__ == "__main__":
    main()
