#!/usr/bin/env bash
# End-to-end check of the trial grid of tempo-evaluate on a tiny trained model: the outputs of one run (trials,
# summary, tables, completion errors, the kept rollouts), the same grid in two shards merged to the same
# results, and bad input that gives one clear line, the documented exit code and no results.
#   usage: test_tempo_evaluate.sh BIN_DIR PYTHON
set -u
bin=$1
py=$2
source "$(dirname "$0")/common.sh"

"$bin/tempo-evaluate" --help | grep -q -- "--shard" || fail "tempo-evaluate --help"

tiny_model "$bin"
model=$tmp/run/model.h5

# The grid: A and C x 2, 3 s, extrapolation at 4 s, 2 trials: 12 trials, 8 of them on the grid.
cat > "$tmp/tiny_eval.json" <<'JSON'
{"tasks": ["A", "C"], "completion_times_s": [2, 3], "extrapolation_times_s": [4], "trials": 2}
JSON
"$bin/tempo-evaluate" --config "$tmp/tiny_eval.json" --model "$model" --out "$tmp/whole" --quiet > "$tmp/whole.out" \
  || fail "tempo-evaluate exited non-zero"
"$py" - "$tmp" <<'PY' || fail "the outputs of tempo-evaluate do not parse or hold insane values"
import csv, json, os, sys, h5py
tmp = sys.argv[1]
d = f"{tmp}/whole"
t = json.load(open(f"{d}/trials.json"))
assert t["shard"] == "complete" and len(t["models"]) == 1, t.keys()
m = t["models"][0]
assert m["label"] == "SI-TL" and m["variant"] == "SI-TL" and len(m["sha256"]) == 64, m
trials = t["trials"]
assert len(trials) == 12, len(trials)
assert [x["index"] for x in trials] == list(range(12)), [x["index"] for x in trials]
expected = [(task, time, k) for task in "AC" for time in (2, 3, 4) for k in (0, 1)]
assert [(x["task"], x["commanded_time_s"], x["trial"]) for x in trials] == expected, trials
trained = m["trained_times"]
for x in trials:
    kind = "extrapolated" if x["commanded_time_s"] == 4 else "trained" if x["commanded_time_s"] in trained.get(x["task"], []) else "untrained"
    assert x["kind"] == kind, (x, trained)
    assert x["model"] == "SI-TL" and isinstance(x["success"], bool) and x["reason"], x
    assert 0.9 <= x["perturbation"]["friction_scale"] <= 1.1, x
# The same condition meets the same perturbation in every run; trials of it differ.
assert trials[0]["perturbation"] != trials[1]["perturbation"]
s = json.load(open(f"{d}/summary.json"))
sm = s["models"][0]
assert sm["label"] == "SI-TL" and sm["grid_trials"] == 8 and sm["extrapolation_trials"] == 4, sm
assert len(sm["cells"]) == 6 and all(c["trials"] == 2 for c in sm["cells"]), sm["cells"]
assert sm["grid_successes"] == sum(c["successes"] for c in sm["cells"] if c["kind"] != "extrapolated"), sm
assert sm["grid_successes"] == sum(x["success"] for x in trials if x["kind"] != "extrapolated"), sm
md = open(f"{d}/table.md").read()
assert "| model | task | 2 s | 3 s | 4 s (extrapolated) | success [Wilson 95 %] |" in md, md
assert "| SI-TL | A |" in md and "| SI-TL | C |" in md, md
rows = list(csv.reader(open(f"{d}/table.csv")))
assert len(rows) == 3, rows  # a header and a row per task
assert rows[0] == ["model", "task", "2 s", "3 s", "4 s (extrapolated)", "success", "success_low", "success_high"], rows
lo, hi = sm["grid_success_wilson95"]
assert 0 <= lo <= sm["grid_success_rate"] <= hi <= 1, sm
assert [r[:2] for r in rows[1:]] == [["SI-TL", "A"], ["SI-TL", "C"]], rows
assert open(f"{d}/completion.md").read().startswith("| model | task |")
assert "| SI-TL | A |" in open(f"{tmp}/whole.out").read()
kept = sorted(os.listdir(f"{d}/rollouts/SI-TL"))
assert kept == ["A_2s.h5", "A_3s.h5", "A_4s.h5", "C_2s.h5", "C_3s.h5", "C_4s.h5"], kept
with h5py.File(f"{d}/rollouts/SI-TL/A_2s.h5") as f:
    assert f.attrs["tempo_kind"] == "recording" and f.attrs["source"] == "rollout", dict(f.attrs)
    assert list(f["data"]) == ["demo_0"], list(f["data"])
    g = f["data/demo_0"]
    assert g.attrs["task"] == "A" and g.attrs["commanded_time_s"] == 2.0, dict(g.attrs)
    made = json.loads(f.attrs["config"])
    assert made["tool"] == "tempo-evaluate" and made["trial"] == trials[0], made
PY

# The same grid in two shards, merged.
for k in 0 1; do
  "$bin/tempo-evaluate" --config "$tmp/tiny_eval.json" --model "$model" --out "$tmp/part$k" --shard "$k/2" --quiet \
    > /dev/null || fail "tempo-evaluate --shard $k/2 exited non-zero"
done
"$bin/tempo-evaluate" merge --out "$tmp/merged" "$tmp/part0" "$tmp/part1" > /dev/null || fail "tempo-evaluate merge exited non-zero"
"$py" - "$tmp" <<'PY' || fail "the merged shards differ from the run in one piece"
import json, os, sys
tmp = sys.argv[1]
for k in (0, 1):
    p = json.load(open(f"{tmp}/part{k}/trials.json"))
    assert p["shard"] == f"{k}/2" and [x["index"] for x in p["trials"]] == list(range(k, 12, 2)), p["trials"]
    assert not os.path.exists(f"{tmp}/part{k}/summary.json"), "a shard wrote a summary"
whole, merged = (json.load(open(f"{tmp}/{d}/trials.json")) for d in ("whole", "merged"))
assert merged["shard"] == "complete" and merged["config"] == whole["config"] and merged["models"] == whole["models"]
assert merged["trials"] == whole["trials"], "the merged trials differ"
sw, sm = (json.load(open(f"{tmp}/{d}/summary.json")) for d in ("whole", "merged"))
assert sm["config"] == sw["config"]
assert len(sm["models"]) == len(sw["models"]) == 1
keys = ("label", "variant", "cells", "grid_successes", "grid_trials", "grid_success_rate", "grid_success_wilson95",
        "extrapolation_success_wilson95", "extrapolation_successes",
        "extrapolation_trials", "by_kind", "completion_time")
for a, b in zip(sm["models"], sw["models"]):
    for key in keys:
        assert a[key] == b[key], (key, a[key], b[key])
for f in ("table.md", "table.csv", "completion.md"):
    assert open(f"{tmp}/merged/{f}").read() == open(f"{tmp}/whole/{f}").read(), f
assert sorted(os.listdir(f"{tmp}/merged/rollouts/SI-TL")) == sorted(os.listdir(f"{tmp}/whole/rollouts/SI-TL"))
PY


expect_error 2 "--shard: expected K/N with 0 <= K < N, got '2/2' (see tempo-evaluate --help)" "$tmp/bad_shard" -- \
  "$bin/tempo-evaluate" --config "$tmp/tiny_eval.json" --model "$model" --out "$tmp/bad_shard" --shard 2/2 --quiet
# A part of another grid: the second shard's trials.json with another seed.
mkdir -p "$tmp/other"
"$py" - "$tmp/part1/trials.json" "$tmp/other/trials.json" <<'PY' || fail "could not write the other part"
import json, sys
j = json.load(open(sys.argv[1]))
j["config"]["seed"] = 2
json.dump(j, open(sys.argv[2], "w"))
PY
expect_error 4 "other/trials.json: /config: another grid than" "$tmp/bad_merge" -- \
  "$bin/tempo-evaluate" merge --out "$tmp/bad_merge" "$tmp/part0" "$tmp/other"
# A part made with other named files (here: another robot file's sha256).
"$py" - "$tmp/part1/trials.json" "$tmp/other/trials.json" <<'PY' || fail "could not write the other part"
import json, sys
j = json.load(open(sys.argv[1]))
j["inputs"]["files"]["robots/touch.json"] = "0" * 64
json.dump(j, open(sys.argv[2], "w"))
PY
expect_error 4 "other/trials.json: /inputs: made with other run, record, sim, robot or letter files" "$tmp/bad_merge" -- \
  "$bin/tempo-evaluate" merge --out "$tmp/bad_merge" "$tmp/part0" "$tmp/other"
expect_error 4 "trial 1 of 12 is missing" "$tmp/bad_merge" -- \
  "$bin/tempo-evaluate" merge --out "$tmp/bad_merge" "$tmp/part0"
# A run of the whole grid is the one part of a 1-way split (make reproduce JOBS=1).
"$bin/tempo-evaluate" merge --out "$tmp/merged_one" "$tmp/whole" > /dev/null || fail "merge of one whole run exited non-zero"
cmp -s "$tmp/merged_one/summary.json" "$tmp/whole/summary.json" || fail "merge of one whole run differs from it"
# The same shard twice, a shard of another split, an unfinished shard: each named, before any trial counts.
expect_error 4 "part0/trials.json: /shard: shard 0/2 again" "$tmp/bad_merge" -- \
  "$bin/tempo-evaluate" merge --out "$tmp/bad_merge" "$tmp/part0" "$tmp/part0"
mkdir -p "$tmp/split3" "$tmp/unfinished"
"$py" - "$tmp/part1/trials.json" "$tmp/split3/trials.json" "$tmp/unfinished/trials.json" <<'PY' || fail "could not write the parts"
import json, sys
j = json.load(open(sys.argv[1]))
json.dump(dict(j, shard="1/3"), open(sys.argv[2], "w"))
json.dump(dict(j, shard="1/2 (partial)"), open(sys.argv[3], "w"))
PY
expect_error 4 "split3/trials.json: /shard: shard 1/3 of a 3-way split, but" "$tmp/bad_merge" -- \
  "$bin/tempo-evaluate" merge --out "$tmp/bad_merge" "$tmp/part0" "$tmp/split3"
expect_error 4 "unfinished/trials.json: /shard: holds the unfinished shard '1/2 (partial)'" "$tmp/bad_merge" -- \
  "$bin/tempo-evaluate" merge --out "$tmp/bad_merge" "$tmp/part0" "$tmp/unfinished"
expect_error 4 "dataset.h5: /tempo_kind: expected a tempo model file" "$tmp/bad_model" -- \
  "$bin/tempo-evaluate" --model "$tmp/dataset.h5" --out "$tmp/bad_model" --quiet
# A grid task the model (A and C) or the baseline's demonstrations lack fails before the first trial.
echo '{"tasks": ["A", "B"], "completion_times_s": [2], "extrapolation_times_s": [], "trials": 1}' > "$tmp/ab_eval.json"
expect_error 4 "model.h5: /trained_times: the model was not trained for task 'B'" "$tmp/bad_model" -- \
  "$bin/tempo-evaluate" --config "$tmp/ab_eval.json" --model "$model" --out "$tmp/bad_model" --quiet
expect_error 4 "demos.h5: /data: no demonstration of task 'B' for the baseline" "$tmp/bad_model" -- \
  "$bin/tempo-evaluate" --config "$tmp/ab_eval.json" --baseline "$tmp/demos.h5" --out "$tmp/bad_model" --quiet
# A rerun into the same folder keeps the finished trials (a killed run resumes); another grid is refused.
cp "$tmp/whole/trials.json" "$tmp/trials.before"
"$py" - "$tmp/whole/trials.json" <<'PY' || fail "could not mark a kept trial"
import json, sys
j = json.load(open(sys.argv[1]))
j["trials"][0]["detail"] = "kept"
j["trials"] = j["trials"][:7]
j["shard"] = "complete (partial)"
json.dump(j, open(sys.argv[1], "w"))
PY
"$bin/tempo-evaluate" --config "$tmp/tiny_eval.json" --model "$model" --out "$tmp/whole" --quiet > /dev/null \
  || fail "the resumed evaluation exited non-zero"
"$py" - "$tmp/trials.before" "$tmp/whole/trials.json" <<'PY' || fail "the resumed evaluation differs from the whole one"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
assert b["shard"] == "complete" and len(b["trials"]) == len(a["trials"]) == 12
assert b["trials"][0]["detail"] == "kept", "a finished trial was run again"
b["trials"][0]["detail"] = a["trials"][0]["detail"]
assert a["trials"] == b["trials"]
PY
echo '{"tasks": ["A"], "completion_times_s": [2], "extrapolation_times_s": [], "trials": 1}' > "$tmp/other_eval.json"
"$bin/tempo-evaluate" --config "$tmp/other_eval.json" --model "$model" --out "$tmp/whole" --quiet > /dev/null 2> "$tmp/err"
[ $? -eq 4 ] && grep -q "holds the trials of another grid" "$tmp/err" || fail "another grid into the same folder: $(cat "$tmp/err")"
# The run config the grid names is edited between a run and its resume: the config as written is the same,
# but the trials would mix two safety settings, so the resume is refused.
cp data/configs/run.json "$tmp/run_edit.json"
echo "{\"run\": \"$tmp/run_edit.json\", \"tasks\": [\"A\"], \"completion_times_s\": [2], \"extrapolation_times_s\": [], \"trials\": 1}" \
  > "$tmp/edit_eval.json"
"$bin/tempo-evaluate" --config "$tmp/edit_eval.json" --model "$model" --out "$tmp/edited" --quiet > /dev/null \
  || fail "tempo-evaluate with a run config file exited non-zero"
"$py" - "$tmp/run_edit.json" <<'PY' || fail "could not edit the run config"
import json, sys
j = json.load(open(sys.argv[1]))
j.setdefault("safety", {})["output_margin"] = 0.25
json.dump(j, open(sys.argv[1], "w"))
PY
"$bin/tempo-evaluate" --config "$tmp/edit_eval.json" --model "$model" --out "$tmp/edited" --quiet > /dev/null 2> "$tmp/err"
[ $? -eq 4 ] && grep -q "trials.json: /inputs: --out holds trials made with other run, record" "$tmp/err" \
  || fail "a resume after the run config was edited: $(cat "$tmp/err")"

# `tempo-evaluate judge`: one verdict per group of demonstrations and of a grid's rollouts; --task and --time
# override the groups' own; a missing file, a non-recording and a group without a known task are exit 4.
"$bin/tempo-evaluate" judge "$tmp/demos.h5" "$tmp/whole/rollouts/SI-TL/A_2s.h5" > "$tmp/judged.jsonl" 2> "$tmp/err" \
  || fail "tempo-evaluate judge exited non-zero: $(cat "$tmp/err")"
grep -q "^tempo-evaluate judge: [0-9]* of 5 pass$" "$tmp/err" || fail "tempo-evaluate judge count: $(cat "$tmp/err")"
"$bin/tempo-evaluate" judge --task C --time 7 "$tmp/demos.h5" > "$tmp/judged_c.jsonl" 2> /dev/null \
  || fail "tempo-evaluate judge --task C exited non-zero"
"$py" - "$tmp" <<'PY' || fail "tempo-evaluate judge's verdicts"
import json, sys
tmp = sys.argv[1]
v = [json.loads(line) for line in open(f"{tmp}/judged.jsonl")]
assert [x["group"] for x in v] == ["demo_0", "demo_1", "demo_2", "demo_3", "demo_0"], v
assert all(x["success"] for x in v[:4]), v  # tiny_model's demonstrations (A at 3 s, C at 2 s) pass
assert v[0]["task"] == "A" and v[0]["commanded_time_s"] == 3 and v[0]["source"] == "simulation", v[0]
assert v[4]["source"] == "rollout" and v[4]["file"].endswith("A_2s.h5"), v[4]
trial = json.load(open(f"{tmp}/whole/trials.json"))["trials"][0]
assert (v[4]["success"], v[4]["reason"]) == (trial["success"], trial["reason"]), (v[4], trial)
c = [json.loads(line) for line in open(f"{tmp}/judged_c.jsonl")]
assert all(x["task"] == "C" and x["commanded_time_s"] == 7 for x in c), c
a_as_c = [x for x, y in zip(c, v) if y["task"] == "A"]
assert a_as_c and not any(x["success"] for x in a_as_c), a_as_c  # an A is no C
PY
expect_error 4 "$tmp/none.h5: no such file" "$tmp/none.out" -- "$bin/tempo-evaluate" judge "$tmp/none.h5"
expect_error 4 "dataset.h5: /tempo_kind: expected a tempo recording" "$tmp/none.out" -- \
  "$bin/tempo-evaluate" judge "$tmp/dataset.h5"
cp "$tmp/demos.h5" "$tmp/no_task.h5"
"$py" -c "import h5py, sys; del h5py.File(sys.argv[1], 'a')['data/demo_1'].attrs['task']" "$tmp/no_task.h5"
expect_error 4 "no_task.h5: /data/demo_1/task" "$tmp/none.out" -- "$bin/tempo-evaluate" judge "$tmp/no_task.h5"
"$py" -c "import h5py, sys; h5py.File(sys.argv[1], 'a')['data/demo_1'].attrs['task'] = 'Q'" "$tmp/no_task.h5"
expect_error 4 "no_task.h5: /data/demo_1/task: expected a letter the judge has a template for" "$tmp/none.out" -- \
  "$bin/tempo-evaluate" judge "$tmp/no_task.h5"
expect_error 2 "--time: Value -1 not in range" "$tmp/none.out" -- "$bin/tempo-evaluate" judge --time -1 "$tmp/demos.h5"
echo "ok"
