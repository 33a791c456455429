#!/usr/bin/env bash
# The tools that write outputs, SIGKILLed at several moments: tempo-record, tempo-prepare and tempo-run leave
# at their target either nothing or a whole file (every object of an uninterrupted run's file, of the same
# shape); a killed tempo-evaluate leaves whole files only, and a rerun into the same folder skips the trials
# it finished and ends with the uninterrupted run's trials, summary and tables. (tempo-train is
# test_tempo_train_killed.sh.)
#   usage: test_tools_killed.sh BIN_DIR PYTHON
set -u
bin=$1
py=$2
source "$(dirname "$0")/common.sh"

tiny_model "$bin"
model=$tmp/run/model.h5

# same_objects REFERENCE FILE: FILE opens and holds the objects of REFERENCE, with the same shapes.
same_objects() {
  "$py" - "$1" "$2" <<'PY'
import sys, h5py
def objects(path):
    found = {}
    with h5py.File(path, "r") as f:
        assert f.attrs["tempo_kind"], path
        f.visititems(lambda name, o: found.__setitem__(name, getattr(o, "shape", None)))
    return found
a, b = objects(sys.argv[1]), objects(sys.argv[2])
assert a == b, f"{sys.argv[2]}: {sorted(set(a.items()) ^ set(b.items()))[:5]}"
PY
}

# killed NAME TARGET COMMAND...: runs COMMAND (which writes TARGET) once to the end, to time it and keep its
# output as the reference, then again killed at fractions of that time, each run after the first finding
# what the last one left. After every kill TARGET must hold nothing or a whole file, and a last run leaves no
# temporary file of the killed ones.
killed() {
  local name=$1 target=$2
  shift 2
  rm -f "$target"
  local start end
  start=$(date +%s%N)
  "$@" > /dev/null 2>&1 || fail "$name: the uninterrupted run"
  end=$(date +%s%N)
  mv "$target" "$tmp/$name.reference"
  local ms=$(((end - start) / 1000000)) kept=0 empty=0
  for percent in 10 40 70 85 95 100 110; do
    "$@" > /dev/null 2>&1 &
    local pid=$!
    sleep "$(printf '%d.%03d' $((ms * percent / 100000)) $((ms * percent / 100 % 1000)))"
    kill -KILL $pid 2> /dev/null
    wait $pid 2> /dev/null
    if [ -e "$target" ]; then
      same_objects "$tmp/$name.reference" "$target" || fail "$name: a kill at $percent% of ${ms} ms left a partial $target"
      kept=$((kept + 1))
    else
      empty=$((empty + 1))
    fi
  done
  [ $empty -gt 0 ] || fail "$name: every kill came after the output was written: the test would test nothing"
  # The next run removes what the killed ones left beside the target.
  "$@" > /dev/null 2>&1 || fail "$name: the run after the kills"
  ! ls "$target".tmp.* > /dev/null 2>&1 || fail "$name: the killed runs' temporary files are left: $(ls "$target".tmp.*)"
  echo "$name: ${ms} ms uninterrupted; killed 7 times, $empty left nothing, $kept a whole file"
}

cat > "$tmp/record_long.json" <<'JSON'
{"grid": [{"task": "A", "completion_times_s": [3.0]}, {"task": "C", "completion_times_s": [2.0]}], "repetitions": 8, "seed": 3}
JSON
killed record "$tmp/long.h5" "$bin/tempo-record" --config "$tmp/record_long.json" --out "$tmp/long.h5" --quiet
"$bin/tempo-record" --config "$tmp/record_long.json" --out "$tmp/long.h5" --quiet > /dev/null || fail "tempo-record"
killed prepare "$tmp/long_dataset.h5" "$bin/tempo-prepare" --in "$tmp/long.h5" --out "$tmp/long_dataset.h5"
# A model of 10 iterations is held by the shipped safety limits early on; relaxed, it runs the whole letter.
echo '{"safety": {"below_paper_m": 0.2, "output_margin": 100}}' > "$tmp/relaxed.json"
killed run "$tmp/rollout.h5" "$bin/tempo-run" --config "$tmp/relaxed.json" --model "$model" --task A --time 30 \
  --out "$tmp/rollout.h5"

# tempo-evaluate saves the finished trials every --save-every seconds: a grid of ~3 s on one thread, saved
# every 2 s, killed once before its first save and once after it, then run to the end.
cat > "$tmp/eval.json" <<JSON
{"run": {"safety": {"below_paper_m": 0.2, "output_margin": 100}}, "tasks": ["A", "C"],
 "completion_times_s": [25, 30], "extrapolation_times_s": [], "trials": 20}
JSON
# Background runs are the tool itself (not a shell function), so that kill hits it.
evaluate=("$bin/tempo-evaluate" --config "$tmp/eval.json" --model "$model" --jobs 1 --save-every 2 --quiet --out)
start=$(date +%s%N)
"${evaluate[@]}" "$tmp/whole" > /dev/null || fail "the uninterrupted evaluation"
echo "evaluate: $((($(date +%s%N) - start) / 1000000)) ms uninterrupted"
# whole_outputs DIR: every file tempo-evaluate left in DIR opens (JSON parses, HDF5 opens).
whole_outputs() {
  "$py" - "$1" <<'PY'
import json, os, sys, h5py
for root, _, files in os.walk(sys.argv[1]):
    for f in files:
        path = os.path.join(root, f)
        if ".tmp." in f:
            continue  # a killed writer's temporary file, never read
        if f.endswith(".json"):
            json.load(open(path))
        elif f.endswith(".h5"):
            with h5py.File(path, "r") as h:
                assert list(h["data"]) == ["demo_0"], path
PY
}
"${evaluate[@]}" "$tmp/killed" > /dev/null 2>&1 &
pid=$!
sleep 1
kill -KILL $pid 2> /dev/null
wait $pid 2> /dev/null
[ ! -e "$tmp/killed/trials.json" ] || fail "the evaluation saved its trials within 1 s: the test would test less"
whole_outputs "$tmp/killed" || fail "the evaluation killed at 1 s left a partial file"
"${evaluate[@]}" "$tmp/killed" > /dev/null 2>&1 &
pid=$!
while [ ! -e "$tmp/killed/trials.json" ] && kill -0 $pid 2> /dev/null; do sleep 0.05; done
sleep 0.5
kill -KILL $pid 2> /dev/null
wait $pid 2> /dev/null
[ -e "$tmp/killed/trials.json" ] || fail "the evaluation saved nothing before it ended"
whole_outputs "$tmp/killed" || fail "the evaluation killed after its first save left a partial file"
# Mark the saved trials: a rerun that skips them keeps the mark.
"$py" - "$tmp/killed/trials.json" <<'PY' || fail "the saved trials.json"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["shard"] == "complete (partial)" and 0 < len(j["trials"]) < 80, (j["shard"], len(j["trials"]))
for t in j["trials"]:
    t["detail"] += " [kept from the killed run]"
json.dump(j, open(sys.argv[1], "w"))
print(f"evaluate: killed after saving {len(j['trials'])} of 80 trials")
PY
"${evaluate[@]}" "$tmp/killed" > /dev/null || fail "the resumed evaluation"
"$py" - "$tmp/whole" "$tmp/killed" <<'PY' || fail "the killed and resumed evaluation differs from the uninterrupted one"
import json, os, sys
whole, killed = sys.argv[1:3]
a, b = (json.load(open(f"{d}/trials.json")) for d in (whole, killed))
assert b["shard"] == "complete" and len(b["trials"]) == len(a["trials"]) == 80
mark = " [kept from the killed run]"
kept = [t["detail"].endswith(mark) for t in b["trials"]]
for t in b["trials"]:
    t["detail"] = t["detail"].removesuffix(mark)
assert any(kept) and not all(kept), "the rerun did not resume: no trial kept, or all"
assert a["trials"] == b["trials"], "the trials differ"
for f in ("summary.json", "table.md", "table.csv", "completion.md"):
    assert open(f"{whole}/{f}").read() == open(f"{killed}/{f}").read(), f
listing = lambda d: sorted(f for f in os.listdir(f"{d}/rollouts/SI-TL") if ".tmp." not in f)
assert listing(whole) == listing(killed)
PY
echo "ok"
