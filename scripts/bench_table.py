#!/usr/bin/env python3
"""Prints one table of tempo's benchmarks: each benchmark, tempo's figure, the reference's figure measured in
the same run where there is one, and the ratio (how many times faster tempo is).

Inputs are Google Benchmark JSON files (--benchmark_out) and timed tool runs: JSON files
{"rows": [{"benchmark", "tempo", "tempo_s", "reference", "reference_s"}]} (bench/bench_train.sh,
bench/bench_grid.sh), where *_s are seconds (smaller is faster) and the others the text to print.

usage: bench_table.py FILE.json [FILE.json ...]"""
import json
import sys

# Google Benchmark: tempo's benchmark -> its reference in the same binary and run.
REFERENCES = {
    "BM_ModelStepTempoEngine": "BM_ModelStepLibtorch",
    "BM_PlantTempo": "BM_PlantMuJoCo/250",
}
# Read as references only (their own rows are dropped once paired).
REFERENCE_ONLY = set(REFERENCES.values())


def figure(b):
    """(text, seconds) of one Google Benchmark result."""
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[b["time_unit"]]
    seconds = b["real_time"] * scale
    if "median_us" in b:
        text = f"{b['median_us']:.2f} us median, {b['p99_us']:.2f} us p99"
        seconds = b["median_us"] * 1e-6
    elif "p50_us" in b:  # a tick's round trip per transport: the ticks' quantiles beside the mean
        text = (f"{b['real_time']:.3g} {b['time_unit']} mean, p50 {b['p50_us']:.2f} us, p99 {b['p99_us']:.2f} us, "
                f"max {b['max_us']:.0f} us")
    else:
        text = f"{b['real_time']:.3g} {b['time_unit']}"
    notes = []
    if "realtime_factor" in b:
        notes.append(f"{b['realtime_factor']:.0f}x real time")
    if "tip_error_um" in b:
        notes.append(f"tip error {b['tip_error_um']:.0f} um after 1 s")
    if b.get("label"):
        notes.append(b["label"])
    if notes:
        text += " (" + ", ".join(notes) + ")"
    return text, seconds


def main():
    google, rows = {}, []
    for path in sys.argv[1:]:
        try:
            with open(path) as f:
                doc = json.load(f)
        except (OSError, ValueError) as e:
            sys.exit(f"bench_table.py: {path}: {e}")
        if "rows" in doc:
            for r in doc["rows"]:
                ratio = f"{r['reference_s'] / r['tempo_s']:.1f}x" if r.get("reference_s") else "-"
                rows.append((r["benchmark"], r["tempo"], r.get("reference", "-"), ratio))
            continue
        for b in doc.get("benchmarks", []):
            if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
                continue
            google[b["name"].split("/min_time")[0]] = b
    table = []
    for name, b in google.items():
        if name in REFERENCE_ONLY:
            continue
        text, seconds = figure(b)
        ref = REFERENCES.get(name)
        if ref in google:
            ref_text, ref_seconds = figure(google[ref])
            table.append((name, text, f"{ref_text} [{ref}]", f"{ref_seconds / seconds:.1f}x"))
        else:
            table.append((name, text, "-", "-"))
    table += rows
    header = ("benchmark", "tempo", "reference (same run)", "tempo faster by")
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for r in table:
        print("| " + " | ".join(r) + " |")


if __name__ == "__main__":
    main()
