#!/usr/bin/env bash
# The models committed under models/ run as the docs say: every model.h5 and every ensemble manifest
# (ensemble*.json, and the four recommended ones, models/<variant>.json) loads into tempo-run and writes a rollout; and where a folder records its models' grid
# successes (grid.json: {"<variant>-s<seed>": N, "<manifest>.json": N}, from the study that trained them),
# the paper's default grid (evaluate-paper.json: the demonstrations' gains in autonomy, under which the studies
# that trained them counted) of its first run and of each manifest it names gives that number again,
# so a table in docs/results/ is what the committed files do; and the defaults at the top on the default grid
# (evaluate.json) give models/grid.json's counts, and their time maps are refitted from their calibration
# grid as committed.
#   usage: test_committed_models.sh BIN_DIR PYTHON SOURCE_DIR
set -u
bin=$1
py=$2
src=$3
source "$(dirname "$0")/common.sh"

n=0
for m in "$src"/models/*/*/model.h5; do
  "$bin/tempo-run" --model "$m" --task C --time 2 --out "$tmp/rollout.h5" > "$tmp/run.json" 2> "$tmp/err" ||
    fail "tempo-run on $m: $(cat "$tmp/err")"
  "$py" -c "import json, sys; s = json.load(open(sys.argv[1])); assert s['model_steps'] > 0, s" "$tmp/run.json" ||
    fail "no model step in the rollout of $m"
  n=$((n + 1))
done
[ "$n" -ge 8 ] || fail "only $n committed models found under $src/models"
e=0
# Ensemble manifests (schemas/model.md, "Ensembles"), and the recommended models at the top (models/si-tl.json).
for m in "$src"/models/*/ensemble*.json "$src"/models/timed/*.json "$src"/models/*.json; do
  [ "$(basename "$m")" != grid.json ] && [ -f "$m" ] || continue
  "$bin/tempo-run" --model "$m" --task C --time 2 --out "$tmp/rollout.h5" > /dev/null 2> "$tmp/err" ||
    fail "tempo-run on $m: $(cat "$tmp/err")"
  e=$((e + 1))
done

checked=0
sanitized=$(ldd "$bin/tempo-evaluate" | grep -o libasan | head -1)
for g in "$src"/models/*/grid.json; do
  [ -f "$g" ] || continue
  dir=$(dirname "$g")
  # The first run's model, and every ensemble manifest the file names ("ensemble.json": N).
  for run in $("$py" -c "
import json, sys
g = json.load(open(sys.argv[1]))
print(' '.join([sorted(k for k in g if not k.endswith('.json'))[0]] + sorted(k for k in g if k.endswith('.json'))))" "$g"); do
  expected=$("$py" -c "import json, sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$g" "$run")
  file="$dir/$run/model.h5"
  [ "${run%.json}" = "$run" ] || file="$dir/$run"
  "$bin/tempo-evaluate" --config "$src/data/configs/evaluate-paper.json" --model "$file" \
    --out "$tmp/grid" --jobs 2 --quiet > /dev/null 2> "$tmp/err" || fail "the grid of $file: $(cat "$tmp/err")"
  got=$("$py" -c "
import json, sys
t = json.load(open(sys.argv[1]))['trials']
print(sum(1 for x in t if x['success'] and x['kind'] != 'extrapolated'))" "$tmp/grid/trials.json")
  # The counts are those of the Release build the docs ran; a sanitizer build (make test-sanitize) computes
  # in another floating-point order, which the closed loop amplifies: there the grids run, unchecked.
  [ -n "$sanitized" ] || [ "$got" = "$expected" ] || fail "$file writes $got of the grid's trials, $g says $expected"
  rm -rf "$tmp/grid"
  checked=$((checked + 1))
  done
done
# The defaults at the top (models/<variant>.json, three of them with a time map) on the default grid
# (evaluate.json: the stiffened replica), as docs/results/recommended.md counts them (models/grid.json).
"$bin/tempo-evaluate" --config "$src/data/configs/evaluate.json" --model "$src"/models/{si-ti,sl-tl,si-tl,sl-ti}.json \
  --out "$tmp/grid" --jobs 2 --quiet > /dev/null 2> "$tmp/err" || fail "the default grid of models/*.json: $(cat "$tmp/err")"
"$py" - "$tmp/grid/trials.json" "$src/models/grid.json" "$sanitized" <<'PY' || fail "the defaults' grid is not models/grid.json's"
import collections, json, os, sys
t = json.load(open(sys.argv[1]))
label = {m["label"]: os.path.basename(m["file"]) for m in t["models"]}
got = collections.Counter(label[x["model"]] for x in t["trials"] if x["success"] and x["kind"] != "extrapolated")
expected = json.load(open(sys.argv[2]))
assert sorted(expected) == sorted(label.values()), (expected, label)
assert sys.argv[3] or {f: got[f] for f in expected} == expected, (dict(got), expected)
PY
checked=$((checked + 1))
[ "$checked" -ge 2 ] || fail "no models/*/grid.json to check against"
# The defaults' time maps are what make reproduce's rule fits from their ensembles' calibration grid.
"$bin/tempo-evaluate" --config "$src/data/configs/evaluate-calibrate.json" --out "$tmp/calibrate" --jobs 2 --quiet \
  --model "$src"/models/steady-ema/ensemble-{SI-TI,SL-TL,SL-TI}.json > /dev/null 2> "$tmp/err" ||
  fail "the calibration grid: $(cat "$tmp/err")"
for v in si-ti sl-tl sl-ti; do
  V=$(echo "$v" | tr a-z A-Z)
  "$py" "$src/scripts/fit_time_map.py" "$tmp/calibrate/trials.json" --label "$V" \
    --model "$src/models/steady-ema/ensemble-$V.json" --out "$tmp/$v.json" 2> "$tmp/err" || fail "fit $V: $(cat "$tmp/err")"
  "$py" -c "
import json, sys
a, b = (json.load(open(f))['time_map']['tasks'] for f in sys.argv[1:3])
assert sys.argv[3] or a == b, 'differs'" "$tmp/$v.json" "$src/models/$v.json" "$sanitized" ||
    fail "models/$v.json's time map is not the one fitted from models/steady-ema/ensemble-$V.json's calibration grid"
done
[ "$e" -ge 5 ] || fail "only $e ensemble manifests under $src/models"
if [ -n "$sanitized" ]; then
  echo "ok: $n models and $e ensembles run, $checked grid(s) run (a sanitizer build: counts not compared)"
else
  echo "ok: $n models and $e ensembles run, $checked grid(s) reproduced"
fi
