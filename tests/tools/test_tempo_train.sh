#!/usr/bin/env bash
# End-to-end check of tempo-prepare, tempo-train and tempo-evaluate offline on a tiny recording: outputs
# that parse and hold sane values, model.h5 loaded by PyTorch and reproducing tempo's predictions, and bad
# input that gives one clear line, the documented exit code and no output.
#   usage: test_tempo_train.sh BIN_DIR PYTHON SOURCE_DIR
set -u
bin=$1
py=$2
src=$3
source "$(dirname "$0")/common.sh"

for tool in tempo-prepare tempo-train tempo-evaluate; do
  "$bin/$tool" --help | grep -q -- "--" || fail "$tool --help"
done

cat > "$tmp/record.json" <<'JSON'
{"grid": [{"task": "A", "completion_times_s": [3.0]}, {"task": "C", "completion_times_s": [2.0]}], "repetitions": 2, "seed": 3}
JSON
echo '{"phase_offsets": 2}' > "$tmp/prepare.json"
"$bin/tempo-record" --config "$tmp/record.json" --out "$tmp/demos.h5" --quiet > /dev/null || fail "tempo-record"
"$bin/tempo-prepare" --config "$tmp/prepare.json" --in "$tmp/demos.h5" --out "$tmp/dataset.h5" > "$tmp/prepare.out" \
  || fail "tempo-prepare exited non-zero"

for variant in SI-TI SL-TL; do
  cat > "$tmp/train.json" <<JSON
{"variant": "$variant", "layers": 3, "hidden": 16, "iterations": 30, "batch_size": 4, "learning_rate": 0.01,
 "validation_every": 10, "checkpoint_every": 10, "threads": 1}
JSON
  "$bin/tempo-train" --config "$tmp/train.json" --data "$tmp/dataset.h5" --out "$tmp/run_$variant" --quiet > "$tmp/train.out" \
    || fail "tempo-train $variant exited non-zero"
  "$bin/tempo-evaluate" offline --model "$tmp/run_$variant/model.h5" --data "$tmp/dataset.h5" --out "$tmp/pred_$variant.h5" \
    > "$tmp/offline.out" || fail "tempo-evaluate offline $variant exited non-zero"
  "$py" - "$tmp" "$variant" <<'PY' || fail "outputs of $variant do not parse or hold insane values"
import json, sys, csv, h5py, numpy as np
tmp, variant = sys.argv[1], sys.argv[2]
p = json.load(open(f"{tmp}/prepare.out"))
assert p["demonstrations"] == 4 and p["sequences"] == 8 and p["validation_sequences"] == 4, p
t = json.load(open(f"{tmp}/train.out"))
assert t["finished"] and t["iteration"] == 30 and t["variant"] == variant, t
assert np.isfinite(t["validation_loss"]) and t["validation_loss"] < 1.0, t
rows = list(csv.DictReader(open(f"{tmp}/run_{variant}/log.csv")))
assert [int(r["iteration"]) for r in rows] == [10, 20, 30], rows
o = json.load(open(f"{tmp}/offline.out"))
assert o["validation_sequences"] == 4 and o["variant"] == variant, o
assert all(np.isfinite(v) and v >= 0 for k in ("q_rad", "dq_radps", "tau_res_Nm") for v in o["rmse"][k]), o
assert abs(o["normalised_mse"] - t["validation_loss"]) < 1e-5 * max(1.0, t["validation_loss"]), (o, t)
with h5py.File(f"{tmp}/run_{variant}/model.h5") as m:
    assert m.attrs["tempo_kind"] == "model" and m.attrs["variant"] == variant
    assert m.attrs["model_hz"] == 50 and m.attrs["lookahead_steps"] == 1
    assert list(m.attrs["input_names"])[0] == "replica/q_rad/1"
    assert len(m.attrs["dataset_sha256"]) == 64 and "tempo-train" in m.attrs["config"]
PY
  "$py" "$src/tests/test_model_interop.py" "$tmp/run_$variant/model.h5" "$tmp/dataset.h5" "$tmp/pred_$variant.h5" \
    || fail "PyTorch does not reproduce tempo's predictions for $variant"
done


expect_error 4 "demos.h5: /tempo_kind: expected a tempo dataset file, got 'recording'" "$tmp/bad_run" -- \
  "$bin/tempo-train" --config "$tmp/train.json" --data "$tmp/demos.h5" --out "$tmp/bad_run" --quiet
echo '{"variant": "SX-TL"}' > "$tmp/badvariant.json"
expect_error 3 'badvariant.json: /variant: expected one of SI-TI, SL-TL, SI-TL, SL-TI, got "SX-TL"' "$tmp/bad_run" -- \
  "$bin/tempo-train" --config "$tmp/badvariant.json" --data "$tmp/dataset.h5" --out "$tmp/bad_run" --quiet
"$py" - "$tmp/dataset.h5" "$tmp/swapped.h5" <<'PY' || fail "could not write the swapped dataset"
import shutil, sys, h5py
shutil.copy(sys.argv[1], sys.argv[2])
with h5py.File(sys.argv[2], "r+") as f:
    names = list(f.attrs["input_names"])
    names[0], names[3] = names[3], names[0]
    f.attrs["input_names"] = names
PY
expect_error 4 "model.h5: /input_names: feature order" "$tmp/bad_pred.h5" -- \
  "$bin/tempo-evaluate" offline --model "$tmp/run_SL-TL/model.h5" --data "$tmp/swapped.h5" --out "$tmp/bad_pred.h5"
expect_error 4 "demos.h5: /tempo_kind: expected a tempo dataset file, got 'recording'" "$tmp/bad_pred.h5" -- \
  "$bin/tempo-evaluate" offline --model "$tmp/run_SL-TL/model.h5" --data "$tmp/demos.h5" --out "$tmp/bad_pred.h5"
expect_error 4 "dataset.h5: /tempo_kind: expected a tempo recording file, got 'dataset'" "$tmp/bad_ds.h5" -- \
  "$bin/tempo-prepare" --config "$tmp/prepare.json" --in "$tmp/dataset.h5" --out "$tmp/bad_ds.h5"
echo '{"phase_offsets": 40}' > "$tmp/phases.json"
expect_error 4 "demos.h5: /rate_hz: 40 phase offsets need a recording of at least 2000 Hz" "$tmp/bad_ds.h5" -- \
  "$bin/tempo-prepare" --config "$tmp/phases.json" --in "$tmp/demos.h5" --out "$tmp/bad_ds.h5"
expect_error 4 "no checkpoint to resume from" "$tmp/fresh/model.h5" -- \
  "$bin/tempo-train" --config "$tmp/train.json" --data "$tmp/dataset.h5" --out "$tmp/fresh" --resume --quiet
echo "ok"
