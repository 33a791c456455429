#!/usr/bin/env python3
"""The letter judge against people, on the held-out half of the labelled traces (tests/judge_labels/): with
the shipped judge (data/configs/record.json), its agreement on success and per question must stay at least
where the calibration left it (docs/results/judge-calibration.json), with no more false accepts.
usage: test_judge_labels.py BIN_DIR (run with Debian's /usr/bin/python3, from the repository root)"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "scripts"))
import judge_labels  # noqa: E402

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "judge_labels")
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    binary = os.path.join(sys.argv[1], "tempo-evaluate")
    traces = os.path.join(HERE, "traces.h5")
    with open(os.path.join(HERE, "labels.json")) as f:
        labels = json.load(f)["labels"]
    with open(os.path.join(ROOT, "docs", "results", "judge-calibration.json")) as f:
        recorded = json.load(f)["calibrated"]["held_out"]
    with tempfile.TemporaryDirectory() as tmp:
        recording = os.path.join(tmp, "traces.h5")
        subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "judge_labels.py"), "to-recording", traces,
                        recording], check=True, stdout=subprocess.DEVNULL)
        r = subprocess.run([binary, "judge", "--config", os.path.join(ROOT, "data", "configs", "record.json"),
                            recording], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        verdicts = {v["group"]: v for v in (json.loads(line) for line in r.stdout.splitlines())}
    assert sorted(verdicts) == sorted(labels), "a trace without a verdict or a label"
    held = judge_labels.compare(labels, verdicts, "held-out")
    failures = []
    for q, got in held["questions"].items():
        want = recorded["questions"][q]["agreement"]
        if got["agreement"] < want - 1e-9:
            failures.append(f"{q}: held-out agreement {got['agreement']:.3f}, was {want:.3f}")
    if held["false_accepts"] > recorded["false_accepts"]:
        failures.append(f"false accepts {held['false_accepts']}, were {recorded['false_accepts']}")
    print(json.dumps({k: held[k] for k in ("traces", "agreement_success", "false_accepts", "false_rejects")}))
    if failures:
        sys.exit("\n".join(failures))


if __name__ == "__main__":
    main()
