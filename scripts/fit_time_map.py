#!/usr/bin/env python3
"""Fits a model's command calibration (a manifest's "time_map", schemas/model.md) from a calibration grid.

A trained model told "write A in T s" writes it in f(T) s, not T: in the loop its pace follows the
replica's state as much as the command (docs/results/study-time-map.md). A calibration grid measures f: the
model commanded at many T, each trial judged, its completion time kept. Per task, this script keeps the
commands the model wrote reliably (a share of successes of at least --min-success), fits f there as a
non-decreasing function of T (pooled adjacent violators, the mean completion time of the successes weighted
by their number), and writes a manifest that asks the model for f^-1(T) instead of T: knots (command_s =
f(T), model_s = T); a task with fewer than two such commands gets no map (told the command as asked). tempo-run and tempo-evaluate then judge the completion time asked for against what the
replica writes; the model is only told another number.

    scripts/fit_time_map.py CALIBRATION/trials.json --label SL-TI --model models/sl-ti.json --out OUT.json

--model is the model the grid ran (a model.h5 or a manifest without a time map); OUT.json names the same
members, relative to its own folder. Only Python's standard library: runs with any python3.
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from study import StudyError as FitError, file_sha256, load_json  # noqa: E402


def isotonic(points):
    """Pooled adjacent violators on (x, y, weight), x increasing: blocks (x_mean, y_mean, weight) with
    strictly increasing y (a block of equal y is one knot at its weighted mean x)."""
    blocks = []
    for x, y, w in points:
        blocks.append([x * w, y * w, w])
        while len(blocks) > 1 and blocks[-2][1] / blocks[-2][2] >= blocks[-1][1] / blocks[-1][2]:
            last = blocks.pop()
            for i in range(3):
                blocks[-1][i] += last[i]
    return [(b[0] / b[2], b[1] / b[2], b[2]) for b in blocks]


def fit(trials, label, min_success, trials_file):
    mine = [t for t in trials if t["model"] == label]
    if not mine:
        labels = sorted({t["model"] for t in trials})
        raise FitError(f"{trials_file}: no trials of model '{label}' (the grid's: {', '.join(labels)})")
    for t in mine:
        told = t.get("model_command_s")
        if told is not None and abs(told - t["commanded_time_s"]) > 1e-9:
            raise FitError(f"{trials_file}: trial {t['index']} of '{label}' ran under a time map (told "
                           f"{told} s for {t['commanded_time_s']} s): calibrate the model without one")
    maps, dropped = {}, {}
    for task in sorted({t["task"] for t in mine}):
        by_time = {}
        for t in mine:
            if t["task"] == task:
                by_time.setdefault(t["commanded_time_s"], []).append(t)
        points, dropped[task] = [], []
        for T in sorted(by_time):
            ok = [t["completion_time_s"] for t in by_time[T] if t["success"]]
            if len(ok) / len(by_time[T]) >= min_success:
                points.append((T, sum(ok) / len(ok), len(ok)))
            else:
                dropped[task].append(T)
        knots = isotonic(points)
        if len(knots) < 2:  # nothing to map: the model is told the command as asked
            print(f"fit_time_map: {trials_file}: task {task} of '{label}': {len(knots)} command(s) written "
                  f"reliably (at least {min_success:.0%} successes), 2 needed for a map: none for {task}",
                  file=sys.stderr)
            continue
        maps[task] = {"command_s": [round(y, 4) for _, y, _ in knots], "model_s": [round(x, 4) for x, _, _ in knots]}
    return maps, dropped


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("trials", help="the calibration grid's trials.json (tempo-evaluate --out)")
    p.add_argument("--label", required=True, help="the model's label in trials.json (its 'model' field)")
    p.add_argument("--model", required=True, help="the model the grid ran: model.h5 or a manifest without a map")
    p.add_argument("--out", required=True, help="the manifest to write (.json)")
    p.add_argument("--min-success", type=float, default=0.8,
                   help="share of a command's trials that must succeed for it to be a knot (default 0.8)")
    a = p.parse_args()
    try:
        if not a.out.endswith(".json"):
            raise FitError(f"--out {a.out}: a manifest's name ends in .json")
        if not 0.0 < a.min_success <= 1.0:
            raise FitError(f"--min-success {a.min_success}: expected a share in (0, 1]")
        grid = load_json(a.trials, "calibration grid's trials")
        if not isinstance(grid, dict) or not isinstance(grid.get("trials"), list):
            raise FitError(f"{a.trials}: /trials: expected tempo-evaluate's trials.json")
        if a.model.endswith(".json"):
            manifest = load_json(a.model, "manifest")
            if "time_map" in manifest:
                raise FitError(f"{a.model}: /time_map: the model already has a time map; fit the one it maps")
            folder = os.path.dirname(a.model)
            members = [m if os.path.isabs(m) else os.path.join(folder, m) for m in manifest["members"]]
        else:
            members = [a.model]
        for m in members:
            if not os.path.isfile(m):
                raise FitError(f"{a.model}: member {m}: no such file")
        maps, dropped = fit(grid["trials"], a.label, a.min_success, a.trials)
        config = grid.get("config", {})
        out_dir = os.path.dirname(os.path.abspath(a.out))
        result = {
            "tempo_kind": "ensemble",
            "members": [os.path.relpath(os.path.abspath(m), out_dir) for m in members],
            "time_map": {
                "source": (f"scripts/fit_time_map.py {os.path.relpath(a.trials)} (sha256 {file_sha256(a.trials)}), "
                           f"model '{a.label}' ({os.path.relpath(a.model)}), min_success {a.min_success}, grid "
                           f"seed {config.get('seed', '?')}, run {config.get('run', '?')}"),
                "tasks": maps,
            },
        }
        if not maps:
            del result["time_map"]["tasks"]
        tasks = ",\n".join(f'   {json.dumps(t)}: {json.dumps(m)}' for t, m in maps.items())
        text = (f'{{\n "tempo_kind": "ensemble",\n "members": {json.dumps(result["members"])},\n "time_map": {{\n'
                f'  "source": {json.dumps(result["time_map"]["source"])}'
                + (f',\n  "tasks": {{\n{tasks}\n  }}' if maps else "") + '\n }\n}\n')
        assert json.loads(text) == result
        tmp = a.out + ".tmp"
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, a.out)
        for task, m in maps.items():
            print(f"fit_time_map: {task}: {len(m['command_s'])} knots, {m['command_s'][0]} to {m['command_s'][-1]} s "
                  f"written from commands {m['model_s'][0]} to {m['model_s'][-1]} s"
                  + (f"; dropped (too few successes): {', '.join(str(T) for T in dropped[task])}" if dropped[task] else ""),
                  file=sys.stderr)
    except FitError as e:
        print(f"fit_time_map: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
