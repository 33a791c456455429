#!/usr/bin/env bash
# scripts/fit_time_map.py: a calibration grid's completion times become a manifest's time map (per task, the
# commands written reliably, made non-decreasing by pooling adjacent violators; a task with fewer than two
# gets none), which tempo-run reads and tells the model; bad input is refused with one line, exit 2 and no
# output.
#   usage: test_fit_time_map.sh BIN_DIR PYTHON SOURCE_DIR
set -u
bin=$1
py=$2
src=$3
source "$(dirname "$0")/common.sh"
fit="$src/scripts/fit_time_map.py"

tiny_model "$bin"
# A: 1 s fails, 3 s writes faster than 2 s (pooled with it), 5 s succeeds once in two (dropped at 0.8);
# C: one command written, no map. N: another model's trials, to be left out.
"$py" - "$tmp/trials.json" <<'PY'
import json, sys
trials = []
def add(model, task, T, times):
    for t in times:
        trials.append({"index": len(trials), "model": model, "task": task, "commanded_time_s": T,
                       "success": t is not None, "completion_time_s": t, "model_command_s": T})
add("M", "A", 1.0, [None, None]); add("M", "A", 2.0, [2.5, 2.5]); add("M", "A", 3.0, [2.3, 2.3])
add("M", "A", 4.0, [3.5, 3.7]); add("M", "A", 5.0, [4.4, None])
add("M", "C", 2.0, [1.9, 1.9]); add("M", "C", 3.0, [None, None])
add("N", "A", 2.0, [9.0, 9.0]); add("N", "A", 3.0, [9.5, 9.5])
json.dump({"config": {"seed": 5, "run": "configs/run.json"}, "trials": trials}, open(sys.argv[1], "w"))
PY
mkdir -p "$tmp/maps"
"$py" "$fit" "$tmp/trials.json" --label M --model "$tmp/run/model.h5" --out "$tmp/maps/m.json" 2> "$tmp/fit.err" ||
  fail "fit_time_map: $(cat "$tmp/fit.err")"
grep -q "task C of 'M': 1 command(s) written reliably" "$tmp/fit.err" || fail "no word of C's missing map: $(cat "$tmp/fit.err")"
"$py" - "$tmp/maps/m.json" <<'PY' || fail "the time map is not the pooled fit"
import json, sys
m = json.load(open(sys.argv[1]))
assert m["members"] == ["../run/model.h5"], m["members"]
assert m["time_map"]["tasks"] == {"A": {"command_s": [2.4, 3.6], "model_s": [2.5, 4.0]}}, m["time_map"]
assert "seed 5" in m["time_map"]["source"] and "model 'M'" in m["time_map"]["source"], m["time_map"]["source"]
PY
cp "$tmp/maps/m.json" "$tmp/first.json"
"$py" "$fit" "$tmp/trials.json" --label M --model "$tmp/run/model.h5" --out "$tmp/maps/m.json" 2> /dev/null
cmp -s "$tmp/first.json" "$tmp/maps/m.json" || fail "a second fit of the same trials differs"

# tempo-run tells the model the mapped command and judges the one asked for.
for case in "A 3 3.25" "A 1 2.5" "C 2 2"; do
  set -- $case
  "$bin/tempo-run" --model "$tmp/maps/m.json" --task "$1" --time "$2" --out "$tmp/r.h5" > "$tmp/r.json" 2> "$tmp/err" ||
    fail "tempo-run on the map: $(cat "$tmp/err")"
  "$py" -c "
import json, sys
s = json.load(open(sys.argv[1]))
assert abs(s['model_command_s'] - float(sys.argv[2])) < 1e-9 and s['commanded_time_s'] == float(sys.argv[3]), s" \
    "$tmp/r.json" "$3" "$2" || fail "$1 at $2 s: the model was not told $3 s: $(cat "$tmp/r.json")"
done

# Refusals: exit 2, one line, nothing written.
expect_error 2 "no trials of model 'X' (the grid's: M, N)" "$tmp/x.json" -- \
  "$py" "$fit" "$tmp/trials.json" --label X --model "$tmp/run/model.h5" --out "$tmp/x.json"
expect_error 2 "already has a time map" "$tmp/x.json" -- \
  "$py" "$fit" "$tmp/trials.json" --label M --model "$tmp/maps/m.json" --out "$tmp/x.json"
expect_error 2 "a manifest's name ends in .json" "$tmp/x.h5" -- \
  "$py" "$fit" "$tmp/trials.json" --label M --model "$tmp/run/model.h5" --out "$tmp/x.h5"
expect_error 2 "missing.json: cannot read" "$tmp/x.json" -- \
  "$py" "$fit" "$tmp/missing.json" --label M --model "$tmp/run/model.h5" --out "$tmp/x.json"
expect_error 2 "member $tmp/none.h5: no such file" "$tmp/x.json" -- \
  "$py" "$fit" "$tmp/trials.json" --label M --model "$tmp/none.h5" --out "$tmp/x.json"
sed 's/"model_command_s": 2.0/"model_command_s": 2.5/' "$tmp/trials.json" > "$tmp/mapped.json"
expect_error 2 "ran under a time map" "$tmp/x.json" -- \
  "$py" "$fit" "$tmp/mapped.json" --label M --model "$tmp/run/model.h5" --out "$tmp/x.json"
echo '[1]' > "$tmp/list.json"
expect_error 2 "/trials: expected tempo-evaluate's trials.json" "$tmp/x.json" -- \
  "$py" "$fit" "$tmp/list.json" --label M --model "$tmp/run/model.h5" --out "$tmp/x.json"
echo ok
