#!/usr/bin/env bash
# End-to-end check of tempo-run on a tiny trained model: a rollout of the judge's time limit plus the margin,
# at the model rate, written in the recording layout with finite values and the model named among its inputs,
# a JSON summary that parses, and bad input that gives one clear line, the documented exit code and no output.
#   usage: test_tempo_run.sh BIN_DIR PYTHON
set -u
bin=$1
py=$2
source "$(dirname "$0")/common.sh"

"$bin/tempo-run" --help | grep -q -- "--realtime" || fail "tempo-run --help does not list --realtime"

tiny_model "$bin"

"$bin/tempo-run" --model "$tmp/run/model.h5" --task A --time 2.0 --out "$tmp/rollout.h5" > "$tmp/run.out" \
  || fail "tempo-run exited non-zero: $(cat "$tmp/run.out")"
# A model of 10 iterations commands poses far from the letter, which the shipped safety limits may hold in
# place (a complete rollout all the same); with the workspace and range checks relaxed it runs to the end.
echo '{"safety": {"below_paper_m": 0.2, "output_margin": 100}}' > "$tmp/relaxed.json"
"$bin/tempo-run" --config "$tmp/relaxed.json" --model "$tmp/run/model.h5" --task A --time 2.0 \
  --out "$tmp/relaxed.h5" > "$tmp/relaxed.out" || fail "tempo-run --config relaxed.json exited non-zero: $(cat "$tmp/relaxed.out")"
"$py" - "$tmp" <<'PY' || fail "the rollout or its summary does not parse or holds insane values"
import json, math, sys, h5py, numpy as np
tmp = sys.argv[1]
REASONS = ("ok", "unfinished", "not recognisable", "wrong letter", "wrong order", "stall")
HOLDS = ("non-finite prediction", "prediction out of range", "command outside the workspace", "torque limit")
for name, out, held_ok in (("run", "rollout", True), ("relaxed", "relaxed", False)):
    s = json.load(open(f"{tmp}/{name}.out"))
    assert s["task"] == "A" and s["commanded_time_s"] == 2.0, s
    assert s["reason"] in REASONS and s["verdict"]["reason"] == s["reason"], s
    # The judge's time limit (2 x T + 2 s) plus the run config's margin of 0.5 s, the model stepped at 50 Hz
    # until any safe hold.
    assert abs(s["duration_s"] - 6.5) < 1e-9, s
    hold = s["safe_hold"]
    if hold is None:
        assert s["model_steps"] == 325, s
    else:
        assert held_ok, f"{name}: unexpected safe hold {hold}"
        assert hold["reason"] in HOLDS and 0 <= hold["at_s"] < 6.5, s
        assert s["model_steps"] == math.floor(hold["at_s"] * 50 + 1e-9) + 1, s
    with h5py.File(f"{tmp}/{out}.h5") as f:
        assert f.attrs["tempo_kind"] == "recording" and f.attrs["source"] == "rollout", dict(f.attrs)
        made = json.loads(f.attrs["config"])
        assert made["tool"] == "tempo-run" and made["seed"] == 0 and made["task"] == "A", made
        assert list(f["data"].keys()) == ["demo_0"], list(f["data"].keys())
        d = f["data/demo_0"]
        t = d["t_s"][()]
        assert t.shape == (6500,) and np.all(np.isfinite(t)) and np.all(np.diff(t) > 0), t.shape
        for field in ("replica/q_rad", "primary/q_rad"):
            v = d[field][()]
            assert v.shape == (6500, 3) and np.all(np.isfinite(v)), (name, field, v.shape)
        assert d.attrs["task"] == "A", dict(d.attrs)
        inputs = [x.decode() if isinstance(x, bytes) else str(x) for x in np.atleast_1d(f.attrs["inputs"])]
        assert any(x.startswith(f"{tmp}/run/model.h5 ") for x in inputs), inputs
        assert [x.split(" ")[0] for x in inputs[2:]] == ["robots/touch.json", "letters/A.json"], inputs
        assert d.attrs["contact_lost_ticks"] == -1, dict(d.attrs)
PY


expect_error 4 "dataset.h5: /tempo_kind: expected a tempo model file, got 'dataset'" "$tmp/bad.h5" -- \
  "$bin/tempo-run" --model "$tmp/dataset.h5" --task A --time 2.0 --out "$tmp/bad.h5"
expect_error 2 "not in {A,B,C}" "$tmp/bad.h5" -- \
  "$bin/tempo-run" --model "$tmp/run/model.h5" --task D --time 2.0 --out "$tmp/bad.h5"
expect_error 4 "model.h5: /trained_times: the model was not trained for task 'B' (no training data for it)" \
  "$tmp/bad.h5" -- "$bin/tempo-run" --model "$tmp/run/model.h5" --task B --time 2.0 --out "$tmp/bad.h5"
echo '{"realtime": true}' > "$tmp/badrun.json"
expect_error 3 "badrun.json: /realtime: unknown key" "$tmp/bad.h5" -- \
  "$bin/tempo-run" --config "$tmp/badrun.json" --model "$tmp/run/model.h5" --task A --time 2.0 --out "$tmp/bad.h5"
expect_error 4 "missing.h5: no such file" "$tmp/bad.h5" -- \
  "$bin/tempo-run" --model "$tmp/missing.h5" --task A --time 2.0 --out "$tmp/bad.h5"
expect_error 2 "tempo-run: --model is required" "$tmp/bad.h5" -- "$bin/tempo-run" --task A --time 2.0 --out "$tmp/bad.h5"

# Playback: the demonstrations (A at 3 s, C at 2 s) played at 2 and 3 s, two of each; the ones the judge
# passes are written as a recording at the times they were played at, which tempo-prepare takes beside the
# demonstrations.
"$bin/tempo-run" playback --demos "$tmp/demos.h5" --times 2,3 --per-time 2 --out "$tmp/playbacks.h5" --quiet \
  > "$tmp/playback.out" || fail "tempo-run playback exited non-zero: $(cat "$tmp/playback.out")"
"$py" - "$tmp" <<'PY' || fail "the playbacks or their summary do not parse or do not agree"
import json, sys, h5py
tmp = sys.argv[1]
s = json.load(open(f"{tmp}/playback.out"))
assert s["played"] == 8 and s["written"] == s["passed"] and 0 < s["passed"] == 8 - len(s["failed"]), s
with h5py.File(f"{tmp}/playbacks.h5", "r") as f:
    assert f.attrs["source"] in ("playback", b"playback"), dict(f.attrs)
    groups = [f["data"][g] for g in f["data"]]
    assert len(groups) == s["written"], len(groups)
    played = sorted((g.attrs["task"] if isinstance(g.attrs["task"], str) else g.attrs["task"].decode(),
                     float(g.attrs["commanded_time_s"])) for g in groups)
    assert set(played) <= {("A", 2.0), ("A", 3.0), ("C", 2.0), ("C", 3.0)}, played
PY
"$bin/tempo-prepare" --in "$tmp/demos.h5" "$tmp/playbacks.h5" --out "$tmp/with_playbacks.h5" > /dev/null \
  || fail "tempo-prepare does not take the playbacks"
expect_error 4 "dataset.h5: /tempo_kind" "$tmp/bad.h5" -- \
  "$bin/tempo-run" playback --demos "$tmp/dataset.h5" --out "$tmp/bad.h5"
expect_error 2 "--model: is the rollout's" "$tmp/bad.h5" -- \
  "$bin/tempo-run" --model "$tmp/run/model.h5" playback --demos "$tmp/demos.h5" --out "$tmp/bad.h5"
expect_error 2 "--times" "$tmp/bad.h5" -- \
  "$bin/tempo-run" playback --demos "$tmp/demos.h5" --times 0 --out "$tmp/bad.h5"

# Correct: the record grid (A at 3 s, C at 2 s, twice) recorded again with the tiny model in the loop and the
# operator on the primary, every demonstration written, which tempo-prepare takes beside the demonstrations.
# With the workspace and range checks relaxed the model keeps the replica to the end.
"$bin/tempo-run" --config "$tmp/relaxed.json" correct --model "$tmp/run/model.h5" --record "$tmp/record.json" \
  --share 0.5 --out "$tmp/corrected.h5" --quiet > "$tmp/correct.out" \
  || fail "tempo-run correct exited non-zero: $(cat "$tmp/correct.out")"
"$py" - "$tmp" <<'PY' || fail "the corrected recording or its summary do not parse or do not agree"
import json, sys, h5py, numpy as np
tmp = sys.argv[1]
s = json.load(open(f"{tmp}/correct.out"))
assert s["recorded"] == 4 and 0 <= s["passed"] <= 4 and s["share"] == 0.5 and s["handed_back"] == [], s
with h5py.File(f"{tmp}/corrected.h5", "r") as f, h5py.File(f"{tmp}/demos.h5", "r") as g:
    assert f.attrs["source"] in ("corrected", b"corrected"), dict(f.attrs)
    made = json.loads(f.attrs["config"])
    assert made["tool"] == "tempo-run correct" and made["share"] == 0.5, made
    assert sorted(f["data"]) == sorted(g["data"]), (list(f["data"]), list(g["data"]))
    for k in f["data"]:
        a, b = f["data"][k], g["data"][k]
        # The operator's plan is the same; the replica moves otherwise, the model commanding half of it.
        assert a["t_s"].shape == b["t_s"].shape, k
        assert not np.array_equal(a["replica/q_rad"][()], b["replica/q_rad"][()]), k
PY
"$bin/tempo-prepare" --in "$tmp/demos.h5" "$tmp/corrected.h5" --out "$tmp/with_corrected.h5" > /dev/null \
  || fail "tempo-prepare does not take the corrected recording"
expect_error 2 "--share" "$tmp/bad.h5" -- \
  "$bin/tempo-run" correct --model "$tmp/run/model.h5" --record "$tmp/record.json" --share 1.5 --out "$tmp/bad.h5"
expect_error 2 "is the input --model" "$tmp/run/model.h5.bak" -- \
  "$bin/tempo-run" correct --model "$tmp/run/model.h5" --out "$tmp/run/model.h5"
expect_error 4 "model.h5: /trained_times: the model was not trained for task 'B'" "$tmp/bad.h5" -- \
  "$bin/tempo-run" correct --model "$tmp/run/model.h5" --out "$tmp/bad.h5"
echo "ok"
