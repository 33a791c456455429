#!/usr/bin/env bash
# A tiny study end to end (scripts/study.py, `make study`): five recipes (one with playbacks, under a run config of its own, added to its
# data, one with prepare keys of its own: a model rate scaled with the command, one with the model chosen
# among snapshots, one with two rounds of the grid recorded with a model in the loop) x one variant x two seeds, each
# trained, judged offline and on a small grid, the baseline beside them; the table agrees with the trials;
# a rerun has nothing to do; a recipe whose keys change is trained again and the others are not; an
# unfinished study says what is missing; bad study files give one line naming the file and the field.
#   usage: test_study.sh BIN_DIR PYTHON SOURCE_DIR
set -u
bin=$1
py=$2
src=$3
source "$(dirname "$0")/common.sh"
study="$src/scripts/study.py"

cat > "$tmp/record.json" <<'JSON'
{"grid": [{"task": "A", "completion_times_s": [3.0]}, {"task": "C", "completion_times_s": [2.0]}], "repetitions": 2, "seed": 3}
JSON
echo '{"phase_offsets": 2}' > "$tmp/prepare.json"
echo '{"layers": 2, "hidden": 8, "iterations": 10, "batch_size": 4, "validation_every": 5, "checkpoint_every": 5, "threads": 1}' \
  > "$tmp/train.json"
echo '{"tasks": ["A", "C"], "completion_times_s": [2, 3], "extrapolation_times_s": [4], "trials": 1, "keep_rollouts": false}' \
  > "$tmp/evaluate.json"
echo '{"tasks": ["A", "C"], "completion_times_s": [2, 3], "extrapolation_times_s": [], "trials": 2, "seed": 7, "keep_rollouts": false}' \
  > "$tmp/evaluate-select.json"
tiny_model "$bin"  # $tmp/run/model.h5: the model in the loop of the corrected recipe
echo '{"replica_gains": {"kp": 242, "kd": 44}}' > "$tmp/run-stiff.json"  # the played recipe's playbacks run under it
write_study() {  # write_study NOISE
  cat > "$tmp/study.json" <<JSON
{"description": "tiny", "record": "record.json", "prepare": "prepare.json", "evaluate": "evaluate.json",
 "train": "train.json", "variants": ["SI-TL"], "seeds": [1, 2],
 "recipes": {"plain": {}, "noisy": {"train": {"input_noise": $1}, "prepare": {"rate_reference_s": 3}},
             "played": {"playback": {"times_s": [2, 3], "per_time": 2, "run": "run-stiff.json"}},
             "chosen": {"train": {"snapshot_every": 5}, "select": {"evaluate": "evaluate-select.json"}},
             "corrected": {"correct": [{"model": "run/model.h5"}, {"model": "run/model.h5", "share": 0.5, "seed": 8}]}}}
JSON
}
write_study 0.1
out=$tmp/out
mk=$("$py" "$study" plan "$tmp/study.json" --out "$out" --bin "$bin") || fail "plan"
[ "$mk" = "$out/study.mk" ] || fail "plan printed $mk"
make -s -f "$mk" -j 2 > "$tmp/make.log" 2>&1 || fail "the study's make: $(tail -5 "$tmp/make.log")"
"$py" "$study" table "$tmp/study.json" --out "$out" > "$tmp/table.out" || fail "table exited non-zero"
"$py" "$study" status "$tmp/study.json" --out "$out" > "$tmp/status.out" || fail "status of a finished study"
[ "$(grep -c ': done$' "$tmp/status.out")" -eq 10 ] || fail "status: $(cat "$tmp/status.out")"

"$py" - "$out" <<'PY' || fail "the table does not agree with the trials"
import json, sys
out = sys.argv[1]
t = json.load(open(f"{out}/table.json"))
assert not t["missing"], t["missing"]
rows = {(r["recipe"], r["variant"]): r for r in t["rows"]}
assert set(rows) == {("plain", "SI-TL"), ("noisy", "SI-TL"), ("played", "SI-TL"), ("chosen", "SI-TL"),
                     ("corrected", "SI-TL")}, rows.keys()
for (recipe, variant), r in rows.items():
    seeds = [s["seed"] for s in r["seeds"]]
    assert seeds == [1, 2], seeds
    ok = grid = ext = 0
    for s in (1, 2):
        trials = json.load(open(f"{out}/runs/{recipe}/{variant}-s{s}/grid/trials.json"))["trials"]
        assert len(trials) == 6 and all("diagnostics" in x for x in trials), trials[0]
        grid += sum(1 for x in trials if x["kind"] != "extrapolated")
        ext += sum(1 for x in trials if x["kind"] == "extrapolated")
        ok += sum(1 for x in trials if x["success"] and x["kind"] != "extrapolated")
    p = r["pooled"]
    assert p["grid"]["trials"] == grid == 8 and p["extrapolated"]["trials"] == ext == 4, p
    assert p["grid"]["successes"] == ok, (p["grid"], ok)
    lo, hi = p["grid"]["wilson95"]
    assert 0 <= lo <= p["grid"]["rate"] <= hi <= 1, p["grid"]
    assert r["copy_mse"] > 0 and len(r["lead_r2"]) == 3, r
    assert sum(p["failures"].values()) == 12 - ok - sum(1 for s in (1, 2) for x in json.load(open(
        f"{out}/runs/{recipe}/{variant}-s{s}/grid/trials.json"))["trials"] if x["success"] and x["kind"] == "extrapolated")
assert t["baseline"]["grid"]["trials"] == 4, t["baseline"]
assert t["demonstrations_peak_force_N"] > 0.1, t["demonstrations_peak_force_N"]
# The played recipe trains on the demonstrations and the playbacks the judge passed, the others on the
# demonstrations alone.
import glob, h5py
(plain_dir,) = glob.glob(f"{out}/data/*/plain/dataset.h5")
(played_dir,) = glob.glob(f"{out}/data/*/playback-*/dataset.h5")
# The noisy recipe's prepare keys give it a dataset of its own, at the scaled rate, and its models that rate.
(scaled_dir,) = glob.glob(f"{out}/data/*/prepare-*/dataset.h5")
assert h5py.File(scaled_dir, "r").attrs["rate_reference_s"] == 3.0
assert h5py.File(plain_dir, "r").attrs["rate_reference_s"] == 0.0
assert h5py.File(f"{out}/runs/noisy/SI-TL-s1/model.h5", "r").attrs["rate_reference_s"] == 3.0
n = lambda p: len(h5py.File(p, "r")["sequences"]["length"])
played = json.load(open(played_dir.replace("dataset.h5", "playback.json")))
assert played["passed"] > 0 and n(played_dir) > n(plain_dir), (played, n(played_dir), n(plain_dir))
# playback.run: the playbacks ran under the recipe's run config, and their recording says so.
made = json.loads(h5py.File(played_dir.replace("dataset.h5", "playbacks.h5"), "r").attrs["config"])
assert made["config_file"].endswith("/run-stiff.json") and made["config"]["replica_gains"]["kp"] == 242, made
# The corrected recipe trains on the demonstrations and both rounds of the grid recorded with the model in the
# loop (every demonstration kept: three times the plain dataset's sequences).
(corrected_dir,) = glob.glob(f"{out}/data/*/correct-*/dataset.h5")
for k, share in ((0, 1.0), (1, 0.5)):
    c = json.load(open(corrected_dir.replace("dataset.h5", f"corrected-{k}.json")))
    assert c["recorded"] == 4 and c["share"] == share, c
assert n(corrected_dir) == 3 * n(plain_dir), (n(corrected_dir), n(plain_dir))
# The copy predictor's MSE, computed here from the dataset: angles and velocities copied, torques mirrored,
# on the validation split, in the normalised units of the targets.
import numpy as np
ds = h5py.File(plain_dir, "r")
norm, seq = ds["normalisation"].attrs, ds["sequences"]
lo, hi = norm["range"]
scale = lambda v, f: lo + (hi - lo) * (v - norm["target_min"][f]) / (norm["target_max"][f] - norm["target_min"][f])
x, y = seq["inputs"][()], seq["targets"][()]
rows = np.concatenate([np.arange(o, o + n) for o, n, v in zip(seq["offset"], seq["length"], seq["validation"]) if v])
copy = np.concatenate([x[rows, :6], -x[rows, 6:]], axis=1)
expected = np.mean([(scale(copy[:, f], f) - scale(y[rows, f], f)) ** 2 for f in range(9)])
off = json.load(open(f"{out}/runs/plain/SI-TL-s1/offline.json"))
assert abs(off["copy_predictor"]["normalised_mse"] - expected) < 1e-9 * max(1, expected), (off, expected)
assert all(r2 <= 1 for r2 in off["lead_r2"]["q"]), off
# The chosen recipe's model: the snapshot (iterations 5 and 10) with the most successes on its held-out grid
# (the later on a tie), and that model is the one its grid judged.
for s in (1, 2):
    run = f"{out}/runs/chosen/SI-TL-s{s}"
    sel = json.load(open(f"{run}/select.json"))
    counts = {}
    for it in (5, 10):
        trials = json.load(open(f"{run}/select/{it:07d}/trials.json"))["trials"]
        assert len(trials) == 8, len(trials)  # the held-out grid's own size: 2 tasks x 2 commands x 2 trials
        counts[it] = sum(1 for x in trials if x["success"])
    assert sel["held_out_successes"] == {str(k): v for k, v in counts.items()}, (sel, counts)
    assert sel["iteration"] == max(counts, key=lambda it: (counts[it], it)), (sel, counts)
    chosen = open(f"{run}/snapshots/model_{sel['iteration']:07d}.h5", "rb").read()
    assert open(f"{run}/model_selected.h5", "rb").read() == chosen
    assert open(f"{run}/snapshots/model_0000010.h5", "rb").read() != open(f"{run}/snapshots/model_0000005.h5", "rb").read()
    grid = json.load(open(f"{run}/grid/trials.json"))
    assert "model_selected.h5" in json.dumps(grid["models"]), grid["models"]
md = open(f"{out}/table.md").read()
assert "| plain | SI-TL |" in md and "| noisy | SI-TL |" in md and "| baseline | playback |" in md, md
PY

# Nothing left to do on a rerun; another noise level trains the noisy recipe again, and only it.
"$py" "$study" plan "$tmp/study.json" --out "$out" --bin "$bin" > /dev/null || fail "plan again"
make -q -f "$mk" || fail "a finished study is not up to date"
before=$(stat -c %Y "$out/runs/plain/SI-TL-s1/model.h5")
sleep 1
write_study 0.2
"$py" "$study" plan "$tmp/study.json" --out "$out" --bin "$bin" > /dev/null || fail "plan with a changed recipe"
make -q -f "$mk" && fail "a changed recipe left the study up to date"
make -s -f "$mk" -j 2 > "$tmp/make2.log" 2>&1 || fail "the changed study's make: $(tail -5 "$tmp/make2.log")"
[ "$(stat -c %Y "$out/runs/plain/SI-TL-s1/model.h5")" = "$before" ] || fail "the unchanged recipe was trained again"
grep -q '"input_noise": 0.2' "$out/configs/noisy-s1.json" || fail "the noisy recipe's config"
"$py" - "$out" <<'PY' || fail "the retrained recipe's model is not of its new config"
import json, sys, h5py
f = h5py.File(f"{sys.argv[1]}/runs/noisy/SI-TL-s1/model.h5", "r")
config = f.attrs["config"]
config = json.loads(config.decode() if isinstance(config, bytes) else config)
assert config["config"]["input_noise"] == 0.2, config
PY

# An unfinished study: the table says what is missing and exits 1; status names it.
rm "$out/runs/plain/SI-TL-s2/grid/complete"
"$py" "$study" table "$tmp/study.json" --out "$out" > "$tmp/table2.out" && fail "table of an unfinished study exited 0"
grep -q "Not finished yet: runs/plain/SI-TL-s2" "$tmp/table2.out" || fail "missing run not named: $(tail -2 "$tmp/table2.out")"
"$py" "$study" status "$tmp/study.json" --out "$out" > "$tmp/status2.out" && fail "status of an unfinished study exited 0"
grep -q "runs/plain/SI-TL-s2: grid running or left" "$tmp/status2.out" || fail "status of an unfinished run"

# Bad study files: one line, exit 2, naming the file and the field.
bad() {  # bad PATTERN JSON
  echo "$2" > "$tmp/bad.json"
  expect_error 2 "$1" "$tmp/bad_out" -- "$py" "$study" plan "$tmp/bad.json" --out "$tmp/bad_out"
}
base='"record": "record.json", "prepare": "prepare.json", "evaluate": "evaluate.json", "train": "train.json"'
bad "bad.json: recipes: expected an object" "{$base}"
bad "bad.json: colour: unknown key" "{$base, \"colour\": 1, \"recipes\": {\"a\": {}}}"
bad "bad.json: recipes/a/train/seed: set by the study" "{$base, \"recipes\": {\"a\": {\"train\": {\"seed\": 3}}}}"
bad "bad.json: variants: expected a list of" "{$base, \"variants\": [\"XX\"], \"recipes\": {\"a\": {}}}"
bad "bad.json: seeds: expected a list of integers" "{$base, \"seeds\": [1.5], \"recipes\": {\"a\": {}}}"
bad "bad.json: record: no such file" '{"record": "nowhere.json", "recipes": {"a": {}}}'
bad "bad.json: recipes/A B: a recipe's name" "{$base, \"recipes\": {\"A B\": {}}}"
bad "bad.json: recipes/a/train/snapshot_every: select needs snapshots" \
  "{$base, \"recipes\": {\"a\": {\"select\": {\"evaluate\": \"evaluate.json\"}}}}"
bad "bad.json: recipes/a/select: expected" "{$base, \"recipes\": {\"a\": {\"select\": \"evaluate.json\"}}}"
bad "bad.json: recipes/a/correct/share: expected a number in" \
  "{$base, \"recipes\": {\"a\": {\"correct\": {\"model\": \"run/model.h5\", \"share\": 2}}}}"
bad "bad.json: recipes/a/correct/1/model: no such file" \
  "{$base, \"recipes\": {\"a\": {\"correct\": [{\"model\": \"run/model.h5\"}, {\"model\": \"none.h5\"}]}}}"
bad "bad.json: recipes/a/playback/run: no such file" \
  "{$base, \"recipes\": {\"a\": {\"playback\": {\"times_s\": [2], \"run\": \"none.json\"}}}}"
bad "bad.json: line 2: not JSON" "{"
echo "study: ok"
