#!/usr/bin/env bash
# scripts/pool_grids.py: two tiny models alone and as an ensemble on two grids; each row pools its models'
# trials on every grid (the counts are those of the grids' own trials.json), a rerun runs nothing, and a
# pool file naming a missing model is refused with the row named; a row may name the grids it is pooled on.
#   usage: test_pool_grids.sh BIN_DIR PYTHON SOURCE_DIR
set -u
bin=$1
py=$2
src=$3
source "$(dirname "$0")/common.sh"

tiny_model "$bin"  # $tmp/run/model.h5
sed 's/"threads": 1/"threads": 1, "seed": 2/' "$tmp/train.json" > "$tmp/train2.json"
"$bin/tempo-train" --config "$tmp/train2.json" --data "$tmp/dataset.h5" --out "$tmp/run2" --quiet > /dev/null ||
  fail "tempo-train seed 2"
echo '{"tempo_kind": "ensemble", "members": ["run/model.h5", "run2/model.h5"]}' > "$tmp/pair.json"
for s in 1 5; do
  echo "{\"tasks\": [\"A\", \"C\"], \"completion_times_s\": [2, 3], \"extrapolation_times_s\": [4], \"trials\": 1, \"seed\": $s, \"keep_rollouts\": false}" \
    > "$tmp/evaluate-$s.json"
done
cat > "$tmp/pool.json" <<'JSON'
{"description": "tiny", "grids": {"one": "evaluate-1.json", "five": "evaluate-5.json"},
 "rows": [{"name": "alone", "models": ["run/model.h5", "run2/model.h5"]}, {"name": "ensemble", "models": ["pair.json"]}]}
JSON
"$py" "$src/scripts/pool_grids.py" "$tmp/pool.json" --out "$tmp/out" --bin "$bin" --jobs 1 > /dev/null 2> "$tmp/err" ||
  fail "pool_grids: $(cat "$tmp/err")"
grep -q "^| ensemble |" "$tmp/out/table.md" || fail "no ensemble row in table.md"
"$py" - "$tmp/out" <<'PY' || fail "the pooled counts are not the grids'"
import json, os, sys
out = sys.argv[1]
rows = {r["name"]: r for r in json.load(open(os.path.join(out, "table.json")))["rows"]}
own = {}  # grid successes and trials per model file, from the grids' own trials.json
for g in ("one", "five"):
    t = json.load(open(os.path.join(out, "grids", g, "trials.json")))
    label = {m["label"]: os.path.basename(m["file"]) if m["file"].endswith(".json") else
             os.path.basename(os.path.dirname(m["file"])) for m in t["models"]}
    for x in t["trials"]:
        if x["kind"] != "extrapolated":
            k = own.setdefault(label[x["model"]], [0, 0])
            k[0] += x["success"]
            k[1] += 1
    members = [m for m in t["models"] if m["file"].endswith("pair.json")][0]["members"]
    assert [os.path.basename(os.path.dirname(m["file"])) for m in members] == ["run", "run2"], members
assert sorted(own) == ["pair.json", "run", "run2"] and all(n == 8 for _, n in own.values()), own
alone, ens = rows["alone"]["pooled"]["grid"], rows["ensemble"]["pooled"]["grid"]
assert alone["trials"] == 16 and ens["trials"] == 8, (alone, ens)  # 2 models (1) x 2 grids x 4 commands
assert alone["successes"] == own["run"][0] + own["run2"][0], (alone, own)
assert ens["successes"] == own["pair.json"][0], (ens, own)
assert [e["successes"] for e in rows["alone"]["each"]] != [] and len(rows["alone"]["each"]) == 4
assert rows["ensemble"]["pooled"]["extrapolated"]["trials"] == 4, rows["ensemble"]["pooled"]["extrapolated"]
PY
"$py" "$src/scripts/pool_grids.py" "$tmp/pool.json" --out "$tmp/out" --bin "$bin" --jobs 1 > /dev/null 2> "$tmp/err" ||
  fail "pool_grids rerun: $(cat "$tmp/err")"
! grep -q "pool_grids: grid" "$tmp/err" || fail "a rerun ran a finished grid again: $(cat "$tmp/err")"

# A row pooled on grids of its own (e.g. grids under another run config): only those grids' trials, and a
# grid no row pools is not run.
cat > "$tmp/own.json" <<'JSON'
{"grids": {"one": "evaluate-1.json", "five": "evaluate-5.json", "unused": "evaluate-5.json"},
 "rows": [{"name": "alone on one", "models": ["run/model.h5"], "grids": ["one"]},
          {"name": "ensemble on both", "models": ["pair.json"], "grids": ["one", "five"]}]}
JSON
"$py" "$src/scripts/pool_grids.py" "$tmp/own.json" --out "$tmp/own" --bin "$bin" --jobs 1 > /dev/null 2> "$tmp/err" ||
  fail "pool_grids with rows' own grids: $(cat "$tmp/err")"
[ ! -e "$tmp/own/grids/unused" ] || fail "a grid no row pools was run"
"$py" - "$tmp/own" <<'PY' || fail "a row's own grids are not what it pools"
import json, os, sys
rows = {r["name"]: r for r in json.load(open(os.path.join(sys.argv[1], "table.json")))["rows"]}
assert rows["alone on one"]["pooled"]["grid"]["trials"] == 4, rows["alone on one"]["pooled"]["grid"]
assert list(rows["alone on one"]["per_grid"]) == ["one"], rows["alone on one"]["per_grid"]
assert rows["ensemble on both"]["pooled"]["grid"]["trials"] == 8
t = json.load(open(os.path.join(sys.argv[1], "grids", "five", "trials.json")))
assert [os.path.basename(m["file"]) for m in t["models"]] == ["pair.json"], t["models"]  # only the rows on it
PY
grep -q "| row | grid | each grid |" "$tmp/own/table.md" || fail "no 'each grid' column: $(head -8 "$tmp/own/table.md")"
sed 's|"grids": \["one"\]|"grids": ["two"]|' "$tmp/own.json" > "$tmp/bad_grid.json"
"$py" "$src/scripts/pool_grids.py" "$tmp/bad_grid.json" --out "$tmp/bad_grid" --bin "$bin" > /dev/null 2> "$tmp/err"
[ $? -eq 3 ] || fail "a row naming an unknown grid was not refused with exit 3"
grep -q "bad_grid.json: /rows/0/grids/0: no grid named 'two' in /grids" "$tmp/err" || fail "unclear error: $(cat "$tmp/err")"

sed 's|"run2/model.h5"\]|"run3/model.h5"]|' "$tmp/pool.json" > "$tmp/bad.json"
"$py" "$src/scripts/pool_grids.py" "$tmp/bad.json" --out "$tmp/bad" --bin "$bin" > /dev/null 2> "$tmp/err"
[ $? -eq 3 ] || fail "a missing model was not refused with exit 3"
grep -q "bad.json: /rows/0/models/1: no model file 'run3/model.h5'" "$tmp/err" || fail "unclear error: $(cat "$tmp/err")"
[ ! -e "$tmp/bad" ] || fail "a refused pool file left its output folder"
echo ok
