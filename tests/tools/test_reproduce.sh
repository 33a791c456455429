#!/usr/bin/env bash
# make reproduce's chain (the Makefile's file targets, without the build): recorded, prepared, each variant
# trained for every seed of SEEDS, the seeds run as one ensemble manifest, a variant of TIME_MAP_VARIANTS
# told its command through a time map fitted on its calibration grid, the grid sharded JOBS ways and merged;
# a second make finds nothing to do; with one seed the model itself is judged (or mapped). Tiny configs.
#   usage: test_reproduce.sh BIN_DIR PYTHON SOURCE_DIR
set -u
bin=$1
py=$2
src=$3
source "$(dirname "$0")/common.sh"

cat > "$tmp/record.json" <<'JSON'
{"grid": [{"task": "A", "completion_times_s": [3.0]}, {"task": "C", "completion_times_s": [2.0]}], "repetitions": 2, "seed": 3}
JSON
echo '{"phase_offsets": 2, "rate_reference_s": 3}' > "$tmp/prepare.json"
echo '{"layers": 2, "hidden": 8, "iterations": 6, "batch_size": 4, "validation_every": 3, "checkpoint_every": 3}' \
  > "$tmp/train.json"
echo '{"tasks": ["A", "C"], "completion_times_s": [2, 3], "extrapolation_times_s": [4], "trials": 1, "keep_rollouts": false}' \
  > "$tmp/evaluate.json"
echo '{"tasks": ["A", "C"], "completion_times_s": [2, 3], "extrapolation_times_s": [], "trials": 1, "keep_rollouts": false}' \
  > "$tmp/calibrate.json"
chain() {  # RESULTS SEEDS
  make -C "$src" --no-print-directory "$1/evaluate/summary.json" RESULTS="$1" SEEDS="$2" VARIANTS="SI-TL SL-TI" \
    BIN="$bin" JOBS=2 RECORD_CONFIG="$tmp/record.json" PREPARE_CONFIG="$tmp/prepare.json" \
    TRAIN_CONFIG="$tmp/train.json" EVALUATE_CONFIG="$tmp/evaluate.json" CALIBRATE_CONFIG="$tmp/calibrate.json" \
    TIME_MAP_VARIANTS=SL-TI "${@:3}"
}
chain "$tmp/two" "1 2" > "$tmp/make.log" 2>&1 || fail "make reproduce's chain: $(tail -5 "$tmp/make.log")"
for v in SI-TL SL-TI; do
  for s in 1 2; do [ -f "$tmp/two/models/$v/s$s/model.h5" ] || fail "no model for $v seed $s"; done
done
"$py" - "$tmp/two" <<'PY' || fail "the ensembles are not what the grid judged"
import json, os, sys
out = sys.argv[1]
for v in ("SI-TL", "SL-TI"):
    m = json.load(open(os.path.join(out, "models", v, "ensemble.json")))
    assert m == {"tempo_kind": "ensemble", "members": ["s1/model.h5", "s2/model.h5"]}, m
    seeds = [json.load(open(os.path.join(out, "models", v, f"s{s}", "train.json"))) for s in (1, 2)]
    assert all(t["finished"] for t in seeds), seeds
t = json.load(open(os.path.join(out, "evaluate", "trials.json")))
assert t["shard"] == "complete", t["shard"]
files = sorted(os.path.relpath(m["file"], out) for m in t["models"] if m["label"] != "baseline")
assert files == ["models/SI-TL/ensemble.json", "models/SL-TI/timed.json"], files
timed = json.load(open(os.path.join(out, "models", "SL-TI", "timed.json")))
assert timed["members"] == ["s1/model.h5", "s2/model.h5"], timed
assert "models/SL-TI/calibrate/trials.json" in timed["time_map"]["source"], timed["time_map"]
calibrated = json.load(open(os.path.join(out, "models", "SL-TI", "calibrate", "trials.json")))
assert len(calibrated["trials"]) == 4, len(calibrated["trials"])  # (A, C) x (2, 3 s)
assert all(len(m.get("members", [])) == 2 for m in t["models"] if m["label"] != "baseline"), t["models"]
assert len(t["trials"]) == 3 * 6, len(t["trials"])  # two ensembles and the baseline x (A, C) x (2, 3, 4 s)
PY
chain "$tmp/two" "1 2" -q || fail "a second make has work left"
# The seeds' trainings differ: another seed, other weights.
cmp -s "$tmp/two/models/SI-TL/s1/model.h5" "$tmp/two/models/SI-TL/s2/model.h5" && fail "seeds 1 and 2 wrote the same model"
chain "$tmp/one" "1" > "$tmp/make1.log" 2>&1 || fail "make reproduce's chain with one seed: $(tail -5 "$tmp/make1.log")"
[ ! -e "$tmp/one/models/SI-TL/ensemble.json" ] || fail "one seed made an ensemble"
"$py" -c "
import json, os, sys
t = json.load(open(os.path.join(sys.argv[1], 'evaluate', 'trials.json')))
files = sorted(os.path.relpath(m['file'], sys.argv[1]) for m in t['models'] if m['label'] != 'baseline')
assert files == ['models/SI-TL/s1/model.h5', 'models/SL-TI/timed.json'], files
assert json.load(open(os.path.join(sys.argv[1], 'models', 'SL-TI', 'timed.json')))['members'] == ['s1/model.h5']" \
  "$tmp/one" || fail "with one seed the grid did not judge the models themselves (SL-TI: its map of the model)"
echo ok
