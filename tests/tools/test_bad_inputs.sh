#!/usr/bin/env bash
# Bad input for every tool, as a table: each case gives one line on stderr naming the file, the field and the
# value, the documented exit code (lib/core/error.h, docs/reference.md "Exit codes") and writes nothing. Cases
# the tool tests already hold (test_tempo_*.sh) are not repeated here; every bad config of tests/bad_configs,
# checked against the loaders in test_configs.cpp, is run here through its tool.
#   usage: test_bad_inputs.sh BIN_DIR PYTHON SOURCE_DIR
set -u
bin=$1
py=$2
src=$3
source "$(dirname "$0")/common.sh"

tiny_model "$bin"
demos=$tmp/demos.h5 dataset=$tmp/dataset.h5 model=$tmp/run/model.h5
mkdir -p "$tmp/bad"
b=$tmp/bad

# Broken copies of the good files, one fault each.
: > "$b/empty.h5"
echo '{"not": "hdf5"}' > "$b/text.h5"
head -c 3000 "$demos" > "$b/truncated_demos.h5"
head -c 3000 "$dataset" > "$b/truncated_dataset.h5"
head -c 3000 "$model" > "$b/truncated_model.h5"
"$py" - "$demos" "$dataset" "$model" "$b" <<'PY' || fail "could not write the broken files"
import shutil, sys, h5py, numpy as np
demos, dataset, model, b = sys.argv[1:5]
def broken(src, name, edit):
    shutil.copy(src, f"{b}/{name}.h5")
    with h5py.File(f"{b}/{name}.h5", "r+") as f:
        edit(f)
def replace(f, path, value):
    del f[path]
    f[path] = value
g = "data/demo_1"
broken(demos, "rec_v9", lambda f: f.attrs.__setitem__("tempo_schema_version", 9))
broken(demos, "rec_no_kind", lambda f: f.attrs.__delitem__("tempo_kind"))
broken(demos, "rec_no_q", lambda f: f.__delitem__(f"{g}/replica/q_rad"))
broken(demos, "rec_q4", lambda f: replace(f, f"{g}/replica/q_rad", np.zeros((f[f"{g}/t_s"].shape[0], 4))))
broken(demos, "rec_short", lambda f: replace(f, f"{g}/primary/tau_res_Nm", f[f"{g}/primary/tau_res_Nm"][:-5]))
def set_value(path, row, col, value):
    def edit(f):
        d = f[path][()]
        if d.ndim == 1:
            d[row] = value
        else:
            d[row, col] = value
        replace(f, path, d)
    return edit
broken(demos, "rec_nan", set_value(f"{g}/replica/dq_radps", 10, 1, np.nan))
broken(demos, "rec_inf", set_value(f"{g}/primary/tau_ref_Nm", 20, 2, np.inf))
def backwards(f):
    t = f[f"{g}/t_s"][()]
    t[200] = t[150]
    replace(f, f"{g}/t_s", t)
broken(demos, "rec_backwards", backwards)
broken(demos, "rec_no_demos", lambda f: [f["data"].__delitem__(n) for n in list(f["data"])])
broken(demos, "rec_rate0", lambda f: f.attrs.__setitem__("rate_hz", 0))
broken(demos, "rec_time0", lambda f: f[g].attrs.__setitem__("commanded_time_s", -3.0))
broken(demos, "rec_task_d", lambda f: f[g].attrs.__setitem__("task", "D"))
broken(demos, "rec_task_int", lambda f: f[g].attrs.__setitem__("task", 7))

broken(dataset, "ds_v2", lambda f: f.attrs.__setitem__("tempo_schema_version", 2))
broken(dataset, "ds_no_targets", lambda f: f.__delitem__("sequences/targets"))
broken(dataset, "ds_targets8", lambda f: replace(f, "sequences/targets", f["sequences/targets"][:, :8]))
broken(dataset, "ds_nan", set_value("sequences/inputs", 5, 3, np.nan))
broken(dataset, "ds_rate0", lambda f: f.attrs.__setitem__("model_hz", 0))
broken(dataset, "ds_rate40", lambda f: f.attrs.__setitem__("model_hz", 40))
broken(dataset, "ds_length", set_value("sequences/length", 0, 0, 10**6))
broken(dataset, "ds_no_validation", lambda f: replace(f, "sequences/validation", np.zeros_like(f["sequences/validation"][()])))
broken(dataset, "ds_min_short", lambda f: f["normalisation"].attrs.__setitem__("input_min", [0.0] * 8))
def invert(key_min, key_max, feature):
    def edit(f):
        a = f["normalisation"].attrs
        lo, hi = list(a[key_min]), list(a[key_max])
        lo[feature], hi[feature] = hi[feature] + 1.0, lo[feature]
        a[key_min], a[key_max] = lo, hi
    return edit
broken(dataset, "ds_inverted", invert("input_min", "input_max", 4))

broken(model, "model_v3", lambda f: f.attrs.__setitem__("tempo_schema_version", 3))
broken(model, "model_no_fc", lambda f: f.__delitem__("weights/fc/bias"))
broken(model, "model_fc_shape", lambda f: replace(f, "weights/fc/weight", np.zeros((9, 7))))
broken(model, "model_nan", set_value("weights/lstm/weight_hh_l0", 3, 2, np.nan))
broken(model, "model_variant", lambda f: f.attrs.__setitem__("variant", "SX-TL"))
broken(model, "model_swapped", lambda f: f.attrs.__setitem__("input_names", [n for n in reversed(list(f.attrs["input_names"])[:2])] + list(f.attrs["input_names"])[2:]))
broken(model, "model_names8", lambda f: f.attrs.__setitem__("input_names", list(f.attrs["input_names"])[:8]))
broken(model, "model_rate_huge", lambda f: f.attrs.__setitem__("model_hz", 2**32 + 50))
broken(model, "model_rate30", lambda f: f.attrs.__setitem__("model_hz", 30))
broken(model, "model_rate40", lambda f: f.attrs.__setitem__("model_hz", 40))
broken(model, "model_rate400", lambda f: (f.attrs.__setitem__("control_hz", 2000), f.attrs.__setitem__("model_hz", 400)))
broken(model, "model_tasks", lambda f: f.attrs.__setitem__("tasks", ["A", "C", "B"]))
broken(model, "model_times", lambda f: f.attrs.__setitem__("trained_times", "[3, 2"))
broken(model, "model_inverted", invert("target_min", "target_max", 7))
shutil.copytree(f"{b}/../run", f"{b}/run_nan")
with h5py.File(f"{b}/run_nan/checkpoint_last.h5", "r+") as f:
    replace(f, "adam_v/fc/bias", np.full(f["adam_v/fc/bias"].shape, np.nan))
PY

# Every bad config of tests/bad_configs, applied as a merge patch on the shipped default like
# test_configs.cpp does, into $b/configs/KIND/NAME.
"$py" - "$src" "$b/configs" <<'PY' || fail "could not write the bad configs"
import json, os, sys
src, out = sys.argv[1:3]
def merge(base, patch):
    if not isinstance(patch, dict):
        return patch
    base = dict(base) if isinstance(base, dict) else {}
    for k, v in patch.items():
        if v is None:
            base.pop(k, None)
        else:
            base[k] = merge(base.get(k), v)
    return base
defaults = {"record": "configs/record.json", "sim": "configs/sim.json", "prepare": "configs/prepare.json",
            "train": "configs/train.json", "run": "configs/run.json", "evaluate": "configs/evaluate.json",
            "robot": "robots/touch.json"}
for kind, base_file in defaults.items():
    base = json.load(open(f"{src}/data/{base_file}"))
    os.makedirs(f"{out}/{kind}")
    for name in sorted(os.listdir(f"{src}/tests/bad_configs/{kind}")):
        patch = json.load(open(f"{src}/tests/bad_configs/{kind}/{name}"))
        json.dump(merge(base, patch), open(f"{out}/{kind}/{name}", "w"))
PY

out=$tmp/out  # no case may leave anything here
# bad CODE PATTERN COMMAND...: the command fails with CODE and one line holding PATTERN; nothing at $out.
bad() {
  local code=$1 pattern=$2
  shift 2
  expect_error "$code" "$pattern" "$out" -- "$@"
}
record() { "$bin/tempo-record" --quiet --out "$out" "$@"; }
import() { "$bin/tempo-record" import --task B --time 4 --out "$out" "$@"; }
bilateral() { "$bin/tempo-bilateral" --out "$out" "$@"; }
prepare() { "$bin/tempo-prepare" --out "$out" --in "$@"; }
train() { "$bin/tempo-train" --quiet --out "$out" --data "$@"; }
run() { "$bin/tempo-run" --task A --time 2 --out "$out" --model "$@"; }
grid() { "$bin/tempo-evaluate" --quiet --out "$out" "$@"; }
offline() { "$bin/tempo-evaluate" offline --out "$out" "$@"; }

# Recordings: tempo-prepare --in, tempo-evaluate --baseline.
bad 4 "missing.h5: no such file" prepare "$b/missing.h5"
bad 4 "bad: is a directory" prepare "$b"
bad 4 "empty.h5: empty file" prepare "$b/empty.h5"
bad 4 "text.h5: not an HDF5 file" prepare "$b/text.h5"
bad 4 "truncated_demos.h5: cannot open as HDF5 (truncated or corrupt?)" prepare "$b/truncated_demos.h5"
bad 4 "model.h5: /tempo_kind: expected a tempo recording file, got 'model'" grid --baseline "$model"
bad 4 "rec_no_kind.h5: /: not a tempo file" prepare "$b/rec_no_kind.h5"
bad 4 "rec_v9.h5: /tempo_schema_version: schema version 9" prepare "$b/rec_v9.h5"
bad 4 "rec_no_q.h5: /data/demo_1/replica/q_rad: no such dataset" prepare "$b/rec_no_q.h5"
bad 4 "rec_q4.h5: /data/demo_1/replica/q_rad: expected shape \[N, 3\], got \[" prepare "$b/rec_q4.h5"
bad 4 "rec_short.h5: /data/demo_1/primary/tau_res_Nm: expected [0-9]* rows (the length of t_s), got" prepare "$b/rec_short.h5"
bad 4 "rec_nan.h5: /data/demo_1/replica/dq_radps: non-finite value nan at row 10, column 1" prepare "$b/rec_nan.h5"
bad 4 "rec_inf.h5: /data/demo_1/primary/tau_ref_Nm: non-finite value inf at row 20, column 2" grid --baseline "$b/rec_inf.h5"
bad 4 "rec_backwards.h5: /data/demo_1/t_s: time does not increase at row 200" prepare "$b/rec_backwards.h5"
bad 4 "rec_no_demos.h5: /data: the recording holds no demonstrations" prepare "$b/rec_no_demos.h5"
bad 4 "rec_rate0.h5: /rate_hz: expected a positive rate, got 0" prepare "$b/rec_rate0.h5"
bad 4 "rec_time0.h5: /data/demo_1/commanded_time_s: expected a positive completion time, got -3" prepare "$b/rec_time0.h5"
bad 4 "rec_task_d.h5: /data/demo_1/task: task 'D' is not one of the config's tasks" prepare "$b/rec_task_d.h5"
bad 4 "rec_task_int.h5: /data/demo_1/task: expected a string" prepare "$b/rec_task_int.h5"
# One recording twice, as a copy or another spelling of its path: its demonstrations would be in both splits.
cp "$demos" "$b/demos_copy.h5"
bad 4 "demos_copy.h5: has the same bytes as .*: the same data twice" prepare "$demos" "$b/demos_copy.h5"

# Datasets: tempo-train --data, tempo-evaluate offline --data.
bad 4 "missing.h5: no such file" train "$b/missing.h5"
bad 4 "bad: is a directory" train "$b"
bad 4 "empty.h5: empty file" train "$b/empty.h5"
bad 4 "text.h5: not an HDF5 file" offline --model "$model" --data "$b/text.h5"
bad 4 "truncated_dataset.h5: cannot open as HDF5" train "$b/truncated_dataset.h5"
bad 4 "demos.h5: /tempo_kind: expected a tempo dataset file, got 'recording'" train "$demos"
bad 4 "ds_v2.h5: /tempo_schema_version: schema version 2" train "$b/ds_v2.h5"
bad 4 "ds_no_targets.h5: /sequences/targets: no such dataset" train "$b/ds_no_targets.h5"
bad 4 "ds_targets8.h5: /sequences/targets: expected shape \[N, 9\], got \[" train "$b/ds_targets8.h5"
bad 4 "ds_nan.h5: /sequences/inputs: non-finite value nan at row 5, column 3" train "$b/ds_nan.h5"
bad 4 "ds_rate0.h5: /model_hz: control_hz 1000, model_hz 0" train "$b/ds_rate0.h5"
bad 4 "ds_length.h5: /sequences/length: sequence 0 (rows 0 + 1000000) lies outside" offline --model "$model" --data "$b/ds_length.h5"
bad 4 "ds_min_short.h5: /normalisation/input_min: expected 9 values (one per feature), got 8" train "$b/ds_min_short.h5"
bad 4 "ds_no_validation.h5: /sequences/validation: no validation sequence" offline --model "$model" --data "$b/ds_no_validation.h5"
bad 4 "ds_inverted.h5: /normalisation/input_max: feature 4: maximum .* below its minimum" train "$b/ds_inverted.h5"

# Models: tempo-run --model, tempo-evaluate --model and offline --model; models that do not fit.
bad 4 "bad: is a directory" run "$b"
bad 4 "empty.h5: empty file" run "$b/empty.h5"
bad 4 "text.h5: not an HDF5 file" grid --model "$b/text.h5"
bad 4 "truncated_model.h5: cannot open as HDF5" run "$b/truncated_model.h5"
bad 4 "demos.h5: /tempo_kind: expected a tempo model file, got 'recording'" run "$demos"
bad 4 "model_v3.h5: /tempo_schema_version: schema version 3" run "$b/model_v3.h5"
bad 4 "model_no_fc.h5: /weights/fc/bias: missing weight" grid --model "$b/model_no_fc.h5"
bad 4 "model_fc_shape.h5: /weights/fc/weight: expected shape \[9, 8\], got \[9, 7\]" run "$b/model_fc_shape.h5"
bad 4 "model_nan.h5: /weights/lstm/weight_hh_l0: non-finite weight at element" run "$b/model_nan.h5"
bad 4 "model_variant.h5: /variant: unknown variant 'SX-TL'" offline --data "$dataset" --model "$b/model_variant.h5"
bad 4 "model_names8.h5: /input_names: expected 9 names, got 8" run "$b/model_names8.h5"
bad 4 "model_swapped.h5: /input_names/0: feature 'replica/q_rad/2' where the control loop has 'replica/q_rad/1'" run "$b/model_swapped.h5"
bad 4 "model_swapped.h5: /input_names/0: feature 'replica/q_rad/2' where the control loop has 'replica/q_rad/1'" grid --model "$b/model_swapped.h5"
bad 4 "model_times.h5: /trained_times: expected {task: \[times\]} as JSON text" run "$b/model_times.h5"
bad 4 "model_rate30.h5: /model_hz: control_hz 1000 and model_hz 30 do not fit together" run "$b/model_rate30.h5"
bad 4 "model_rate_huge.h5: /model_hz: 4294967346 is out of range" run "$b/model_rate_huge.h5"
bad 4 "model_rate400.h5: /model_hz: a 400 Hz model cannot run in a 1000 Hz control loop" run "$b/model_rate400.h5"
bad 4 "model_rate40.h5: /model_hz: model at 40 Hz with look-ahead 1, dataset at 50 Hz" offline --data "$dataset" --model "$b/model_rate40.h5"
# Ensemble manifests (schemas/model.md, "Ensembles"): no member is no model, a time map that does not
# increase is refused at its JSON path, a member that is not a model is bad data named by its file, and
# offline predictions are of single models; a good one runs.
echo "{\"tempo_kind\": \"ensemble\", \"members\": []}" > "$b/one.json"
echo "{\"tempo_kind\": \"ensemble\", \"members\": [\"$model\"], \"time_map\": {\"source\": \"t\", \"tasks\": {\"A\": {\"command_s\": [3, 2], \"model_s\": [3, 4]}}}}" > "$b/map.json"
echo "{\"tempo_kind\": \"ensemble\", \"members\": [\"$model\", \"$demos\"]}" > "$b/with_demos.json"
echo "{\"tempo_kind\": \"ensemble\", \"members\": [\"$model\", \"$model\"]}" > "$b/pair.json"
bad 3 "one.json: /members: expected an array of at least one model file" run "$b/one.json"
bad 3 "map.json: /time_map/tasks/A/command_s: knots must increase strictly" run "$b/map.json"
bad 4 "demos.h5: /tempo_kind: expected a tempo model file, got 'recording'" grid --model "$b/with_demos.json"
bad 3 "pair.json: /members: an ensemble runs in the loop only" offline --data "$dataset" --model "$b/pair.json"
# An output that is an ensemble's member is an input (exit 2, the model kept).
cp "$model" "$b/member.h5"
echo "{\"tempo_kind\": \"ensemble\", \"members\": [\"$model\", \"$b/member.h5\"]}" > "$b/with_member.json"
expect_error 2 "member.h5" "$tmp/none" -- "$bin/tempo-run" --task A --time 2 --model "$b/with_member.json" --out "$b/member.h5"
cmp -s "$model" "$b/member.h5" || fail "tempo-run overwrote an ensemble's member"
"$bin/tempo-run" --task A --time 2 --model "$b/pair.json" --out "$tmp/pair_rollout.h5" > /dev/null 2> "$tmp/err" ||
  fail "an ensemble of the model twice does not run: $(cat "$tmp/err")"
"$py" -c "
import h5py, sys
inputs = [str(x) for x in h5py.File(sys.argv[1]).attrs['inputs']]
assert inputs[0].startswith(sys.argv[2] + ' ') and sum(x.startswith(sys.argv[3] + ' ') for x in inputs) == 2, inputs
" "$tmp/pair_rollout.h5" "$b/pair.json" "$model" || fail "the ensemble's rollout does not record its members"
bad 4 "model.h5: /model_hz: model at 50 Hz with look-ahead 1, dataset at 40 Hz" offline --data "$b/ds_rate40.h5" --model "$model"
bad 4 "model_inverted.h5: /normalisation/target_max: feature 7: maximum .* below its minimum" run "$b/model_inverted.h5"
# A checkpoint with a NaN: resumed from, it wrote a model with a NaN weight (a finished run) or blamed a
# diverged loss (an unfinished one).
bad 4 "run_nan/checkpoint_last.h5: /adam_v/fc/bias: non-finite value nan at element 0: a damaged checkpoint" \
  "$bin/tempo-train" --quiet --resume --config "$tmp/train.json" --data "$dataset" --out "$b/run_nan"
[ ! -e "$b/run_nan/model.h5" ] || [ "$b/run_nan/model.h5" -ot "$b/run_nan/checkpoint_last.h5" ] \
  || fail "a resume from a damaged checkpoint wrote a model"
bad 4 "model_tasks.h5: /tasks: tasks \[A, C, B\] do not match the dataset.s \[A, B, C\]" offline --data "$dataset" --model "$b/model_tasks.h5"

# CSV logs: tempo-record import (broken rows, columns, NaN, time and rate are in test_tempo_record_import.sh).
"$py" "$src/tests/tools/make_csv.py" "$demos" demo_0 "$b/good.csv" || fail "make_csv"
sed '1!s/^\([^,]*\),\([^,]*\),/\1,inf,/' "$b/good.csv" | head -50 > "$b/inf.csv"
head -1 "$b/good.csv" > "$b/header.csv"
long=$(printf 'x%.0s' $(seq 200))
sed "1!s/^\([^,]*\),\([^,]*\),/\1,$long$(printf '\r')y,/" "$b/good.csv" | head -50 > "$b/long_cell.csv"
head -c 2000 "$model" > "$b/binary.csv"
bad 4 "inf.csv: line 2, column primary_q1_rad: expected a finite number, got \"inf\"" import "$b/inf.csv"
bad 4 "long_cell.csv: line 2, column primary_q1_rad: expected a finite number, got \"x\{56\}\.\.\.$" import "$b/long_cell.csv"
bad 4 "header.csv: expected at least 2 samples, got 0" import "$b/header.csv"
bad 4 "/./good.csv: has the same bytes as $b/good.csv" import "$b/good.csv" "$b/./good.csv"
bad 4 "binary.csv: line 1: missing column .t_s." import "$b/binary.csv"
bad 4 "missing.csv: no such file" import "$b/missing.csv"
# A CSV that is not a regular file: a pipe hung forever, /dev/zero grew without bound.
mkfifo "$b/fifo.csv"
bad 4 "fifo.csv: is not a regular file" timeout 10 "$bin/tempo-record" import --task B --time 4 --out "$out" "$b/fifo.csv"
bad 4 "/dev/zero: is not a regular file" timeout 10 "$bin/tempo-record" import --task B --time 4 --out "$out" /dev/zero
bad 2 "--config: is the simulated recording's; import takes no config" \
  "$bin/tempo-record" --config data/configs/record.json import --task B --time 4 --out "$out" "$b/missing.csv"

# Configs of every tool: the file itself, then every bad config of tests/bad_configs through its tool.
printf '\x89HDF\r\n\x1a\n\x00' > "$b/binary.json"
echo '[1, 2]' > "$b/array.json"
echo '{"grid": [{"task": "A", "completion_times_s": [3]}], "sim": "nonexistent-sim.json"}' > "$b/sim_ref.json"
echo '{"repetitions": 1e3333}' > "$b/huge.json"
echo '{"iterations": 0}' > "$b/zero_iterations.json"
echo '{"tasks": []}' > "$b/no_tasks.json"
echo '{"completion_times_s": [0]}' > "$b/zero_time.json"
echo '{"trials": "5"}' > "$b/trials_string.json"
echo '{"tasks": ["A"], "completion_times_s": [2], "extrapolation_times_s": [], "trials": 1}' > "$b/one_trial.json"
echo '{"grid": [{"task": "A", "completion_times_s": [2]}], "repetitions": 1}' > "$b/record_one.json"
bad 3 "empty.h5: file is empty" record --config "$b/empty.h5"
bad 3 "missing.json: no such file" prepare "$demos" --config "$b/missing.json"
bad 3 "binary.json: malformed JSON" train "$dataset" --config "$b/binary.json"
bad 3 "array.json: /: expected a JSON object at the top, got \[1,2\]" run "$model" --config "$b/array.json"
bad 3 "huge.json: malformed JSON: number overflow parsing '1e3333'" record --config "$b/huge.json"
bad 3 "nonexistent-sim.json: no such file (named by $b/sim_ref.json: /sim)" record --config "$b/sim_ref.json"
echo '{"robot_overrides": {"kinematics": {"l1_m": -1}}}' > "$b/overrides.json"
bad 3 "overrides.json: /robot_overrides/kinematics/l1_m: .* (overriding .*touch.json)" bilateral --config "$b/overrides.json"
bad 3 "zero_iterations.json: /iterations: expected an integer in \[1, 10000000\], got 0" train "$dataset" --config "$b/zero_iterations.json"
bad 3 "no_tasks.json: /tasks: expected" grid --model "$model" --config "$b/no_tasks.json"
bad 3 "zero_time.json: /completion_times_s/0: expected a number in (0, 60\], got 0" grid --model "$model" --config "$b/zero_time.json"
bad 3 "trials_string.json: /trials: expected an integer" grid --model "$model" --config "$b/trials_string.json"
bad 2 "--time: Value 0 not in range" run "$model" --time 0
# NaN passes CLI11's range checks (every comparison with it is false): each floating-point option refuses it.
bad 2 "--time: Value nan not in range" run "$model" --time nan
bad 2 "--seed: Value -1 not in range" run "$model" --seed -1
bad 2 "--time: Value nan not in range" import --time nan "$b/good.csv"
bad 2 "--hand-stiffness: Value nan not in range" bilateral --hand-stiffness nan
bad 2 "--hand-damping: Value inf not in range" bilateral --hand-damping inf
# A hand too damped for the 1 ms step: the pair diverges, and no NaN metrics or log come out.
bad 1 "the simulation diverged at t = 2.007 s (non-finite joint angles)" bilateral --hand-stiffness 1e5 --hand-damping 1000
bad 2 "--save-every: Value nan not in range" grid --model "$model" --save-every nan
# A config that is a pipe (it would block), and one nested 100,000 levels deep (it overflowed the stack).
mkfifo "$b/fifo.json"
bad 3 "fifo.json: is not a regular file" train "$dataset" --config "$b/fifo.json"
"$py" -c "import sys; open(sys.argv[1], 'w').write('{\"seed\": ' + '[' * 100000 + ']' * 100000 + '}')" "$b/deep.json"
bad 3 "deep.json: malformed JSON: nested deeper than 100 levels" record --config "$b/deep.json"
echo '{"seed": 1, "seed": 2}' > "$b/twice.json"
bad 3 "twice.json: malformed JSON: the key 'seed' appears twice in one object" record --config "$b/twice.json"
bad 2 "--iterations: Value 0 not in range" train "$dataset" --iterations 0
c=$b/configs
for f in "$c"/record/*.json; do bad 3 "$(basename "$f"): /" record --config "$f"; done
for f in "$c"/sim/*.json; do bad 3 "$(basename "$f"): /" bilateral --config "$f"; done
for f in "$c"/robot/*.json; do bad 3 "$(basename "$f"): /" import --robot "$f" "$b/good.csv"; done
for f in "$c"/prepare/*.json; do bad 3 "$(basename "$f"): /" prepare "$demos" --config "$f"; done
for f in "$c"/train/*.json; do bad 3 "$(basename "$f"): /" train "$dataset" --config "$f"; done
for f in "$c"/run/*.json; do bad 3 "$(basename "$f"): /" run "$model" --config "$f"; done
for f in "$c"/evaluate/*.json; do bad 3 "$(basename "$f"): /" grid --model "$model" --config "$f"; done

# Outputs that cannot be written, and evaluation folders that are not tempo-evaluate's.
touch "$b/file"
bad 5 "file/x.h5: cannot create the file: Not a directory" "$bin/tempo-record" --quiet --config "$b/record_one.json" --out "$b/file/x.h5"
bad 5 "nodir/x.h5: cannot create the file: No such file or directory" "$bin/tempo-prepare" --in "$demos" --out "$b/nodir/x.h5"
bad 5 "$b: is a directory, expected a file to write" "$bin/tempo-run" --task A --time 2 --model "$model" --out "$b"
bad 5 "nodir/p.h5: cannot create the file: No such file or directory" "$bin/tempo-evaluate" offline --model "$model" --data "$dataset" --out "$b/nodir/p.h5"
bad 5 "file/x: cannot create the directory: Not a directory" "$bin/tempo-evaluate" --quiet --model "$model" --config "$b/one_trial.json" --out "$b/file/x"
bad 5 "file/x: cannot create the directory: $b/file is not a directory" "$bin/tempo-train" --quiet --data "$dataset" --out "$b/file/x"
long=$b/$(printf 'x%.0s' $(seq 300))
bad 5 "File name too long" "$bin/tempo-evaluate" --quiet --model "$model" --config "$b/one_trial.json" --out "$long"
mkdir -p "$b/part_none" "$b/part_bad" "$b/part_noindex" "$b/part_text" "$b/part_nosuccess" "$b/part_time" \
  "$b/part_nolabel" "$b/part_config"
echo '{"config": {}, "models": [{}], "trials": []}' > "$b/part_nolabel/trials.json"
echo '{"shard": "complete", "config": {"trials": 0}, "models": [], "trials": []}' > "$b/part_config/trials.json"
echo '{"config": {}, "models": [], "trials": 3}' > "$b/part_bad/trials.json"
echo '{"config": {}, "models": [], "trials": [{"task": "A"}]}' > "$b/part_noindex/trials.json"
trial='"index": 0, "model": "SI-TL", "task": "A", "kind": "trained", "relative_error": null'
echo "{\"config\": {}, \"models\": [], \"trials\": [{$trial, \"commanded_time_s\": 3}]}" > "$b/part_nosuccess/trials.json"
echo "{\"config\": {}, \"models\": [], \"trials\": [{$trial, \"commanded_time_s\": \"3\", \"success\": true}]}" > "$b/part_time/trials.json"
head -c 100 "$model" > "$b/part_text/trials.json"
bad 4 "part_none/trials.json: no such file" "$bin/tempo-evaluate" merge --out "$out" "$b/part_none"
bad 4 "part_text/trials.json: malformed JSON" "$bin/tempo-evaluate" merge --out "$out" "$b/part_text"
bad 4 "part_bad/trials.json: /trials: expected an array of trials, got 3" "$bin/tempo-evaluate" merge --out "$out" "$b/part_bad"
bad 4 "part_noindex/trials.json: /trials/0: expected a trial with its index" "$bin/tempo-evaluate" merge --out "$out" "$b/part_noindex"
bad 4 "part_nosuccess/trials.json: /trials/0/success: missing" "$bin/tempo-evaluate" merge --out "$out" "$b/part_nosuccess"
bad 4 "part_time/trials.json: /trials/0/commanded_time_s: expected a number, got \"3\"" "$bin/tempo-evaluate" merge --out "$out" "$b/part_time"
bad 4 "part_nolabel/trials.json: /models/0/label: expected a string, got {}" "$bin/tempo-evaluate" merge --out "$out" "$b/part_nolabel"
bad 4 "part_config/trials.json: /config/trials: " "$bin/tempo-evaluate" merge --out "$out" "$b/part_config"

# An output that is one of the inputs, by any path (the same file, a symlink, "..", a hard link): refused
# before any work, both named, the input untouched.
mkdir -p "$b/same"
cp "$demos" "$b/same/rec.h5"
cp "$model" "$b/same/model.h5"
cp "$dataset" "$b/same/dataset.h5"
cp "$b/good.csv" "$b/same/log.csv"
cp "$src/data/configs/sim.json" "$b/same/sim.json"
ln -s rec.h5 "$b/same/link.h5"
ln "$b/same/model.h5" "$b/same/hard.h5"
sums=$(cd "$b/same" && sha256sum rec.h5 model.h5 dataset.h5 log.csv sim.json)
same() {  # same PATTERN COMMAND...: exit 2, the one line names both; the input keeps its bytes
  local pattern=$1
  shift
  "$@" > /dev/null 2> "$tmp/err"
  local rc=$?
  [ $rc -eq 2 ] || fail "$* exited $rc, expected 2: $(cat "$tmp/err")"
  grep -q -- "$pattern" "$tmp/err" || fail "unclear error for $*: $(cat "$tmp/err")"
  [ "$(wc -l < "$tmp/err")" -eq 1 ] || fail "error of $* is not one line: $(cat "$tmp/err")"
}
s=$b/same
same "--out $s/rec.h5 is the input --in $s/rec.h5" "$bin/tempo-prepare" --in "$s/rec.h5" --out "$s/rec.h5"
same "--out $s/link.h5 is the input --in $s/rec.h5" "$bin/tempo-prepare" --in "$s/rec.h5" --out "$s/link.h5"
same "--out $s/../same/rec.h5 is the input --in" "$bin/tempo-prepare" --in "$s/rec.h5" --out "$s/../same/rec.h5"
same "--out $s/log.csv is the input files $s/log.csv" "$bin/tempo-record" import --task B --time 4 --out "$s/log.csv" "$s/log.csv"
same "--out $s/hard.h5 is the input --model $s/model.h5" "$bin/tempo-run" --task A --time 2 --model "$s/model.h5" --out "$s/hard.h5"
same "--out $s/rec.h5 is the input --demos $s/rec.h5" "$bin/tempo-run" playback --demos "$s/rec.h5" --out "$s/rec.h5"
same "--out $s/dataset.h5 is the input --data $s/dataset.h5" "$bin/tempo-evaluate" offline --model "$s/model.h5" --data "$s/dataset.h5" --out "$s/dataset.h5"
same "--out $s/model.h5 is the input --model $s/model.h5" "$bin/tempo-evaluate" offline --model "$s/model.h5" --data "$s/dataset.h5" --out "$s/model.h5"
same "--out $s/sim.json is the input --config $s/sim.json" "$bin/tempo-bilateral" --config "$s/sim.json" --out "$s/sim.json"
same "--out $s/sim.json is the input --config $s/sim.json" "$bin/tempo-record" --quiet --config "$s/sim.json" --out "$s/sim.json"
same "--out $s is the input parts $s" "$bin/tempo-evaluate" merge --out "$s" "$s"
# Output folders: a file the tool writes there, or a folder it fills, holds an input.
same "--out $s: $s/model.h5 is the input --data $s/model.h5" "$bin/tempo-train" --data "$s/model.h5" --out "$s"
cp "$src/data/configs/evaluate-demo.json" "$s/summary.json"
same "--out $s/../same: $s/../same/summary.json is the input --config $s/summary.json" \
  "$bin/tempo-evaluate" --config "$s/summary.json" --model "$s/model.h5" --out "$s/../same"
mkdir -p "$s/rollouts/m" && cp "$model" "$s/rollouts/m/model.h5"
same "--out $s: $s/rollouts/ is a folder it rewrites, and it holds the input --model $s/rollouts/m/model.h5" \
  "$bin/tempo-evaluate" --model "$s/rollouts/m/model.h5" --out "$s"
[ "$(cd "$b/same" && sha256sum rec.h5 model.h5 dataset.h5 log.csv sim.json)" = "$sums" ] || fail "an input was changed"
echo "ok"
