#!/usr/bin/env python3
"""A study: trainings (recipe x variant x seed), each judged on the same trial grid, in one table.

  study.py plan  STUDY --out DIR [--bin BIN]   write DIR/study.mk (and the configs it runs); run it with
                                               make -f DIR/study.mk -j N (independent jobs, resumable)
  study.py table STUDY --out DIR               DIR/table.md and DIR/table.json from what has finished
  study.py status STUDY --out DIR              what is done, left or failed, one line each
  study.py select RUN                          (study.mk) a run's model chosen among its snapshots

`make study STUDY=FILE STUDY_OUT=DIR` does the three in turn. The study file (schemas/study.schema.json)
names the record, prepare and evaluate configs, a base train config, and recipes: each a set of keys laid
over the base train config (and optionally a record config of its own, for a remedy that changes the
demonstrations, and prepare keys over the study's prepare config), optionally playbacks of the
demonstrations at other speeds added to its training set (`tempo-run playback`, those the judge passes, under
the run config `playback.run` names, if any), and
optionally the record grid recorded again with a model in the loop and the operator correcting it
(`correct`: `tempo-run correct`, DAgger with the simulated operator). Paths are relative to the study file's
folder.

A recipe's trainings are tempo-train runs (a stopped one resumes from its checkpoint), each followed by
`tempo-evaluate offline` (validation MSE, the copy predictor's, the angle lead's R^2) and the study's grid
(`tempo-evaluate`); the baseline (the demonstrations played back) gets the same grid once. The table
compares recipes by closed-loop success with Wilson 95 % intervals, never by loss alone.
"""
import argparse
import hashlib
import json
import math
import os
import signal
import sys

STUDY_KEYS = {"description", "record", "prepare", "evaluate", "train", "recipes", "variants", "seeds",
              "baseline"}
RECIPE_KEYS = {"description", "train", "prepare", "record", "playback", "correct", "select"}
PLAYBACK_KEYS = {"times_s", "per_time", "seed", "run"}
CORRECT_KEYS = {"model", "share", "seed"}
VARIANTS = ["SI-TI", "SL-TL", "SI-TL", "SL-TI"]
# Command bands of the table: fast, middle, slow (extrapolated 1, 11, 12 s included where they fall).
BANDS = [("1-3 s", 0.0, 3.0), ("4-8 s", 3.5, 8.0), ("9-12 s", 8.5, 99.0)]


class StudyError(Exception):
    pass


def fail(path, field, why):
    raise StudyError(f"{path}: {field}: {why}")


def load_json(path, what):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        raise StudyError(f"{path}: cannot read the {what}: {e.strerror}")
    except json.JSONDecodeError as e:
        raise StudyError(f"{path}: line {e.lineno}: not JSON: {e.msg}")


def file_sha256(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def load_study(path):
    s = load_json(path, "study")
    if not isinstance(s, dict):
        fail(path, "/", "expected an object")
    for k in s:
        if k not in STUDY_KEYS:
            fail(path, k, f"unknown key (known: {', '.join(sorted(STUDY_KEYS))})")
    here = os.path.dirname(os.path.abspath(path))

    def file_of(obj, key, where, required=True):
        if key not in obj:
            if required:
                fail(path, where + key, "missing")
            return None
        v = obj[key]
        if not isinstance(v, str) or not v:
            fail(path, where + key, f"expected a file name, got {json.dumps(v)}")
        f = os.path.normpath(os.path.join(here, v))
        if not os.path.isfile(f):
            fail(path, where + key, f"no such file: {f}")
        return f

    study = {"file": os.path.abspath(path), "description": s.get("description", "")}
    for key in ("record", "prepare", "evaluate", "train"):
        study[key] = file_of(s, key, "")
    variants = s.get("variants", ["SI-TL"])
    if not isinstance(variants, list) or not variants or any(v not in VARIANTS for v in variants):
        fail(path, "variants", f"expected a list of {', '.join(VARIANTS)}, got {json.dumps(variants)}")
    seeds = s.get("seeds", [1])
    if (not isinstance(seeds, list) or not seeds or
            any(not isinstance(x, int) or isinstance(x, bool) or x < 0 for x in seeds)):
        fail(path, "seeds", f"expected a list of integers >= 0, got {json.dumps(seeds)}")
    baseline = s.get("baseline", True)
    if not isinstance(baseline, bool):
        fail(path, "baseline", f"expected true or false, got {json.dumps(baseline)}")
    recipes = s.get("recipes")
    if not isinstance(recipes, dict) or not recipes:
        fail(path, "recipes", "expected an object of named recipes")
    base = load_json(study["train"], "train config")
    study["recipes"] = {}
    for name, r in recipes.items():
        where = f"recipes/{name}/"
        if not name or any(c not in "abcdefghijklmnopqrstuvwxyz0123456789-_." for c in name):
            fail(path, f"recipes/{name}", "a recipe's name is lower-case letters, digits, '-', '_' or '.'")
        if not isinstance(r, dict):
            fail(path, f"recipes/{name}", "expected an object")
        for k in r:
            if k not in RECIPE_KEYS:
                fail(path, where + k, f"unknown key (known: {', '.join(sorted(RECIPE_KEYS))})")
        over = r.get("train", {})
        if not isinstance(over, dict):
            fail(path, where + "train", "expected an object of train config keys")
        for k in ("variant", "seed"):
            if k in over:
                fail(path, where + "train/" + k, "set by the study's variants and seeds")
        prepare = r.get("prepare", {})
        if not isinstance(prepare, dict):
            fail(path, where + "prepare", "expected an object of prepare config keys")
        playback = r.get("playback")
        if playback is not None:
            if not isinstance(playback, dict):
                fail(path, where + "playback", "expected an object with times_s, per_time, seed")
            for k in playback:
                if k not in PLAYBACK_KEYS:
                    fail(path, where + "playback/" + k, f"unknown key (known: {', '.join(sorted(PLAYBACK_KEYS))})")
            times = playback.get("times_s")
            if (not isinstance(times, list) or not times or
                    any(not isinstance(t, (int, float)) or isinstance(t, bool) or not 0.1 <= t <= 60 for t in times)):
                fail(path, where + "playback/times_s", f"expected a list of times in [0.1, 60] s, got {json.dumps(times)}")
            for k, lo, hi in (("per_time", 1, 1000), ("seed", 0, 2147483647)):
                v = playback.get(k, 5 if k == "per_time" else 1001)
                if not isinstance(v, int) or isinstance(v, bool) or not lo <= v <= hi:
                    fail(path, where + "playback/" + k, f"expected an integer in [{lo}, {hi}], got {json.dumps(v)}")
            run = file_of(playback, "run", where + "playback/", required=False)
            playback = {"times_s": times, "per_time": playback.get("per_time", 5), "seed": playback.get("seed", 1001)}
            if run:
                # The run config of the playbacks (e.g. the replica's gains in autonomy); named by its content,
                # so the dataset's folder changes when the config does.
                playback["run"] = {"file": run, "sha256": file_sha256(run)}
        correct = r.get("correct")
        if correct is not None:
            # The record grid again with a model in the loop and the operator on the primary (tempo-run correct);
            # a list records it once for each (DAgger's rounds: each round's model, every round's data kept).
            items = correct if isinstance(correct, list) else [correct]
            if not items:
                fail(path, where + "correct", "expected an object with model, share, seed, or a list of them")
            checked = []
            for n, c in enumerate(items):
                at = where + "correct/" + (f"{n}/" if isinstance(correct, list) else "")
                if not isinstance(c, dict):
                    fail(path, at.rstrip("/"), "expected an object with model, share, seed")
                for k in c:
                    if k not in CORRECT_KEYS:
                        fail(path, at + k, f"unknown key (known: {', '.join(sorted(CORRECT_KEYS))})")
                share = c.get("share", 1.0)
                if not isinstance(share, (int, float)) or isinstance(share, bool) or not 0 <= share <= 1:
                    fail(path, at + "share", f"expected a number in [0, 1], got {json.dumps(share)}")
                seed = c.get("seed", 7)
                if not isinstance(seed, int) or isinstance(seed, bool) or not 0 <= seed <= 2147483647:
                    fail(path, at + "seed", f"expected an integer in [0, 2147483647], got {json.dumps(seed)}")
                checked.append({"model": file_of(c, "model", at), "share": share, "seed": seed})
            correct = checked if isinstance(correct, list) else checked[0]
        select = r.get("select")
        if select is not None:
            # The model chosen by closed-loop success on a held-out grid among the run's snapshots.
            if not isinstance(select, dict) or set(select) != {"evaluate"}:
                fail(path, where + "select", "expected {\"evaluate\": <the held-out grid's evaluate config>}")
            select = {"evaluate": file_of(select, "evaluate", where + "select/")}
            train = {**base, **over}
            every, iterations = train.get("snapshot_every", 0), train.get("iterations", 12000)
            if not isinstance(every, int) or isinstance(every, bool) or every < 1:
                fail(path, where + "train/snapshot_every", "select needs snapshots: set snapshot_every >= 1")
            select["iterations"] = list(range(every, iterations + 1, every))
            if not select["iterations"]:
                fail(path, where + "train/snapshot_every", f"{every} is more than the {iterations} iterations")
        study["recipes"][name] = {"description": r.get("description", ""), "train": {**base, **over},
                                  "prepare": prepare,
                                  "record": file_of(r, "record", where, required=False) or study["record"],
                                  "playback": playback, "correct": correct, "select": select}
    study["variants"], study["seeds"], study["baseline"] = variants, seeds, baseline
    return study


def write_if_changed(path, text):
    """Writes only when the content differs, so that make sees an unchanged config as up to date."""
    try:
        with open(path) as f:
            if f.read() == text:
                return
    except OSError:
        pass
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def data_key(record_file):
    return hashlib.sha256(os.path.abspath(record_file).encode()).hexdigest()[:10]


def dataset_key(recipe):
    """The folder of a recipe's dataset under its demonstrations' (one per playback set, corrected recording and
    prepare keys)."""
    if recipe.get("correct"):
        both = {"playback": recipe["playback"], "prepare": recipe["prepare"], "correct": recipe["correct"]}
        return "correct-" + hashlib.sha256(json.dumps(both, sort_keys=True).encode()).hexdigest()[:10]
    if recipe["prepare"]:
        both = {"playback": recipe["playback"], "prepare": recipe["prepare"]}
        return "prepare-" + hashlib.sha256(json.dumps(both, sort_keys=True).encode()).hexdigest()[:10]
    if not recipe["playback"]:
        return "plain"
    return "playback-" + hashlib.sha256(json.dumps(recipe["playback"], sort_keys=True).encode()).hexdigest()[:10]


def runs(study, out):
    for recipe in study["recipes"]:
        for variant in study["variants"]:
            for seed in study["seeds"]:
                yield recipe, variant, seed, os.path.join(out, "runs", recipe, f"{variant}-s{seed}")


def plan(study, out, bin_dir):
    out = os.path.abspath(out)
    bin_dir = os.path.abspath(bin_dir)
    for d in ("configs", "data", "runs"):
        os.makedirs(os.path.join(out, d), exist_ok=True)
    write_if_changed(os.path.join(out, "study.json"),
                     json.dumps({k: v for k, v in study.items()}, indent=1, sort_keys=True) + "\n")
    rules, targets = [], []
    demos, datasets = set(), set()
    # The same jobs for a scheduler (scripts/slurm.py): each group's targets, made by one make each.
    groups = {name: [] for name in ("record", "prepare", "train", "offline", "grid", "baseline")}
    trainings = []
    for r in study["recipes"].values():
        d = os.path.join(out, "data", data_key(r["record"]))
        if d not in demos:
            demos.add(d)
            groups["record"].append(f"{d}/demos.h5")
            rules.append(f"{d}/demos.h5: {r['record']}\n\t@mkdir -p {d}\n"
                         f"\t$(BIN)/tempo-record --config {r['record']} --out $@ --quiet > {d}/record.json\n")
        ds = os.path.join(d, dataset_key(r))
        if ds in datasets:
            continue
        datasets.add(ds)
        inputs = f"{d}/demos.h5"
        if r["playback"]:
            p = r["playback"]
            run = p.get("run")
            rules.append(f"{ds}/playbacks.h5: {d}/demos.h5{' ' + run['file'] if run else ''}\n\t@mkdir -p {ds}\n"
                         f"\t$(BIN)/tempo-run{' --config ' + run['file'] if run else ''} playback --demos $< --out $@ --quiet "
                         f"--times {','.join(str(t) for t in p['times_s'])} --per-time {p['per_time']} "
                         f"--seed {p['seed']} > {ds}/playback.json\n")
            inputs += f" {ds}/playbacks.h5"
        if r.get("correct"):
            many = isinstance(r["correct"], list)
            for n, c in enumerate(r["correct"] if many else [r["correct"]]):
                name = f"corrected-{n}" if many else "corrected"
                rules.append(f"{ds}/{name}.h5: {c['model']} {r['record']}\n\t@mkdir -p {ds}\n"
                             f"\t$(BIN)/tempo-run correct --model {c['model']} --record {r['record']} "
                             f"--share {c['share']} --seed {c['seed']} --out $@ --quiet > {ds}/{name}.json\n")
                inputs += f" {ds}/{name}.h5"
        prepare = study["prepare"]
        if r["prepare"]:
            # The recipe's prepare keys over the study's prepare config, in a config of the dataset's own.
            prepare = os.path.join(out, "configs", dataset_key(r) + "-prepare.json")
            write_if_changed(prepare, json.dumps({**load_json(study["prepare"], "prepare config"), **r["prepare"]},
                                                 indent=1, sort_keys=True) + "\n")
        groups["prepare"].append(f"{ds}/dataset.h5")
        rules.append(f"{ds}/dataset.h5: {inputs} {prepare}\n\t@mkdir -p {ds}\n"
                     f"\t$(BIN)/tempo-prepare --config {prepare} --in {inputs} --out $@ > {ds}/prepare.json\n")
    for recipe, variant, seed, run in runs(study, out):
        r = study["recipes"][recipe]
        config = os.path.join(out, "configs", f"{recipe}-s{seed}.json")
        write_if_changed(config, json.dumps({**r["train"], "seed": seed}, indent=1, sort_keys=True) + "\n")
        d = os.path.join(out, "data", data_key(r["record"]), dataset_key(r))
        ckpt = f"{run}/checkpoint_last.h5"
        # A checkpoint older than the config or the dataset is of another training: it starts afresh.
        rules.append(
            f"{run}/model.h5: {d}/dataset.h5 {config}\n\t@mkdir -p {run}\n"
            f"\t$(BIN)/tempo-train --config {config} --variant {variant} --threads 1 --data {d}/dataset.h5 "
            f"--out {run} --quiet $$([ {ckpt} -nt {config} ] && [ {ckpt} -nt {d}/dataset.h5 ] && echo --resume)"
            f" > {run}/train.json.tmp && mv {run}/train.json.tmp {run}/train.json\n")
        model = f"{run}/model.h5"
        groups["train"].append(model)
        trainings.append({"config": config, "variant": variant, "data": f"{d}/dataset.h5", "threads": 1,
                          "iterations": r["train"].get("iterations", 12000)})
        if r["select"]:
            # Each snapshot on the held-out grid (its own perturbation seed), then the best of them by its
            # successes is the run's model, judged on the study's grid like any other.
            stamps = []
            for it in r["select"]["iterations"]:
                sel = f"{run}/select/{it:07d}"
                rules.append(grid_rule(sel, f"--model {run}/snapshots/model_{it:07d}.h5", f"{run}/model.h5",
                                       study, r["select"]["evaluate"]))
                stamps.append(f"{sel}/complete")
            rules.append(f"{run}/model_selected.h5: {' '.join(stamps)}\n"
                         f"\t$(PYTHON) {os.path.abspath(__file__)} select {run}\n")
            model = f"{run}/model_selected.h5"
        rules.append(f"{run}/offline.json: {model}\n"
                     f"\t$(BIN)/tempo-evaluate offline --model $< --data {d}/dataset.h5 --out {run}/offline.h5 "
                     f"> $@.tmp && mv $@.tmp $@\n")
        rules.append(grid_rule(f"{run}/grid", f"--model {model}", model, study))
        targets += [f"{run}/offline.json", f"{run}/grid/complete"]
        groups["offline"].append(f"{run}/offline.json")
        groups["grid"].append(f"{run}/grid/complete")
    if study["baseline"]:
        d = os.path.join(out, "data", data_key(study["record"]))
        rules.append(grid_rule(os.path.join(out, "baseline", "grid"), f"--baseline {d}/demos.h5",
                               f"{d}/demos.h5", study))
        targets.append(os.path.join(out, "baseline", "grid", "complete"))
        # The demonstrations' own verdicts: their peak pen force is the table's reference.
        rules.append(f"{out}/baseline/demos_judged.jsonl: {d}/demos.h5\n\t@mkdir -p $(@D)\n"
                     f"\t$(BIN)/tempo-evaluate judge $< --config {study['record']} > $@.tmp 2> /dev/null "
                     f"&& mv $@.tmp $@\n")
        targets.append(f"{out}/baseline/demos_judged.jsonl")
        groups["baseline"] += [os.path.join(out, "baseline", "grid", "complete"), f"{out}/baseline/demos_judged.jsonl"]
    mk = (f"# Made by scripts/study.py plan from {study['file']}; run with make -f THIS -j N.\n"
          f"BIN ?= {bin_dir}\nPYTHON ?= {sys.executable}\n.SECONDARY:\n.PHONY: all\nall: {' '.join(targets)}\n\n" + "\n".join(rules))
    write_if_changed(os.path.join(out, "study.mk"), mk)
    write_jobs(study, out, bin_dir, groups, trainings)
    return os.path.join(out, "study.mk")


def write_jobs(study, out, bin_dir, groups, trainings):
    """DIR/jobs.json: study.mk's jobs as groups for a scheduler (scripts/slurm.py, docs/cluster.md): each
    target made by `make -f study.mk TARGET`, a group after the groups it needs (task i of a group marked
    `corresponds` needs only task i of that group), the table last. make -j runs the same file's rules."""
    after_train = {"after": ["train"], "corresponds": "train"}
    spec = [("record", {}), ("prepare", {"after": ["record"]}), ("train", {"after": ["prepare"]}),
            ("offline", after_train), ("grid", {**after_train, "evaluate": study["evaluate"]}),
            ("baseline", {"after": ["record"], "evaluate": study["evaluate"]})]
    jobs = {
        "tempo_kind": "jobs",
        "name": os.path.splitext(os.path.basename(study["file"]))[0],
        "makefile": os.path.join(out, "study.mk"),
        "directory": out,
        "bin": bin_dir,
        "groups": [{"name": n, "targets": groups[n], **extra,
                    **({"trainings": trainings} if n == "train" else {})}
                   for n, extra in spec if groups[n]],
        "finish": {"name": "table", "after": [n for n in ("offline", "grid", "baseline") if groups[n]],
                   "command": [sys.executable, os.path.abspath(__file__), "table", os.path.abspath(study["file"]),
                               "--out", out],
                   "output": os.path.join(out, "table.md")},
    }
    write_if_changed(os.path.join(out, "jobs.json"), json.dumps(jobs, indent=1) + "\n")


def grid_rule(grid, what, dep, study, evaluate=None):
    # A stamp older than what it judged is of another model: the grid starts afresh. A killed grid leaves its
    # trials.json and no stamp; tempo-evaluate resumes it.
    evaluate = evaluate or study["evaluate"]
    return (f"{grid}/complete: {dep} {evaluate}\n"
            f"\t@if [ -f $@ ]; then rm -rf {grid}; fi\n"
            f"\t$(BIN)/tempo-evaluate --config {evaluate} {what} --out {grid} --jobs 1 --quiet\n"
            f"\t@touch $@\n")


def grid_successes(grid):
    """Successes of a finished grid's trained and untrained commands (the extrapolated ones apart)."""
    by_kind = load_json(os.path.join(grid, "summary.json"), "grid summary")["models"][0]["by_kind"]
    return sum(by_kind[k]["successes"] for k in ("trained", "untrained") if k in by_kind)


def select(run):
    """The run's model: the snapshot with the most successes on the held-out grid (the later one on a tie),
    copied atomically to RUN/model_selected.h5; RUN/select.json says which, and every snapshot's count."""
    counts = {}
    for name in sorted(os.listdir(os.path.join(run, "select"))):
        if os.path.isfile(os.path.join(run, "select", name, "complete")):
            counts[int(name)] = grid_successes(os.path.join(run, "select", name))
    if not counts:
        raise StudyError(f"{run}/select: no finished grid of a snapshot")
    best = max(counts, key=lambda it: (counts[it], it))
    source = os.path.join(run, "snapshots", f"model_{best:07d}.h5")
    tmp = os.path.join(run, "model_selected.h5.tmp")
    with open(source, "rb") as f, open(tmp, "wb") as g:
        g.write(f.read())
    write_if_changed(os.path.join(run, "select.json"),
                     json.dumps({"iteration": best, "successes": counts[best],
                                 "held_out_successes": {str(k): v for k, v in sorted(counts.items())}},
                                indent=1) + "\n")
    os.replace(tmp, os.path.join(run, "model_selected.h5"))


# ------------------------------------------------------------------------------------------------------
# The table


def wilson(k, n, z=1.959963984540054):
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))


def rate(trials):
    k, n = sum(1 for t in trials if t["success"]), len(trials)
    lo, hi = wilson(k, n)
    return {"successes": k, "trials": n, "rate": k / n if n else None, "wilson95": [lo, hi]}


def fmt_rate(r):
    if not r["trials"]:
        return "-"
    return f"{100 * r['rate']:.0f}% [{100 * r['wilson95'][0]:.0f}-{100 * r['wilson95'][1]:.0f}] ({r['successes']}/{r['trials']})"


def at_rest(t):
    """A failure that came to rest: the pen on the paper and still for more than half the commanded time, and
    less than half the letter drawn (a slow, stick-slip letter is still for long spells too, but gets on)."""
    d = t.get("diagnostics")
    return (not t["success"] and d is not None and d["rest_pen_down_s"] > 0.5 * t["commanded_time_s"] and
            d["progress_end"] < 0.5)


def summarise_trials(trials):
    grid = [t for t in trials if t["kind"] != "extrapolated"]
    s = {"grid": rate(grid), "extrapolated": rate([t for t in trials if t["kind"] == "extrapolated"]),
         "letters": {L: rate([t for t in trials if t["task"] == L]) for L in sorted({t["task"] for t in trials})},
         "bands": {b: rate([t for t in trials if lo <= t["commanded_time_s"] <= hi]) for b, lo, hi in BANDS}}
    ok = [abs(t["relative_error"]) for t in trials if t["success"] and t["relative_error"] is not None]
    s["time_error_mean"] = sum(ok) / len(ok) if ok else None
    reasons = {}
    for t in trials:
        if not t["success"]:
            key = t["reason"] + (" (safe hold)" if t.get("safe_hold") else "")
            reasons[key] = reasons.get(key, 0) + 1
    s["failures"] = dict(sorted(reasons.items(), key=lambda kv: -kv[1]))
    diag = [t["diagnostics"] for t in trials if t.get("diagnostics")]
    if diag:
        slow = [t for t in trials if t["commanded_time_s"] >= 9 and not t["success"]]
        s["at_rest_share_slow"] = (sum(1 for t in slow if at_rest(t)) / len(slow)) if slow else None
        s["peak_force_N_max"] = max(d["peak_force_N"] for d in diag)
        prog = sorted(d["progress_at_command"] for d in diag)
        s["progress_at_command_median"] = prog[len(prog) // 2]
    return s


def read_trials(grid):
    path = os.path.join(grid, "trials.json")
    if not os.path.isfile(os.path.join(grid, "complete")):
        return None
    return load_json(path, "trials")["trials"]


def collect(study, out):
    rows, missing = [], []
    for recipe in study["recipes"]:
        for variant in study["variants"]:
            seeds, pooled, offline = [], [], []
            for r_, v, seed, run in runs(study, out):
                if r_ != recipe or v != variant:
                    continue
                trials = read_trials(os.path.join(run, "grid"))
                if trials is None:
                    missing.append(run)
                    continue
                o = os.path.join(run, "offline.json")
                off = load_json(o, "offline summary") if os.path.isfile(o) else None
                seeds.append({"seed": seed, **summarise_trials(trials), "offline": off})
                pooled += trials
                if off:
                    offline.append(off)
            if not seeds:
                continue
            row = {"recipe": recipe, "variant": variant, "seeds": seeds, "pooled": summarise_trials(pooled)}
            if offline:
                row["validation_mse"] = sum(o["normalised_mse"] for o in offline) / len(offline)
                row["copy_mse"] = offline[0]["copy_predictor"]["normalised_mse"]
                row["lead_r2"] = [sum(o["lead_r2"]["q"][j] for o in offline) / len(offline) for j in range(3)]
            rows.append(row)
    base = None
    if study["baseline"]:
        trials = read_trials(os.path.join(out, "baseline", "grid"))
        if trials is None:
            missing.append(os.path.join(out, "baseline"))
        else:
            base = summarise_trials(trials)
    demo_force, teacher = None, None
    judged = os.path.join(out, "baseline", "demos_judged.jsonl")
    if os.path.isfile(judged):
        with open(judged) as f:
            verdicts = [json.loads(line) for line in f if line.strip()]
        demo_force = max(v["peak_force_N"] for v in verdicts) if verdicts else None
        teacher = summarise_teacher(verdicts) if verdicts else None
    return rows, base, demo_force, teacher, missing


def summarise_teacher(verdicts):
    """The demonstrations' own verdicts: what imitating the teacher exactly would score, per letter and band."""
    ok = lambda vs: rate([{"success": v["success"]} for v in vs])
    reasons = {}
    for v in verdicts:
        if not v["success"]:
            reasons[v["reason"]] = reasons.get(v["reason"], 0) + 1
    return {"all": ok(verdicts),
            "letters": {L: ok([v for v in verdicts if v["task"] == L]) for L in sorted({v["task"] for v in verdicts})},
            "bands": {b: ok([v for v in verdicts if lo <= v["commanded_time_s"] <= hi]) for b, lo, hi in BANDS},
            "failures": dict(sorted(reasons.items(), key=lambda kv: -kv[1]))}


def table(study, out):
    rows, base, demo_force, teacher, missing = collect(study, out)
    letters = ["A", "B", "C"]
    lines = [f"# Study: {os.path.relpath(study['file'])}", ""]
    if study["description"]:
        lines += [study["description"], ""]
    lines += [f"Seeds {', '.join(map(str, study['seeds']))}, pooled; success of the grid's trained and untrained "
              "commands, then the extrapolated ones, then per letter and per command band over all commands "
              "(extrapolated included); Wilson 95 % intervals. A difference counts only where the intervals "
              "separate. Time error: the mean |measured - commanded| / commanded completion time of the "
              "successes.", ""]
    head = (["recipe", "variant", "grid", "extrapolated"] + [f"letter {L}" for L in letters] +
            [b for b, _, _ in BANDS] + ["time error", "per seed (grid)"])
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]

    def cells(s):
        return ([fmt_rate(s["grid"]), fmt_rate(s["extrapolated"])] +
                [fmt_rate(s["letters"].get(L, {"trials": 0})) for L in letters] +
                [fmt_rate(s["bands"][b]) for b, _, _ in BANDS] +
                [f"{100 * s['time_error_mean']:.1f}%" if s["time_error_mean"] is not None else "-"])

    for r in rows:
        per_seed = ", ".join(f"s{x['seed']}: {x['grid']['successes']}" for x in r["seeds"])
        lines.append("| " + " | ".join([r["recipe"], r["variant"]] + cells(r["pooled"]) + [per_seed]) + " |")
    if base:
        lines.append("| " + " | ".join(["baseline", "playback"] + cells(base) + ["-"]) + " |")
    if teacher:
        bands = ", ".join(f"{b} {fmt_rate(teacher['bands'][b])}" for b, _, _ in BANDS if teacher["bands"][b]["trials"])
        lines += ["", "The teacher: the demonstrations themselves, judged at their recorded commands, "
                  f"{fmt_rate(teacher['all'])}; by letter " +
                  ", ".join(f"{L} {fmt_rate(r)}" for L, r in teacher["letters"].items()) + f"; by band {bands}; "
                  "failures " + (", ".join(f"{k} {v}" for k, v in teacher["failures"].items()) or "none") +
                  ". A model that imitated them exactly would score about this."]
    lines += ["", "## Diagnostics", "",
              "Validation MSE (normalised, teacher-forced) beside the copy predictor's; R^2 of the angle lead "
              "q_p(k+1) - q_r(k) per joint; among failures at 9 s and slower, the share at rest (pen down and "
              "still for more than half the command, less than half the letter drawn); the largest pen force of any trial"
              + (f" (demonstrations: {demo_force:.2f} N)" if demo_force is not None else "") +
              "; the median progress at the command (pen-down length by onset + T over the letter's, 1 on "
              "schedule).", "",
              "| recipe | variant | validation MSE | copy MSE | lead R^2 (q1, q2, q3) | at rest, slow failures | "
              "peak force | progress at T | failures |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows + ([{"recipe": "baseline", "variant": "playback", "pooled": base}] if base else []):
        p = r["pooled"]
        lead = ", ".join(f"{x:+.2f}" for x in r["lead_r2"]) if r.get("lead_r2") else "-"
        val = f"{r['validation_mse']:.2e}" if r.get("validation_mse") is not None else "-"
        copy = f"{r['copy_mse']:.2e}" if r.get("copy_mse") is not None else "-"
        rest = f"{100 * p['at_rest_share_slow']:.0f}%" if p.get("at_rest_share_slow") is not None else "-"
        force = f"{p['peak_force_N_max']:.2f} N" if "peak_force_N_max" in p else "-"
        prog = f"{p['progress_at_command_median']:.2f}" if "progress_at_command_median" in p else "-"
        fails = ", ".join(f"{k} {v}" for k, v in p["failures"].items()) or "-"
        lines.append(f"| {r['recipe']} | {r['variant']} | {val} | {copy} | {lead} | {rest} | {force} | {prog} | "
                     f"{fails} |")
    if missing:
        lines += ["", "Not finished yet: " + ", ".join(os.path.relpath(m, out) for m in missing)]
    lines.append("")
    write_if_changed(os.path.join(out, "table.md"), "\n".join(lines))
    write_if_changed(os.path.join(out, "table.json"),
                     json.dumps({"study": study["file"], "rows": rows, "baseline": base,
                                 "demonstrations_peak_force_N": demo_force, "teacher": teacher,
                                 "missing": missing},
                                indent=1) + "\n")
    return "\n".join(lines), missing


def status(study, out):
    left = 0
    for recipe, variant, seed, run in runs(study, out):
        name = os.path.relpath(run, out)
        if os.path.isfile(os.path.join(run, "grid", "complete")):
            state = "done"
        elif os.path.isfile(os.path.join(run, "model.h5")):
            state = "grid running or left"
        elif os.path.isfile(os.path.join(run, "checkpoint_last.h5")):
            log = os.path.join(run, "log.csv")
            last = open(log).read().strip().splitlines()[-1].split(",")[0] if os.path.isfile(log) else "?"
            state = f"training, at iteration {last} of {study['recipes'][recipe]['train'].get('iterations', '?')}"
        else:
            state = "left"
        left += state != "done"
        print(f"{name}: {state}")
    return left


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("command", choices=["plan", "table", "status", "select"])
    ap.add_argument("study", help="the study file (select: a run's folder, as study.mk calls it)")
    ap.add_argument("--out", help="the study's folder (plan, table, status)")
    ap.add_argument("--bin", default="build/apps", help="folder of the tempo tools (plan)")
    a = ap.parse_args()
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # quietly, into `| head`
    try:
        if a.command == "select":
            select(a.study)
            return 0
        if not a.out:
            ap.error("--out is required")
        study = load_study(a.study)
        if a.command == "plan":
            print(plan(study, a.out, a.bin))
        elif a.command == "table":
            text, missing = table(study, os.path.abspath(a.out))
            print(text)
            return 1 if missing else 0
        else:
            return 1 if status(study, os.path.abspath(a.out)) else 0
    except StudyError as e:
        print(f"study.py: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
