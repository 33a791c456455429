#!/usr/bin/env python3
"""Judges committed models (model.h5 files or ensemble manifests) on several grids and pools the trials of
each row of a pool file (schemas/pool.schema.json): success with Wilson 95 % intervals per grid, letter and
command band, the completion-time error and the failures, as scripts/study.py's table does for a study's
trainings. For remedies that need no training (an ensemble of models already trained, another grid).

  pool_grids.py POOL.json --out DIR --bin BUILD/apps [--jobs N]

Runs one `tempo-evaluate` per grid over every model of the rows pooled on it (a row's `grids`, every grid
unless it names some; a rerun resumes an unfinished grid and skips a finished one whose models and config
are unchanged), then writes DIR/table.md and DIR/table.json.
Run with Debian's /usr/bin/python3."""
import argparse
import hashlib
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from study import BANDS, StudyError as PoolError, fmt_rate, load_json, summarise_trials  # noqa: E402


def load_pool(path):
    p = load_json(path, "pool file")
    where = os.path.dirname(os.path.abspath(path))
    for key in ("grids", "rows"):
        if key not in p:
            raise PoolError(f"{path}: /{key}: missing")
    unknown = set(p) - {"description", "grids", "rows"}
    if unknown:
        raise PoolError(f"{path}: /{sorted(unknown)[0]}: unknown key")
    if not isinstance(p["grids"], dict) or not p["grids"]:
        raise PoolError(f"{path}: /grids: expected an object of at least one named evaluate config")
    grids = {}
    for name, cfg in p["grids"].items():
        f = os.path.normpath(os.path.join(where, cfg))
        if not os.path.isfile(f):
            raise PoolError(f"{path}: /grids/{name}: no evaluate config '{cfg}' ({f})")
        grids[name] = f
    if not isinstance(p["rows"], list) or not p["rows"]:
        raise PoolError(f"{path}: /rows: expected an array of at least one row")
    rows = []
    for i, r in enumerate(p["rows"]):
        if not isinstance(r, dict) or not isinstance(r.get("name"), str) or not isinstance(r.get("models"), list) \
                or not r["models"]:
            raise PoolError(f"{path}: /rows/{i}: expected {{\"name\": text, \"models\": [files]}}")
        unknown = set(r) - {"name", "models", "grids"}
        if unknown:
            raise PoolError(f"{path}: /rows/{i}/{sorted(unknown)[0]}: unknown key")
        models = []
        for j, m in enumerate(r["models"]):
            f = os.path.normpath(os.path.join(where, m))
            if not os.path.isfile(f):
                raise PoolError(f"{path}: /rows/{i}/models/{j}: no model file '{m}' ({f})")
            models.append(f)
        row_grids = r.get("grids", list(grids))
        if not isinstance(row_grids, list) or not row_grids:
            raise PoolError(f"{path}: /rows/{i}/grids: expected an array of at least one grid name")
        for j, g in enumerate(row_grids):
            if g not in grids:
                raise PoolError(f"{path}: /rows/{i}/grids/{j}: no grid named '{g}' in /grids")
        rows.append({"name": r["name"], "models": models, "grids": row_grids})
    return {"file": path, "description": p.get("description", ""), "grids": grids, "rows": rows}


def digest(files):
    h = hashlib.sha256()
    for f in files:
        with open(f, "rb") as g:
            h.update(g.read())
    return h.hexdigest()


def run_grid(pool, name, config, models, out, bin_dir, jobs):
    """The grid `name` of every model; redone from scratch when its models or config changed."""
    d = os.path.join(out, "grids", name)
    stamp = os.path.join(d, "complete")
    key = digest([config] + models) + " " + " ".join(models)
    if os.path.isfile(stamp):
        with open(stamp) as f:
            if f.read().strip() == key:
                return d
        subprocess.run(["rm", "-rf", d], check=True)
    os.makedirs(d, exist_ok=True)
    cmd = [os.path.join(bin_dir, "tempo-evaluate"), "--config", config, "--model", *models, "--out", d,
           "--jobs", str(jobs), "--quiet"]
    print(f"pool_grids: grid '{name}' of {len(models)} models", file=sys.stderr)
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        raise PoolError(f"{pool['file']}: /grids/{name}: tempo-evaluate exited {r.returncode}: "
                        f"{r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ''}")
    with open(stamp + ".tmp", "w") as f:
        f.write(key + "\n")
    os.replace(stamp + ".tmp", stamp)
    return d


def trials_by_file(grid_dir):
    t = load_json(os.path.join(grid_dir, "trials.json"), "trials")
    label_file = {m["label"]: os.path.normpath(os.path.abspath(m["file"])) for m in t["models"]}
    by = {}
    for trial in t["trials"]:
        by.setdefault(label_file[trial["model"]], []).append(trial)
    return by


def grid_models(pool, name):
    """The models of every row pooled on grid `name`."""
    return sorted({m for r in pool["rows"] if name in r["grids"] for m in r["models"]})


def table(pool, out, grid_dirs):
    per_grid = {name: trials_by_file(d) for name, d in grid_dirs.items()}
    own_grids = any(r["grids"] != list(pool["grids"]) for r in pool["rows"])  # rows on grids of their own
    rows = []
    for r in pool["rows"]:
        pooled, each = [], []
        for name in r["grids"]:
            for m in r["models"]:
                trials = per_grid[name][m]
                pooled += trials
                g = [t for t in trials if t["kind"] != "extrapolated"]
                each.append({"grid": name, "model": os.path.relpath(m), "successes": sum(t["success"] for t in g),
                             "trials": len(g)})
        rows.append({"name": r["name"], "models": [os.path.relpath(m) for m in r["models"]], "grids": r["grids"],
                     "each": each, "pooled": summarise_trials(pooled),
                     "per_grid": {name: summarise_trials([t for m in r["models"] for t in per_grid[name][m]])
                                  for name in r["grids"]}})
    letters = ["A", "B", "C"]
    lines = [f"# Pooled grids: {os.path.relpath(pool['file'])}", ""]
    if pool["description"]:
        lines += [pool["description"], ""]
    lines += [f"Grids: {', '.join(f'{n} ({os.path.relpath(c)})' for n, c in pool['grids'].items())}. Each row's "
              f"models on {'its grids' if own_grids else 'every grid'}, pooled: success of the grid's trained and untrained commands, then the "
              "extrapolated ones, per letter and per command band over all commands, Wilson 95 % intervals "
              "(a difference counts only where they separate); time error: the mean relative completion-time "
              "error of the successes.", ""]
    per_grid_head = ["each grid"] if own_grids else [f"grid: {n}" for n in pool["grids"]]
    head = ["row", "grid", *per_grid_head, "extrapolated", *letters,
            *[b for b, _, _ in BANDS], "time error", "each model, each grid"]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows:
        p = row["pooled"]
        te = f"{100 * p['time_error_mean']:.1f} %" if p["time_error_mean"] is not None else "-"
        each = ", ".join(str(e["successes"]) for e in row["each"])
        per_grid_cells = ["; ".join(f"{n} {fmt_rate(row['per_grid'][n]['grid'])}" for n in row["grids"])] \
            if own_grids else [fmt_rate(row["per_grid"][n]["grid"]) for n in pool["grids"]]
        lines.append("| " + " | ".join([row["name"], fmt_rate(p["grid"]), *per_grid_cells,
                                        fmt_rate(p["extrapolated"]),
                                        *[fmt_rate(p["letters"][L]) if L in p["letters"] else "-" for L in letters],
                                        *[fmt_rate(p["bands"][b]) for b, _, _ in BANDS], te, each]) + " |")
    lines += ["", "Failures by the judge's reason, pooled:", "", "| row | failures |", "|---|---|"]
    for row in rows:
        f = row["pooled"]["failures"]
        lines.append(f"| {row['name']} | {', '.join(f'{k} {v}' for k, v in f.items()) or '-'} |")
    lines += ["", "Models:", ""]
    for row in rows:
        lines.append(f"- {row['name']}: {', '.join(row['models'])}")
    os.makedirs(out, exist_ok=True)
    for name, text in (("table.md", "\n".join(lines) + "\n"),
                       ("table.json", json.dumps({"pool": os.path.relpath(pool["file"]), "rows": rows},
                                                 indent=1) + "\n")):
        with open(os.path.join(out, name + ".tmp"), "w") as f:
            f.write(text)
        os.replace(os.path.join(out, name + ".tmp"), os.path.join(out, name))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("pool")
    ap.add_argument("--out", required=True)
    ap.add_argument("--bin", required=True, help="the folder of tempo-evaluate")
    ap.add_argument("--jobs", type=int, default=0, help="tempo-evaluate's threads (0: one per hardware thread)")
    a = ap.parse_args()
    try:
        pool = load_pool(a.pool)
        grid_dirs = {}
        for n, c in pool["grids"].items():
            models = grid_models(pool, n)
            if models:  # a grid no row is pooled on is not run
                grid_dirs[n] = run_grid(pool, n, c, models, a.out, a.bin, a.jobs)
        table(pool, a.out, grid_dirs)
    except PoolError as e:
        print(f"pool_grids: {e}", file=sys.stderr)
        return 3
    print(os.path.join(a.out, "table.md"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
