#!/usr/bin/env bash
# End-to-end check of tempo-record on a tiny grid: help, a run whose outputs parse and hold sane values,
# reproducibility from the seed, and bad input that gives one clear line, the documented exit code and no
# output file.   usage: test_tempo_record.sh BIN_DIR PYTHON
set -u
bin=$1/tempo-record
py=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$bin" --help | grep -q -- "--config" || fail "--help does not list --config"
cat > "$tmp/tiny.json" <<'JSON'
{"grid": [{"task": "C", "completion_times_s": [2.0]}, {"task": "A", "completion_times_s": [3.0]}], "repetitions": 1, "seed": 5}
JSON
"$bin" --config "$tmp/tiny.json" --out "$tmp/a.h5" --quiet > "$tmp/summary.json" || fail "good run exited non-zero"
# A judge that takes 50 N for contact sees no stroke, so no completion time; the summary says so instead
# of averaging the -1 that stands for it.
echo '{"judge": {"contact_force_N": 50}, "grid": [{"task": "C", "completion_times_s": [2.0]}], "repetitions": 1}' > "$tmp/nopaper.json"
"$bin" --config "$tmp/nopaper.json" --out "$tmp/nopaper.h5" --quiet > "$tmp/nopaper_summary.json" || fail "a run without paper exited non-zero"
"$py" - "$tmp/nopaper_summary.json" <<'PY' || fail "a demonstration without a completion time is averaged"
import json, sys
c = json.load(open(sys.argv[1]))["conditions"][0]
assert c["untimed_demos"] == 1 and c["measured_time_mean_s"] is None and c["worst_relative_error"] is None, c
assert c["judged_ok"] == 0 and c["judged_failed"] == {"unfinished": 1}, c
PY
"$py" "$(dirname "$0")/../../scripts/summarise_record.py" "$tmp/nopaper_summary.json" | grep -q "(1 without a completion time)" \
  || fail "summarise_record.py on a condition without a completion time"
"$bin" --config "$tmp/tiny.json" --out "$tmp/b.h5" --quiet > /dev/null || fail "second run exited non-zero"
"$py" - "$tmp/summary.json" "$tmp/a.h5" "$tmp/b.h5" <<'PY' || fail "outputs do not parse, hold insane values or differ between runs"
import json, sys, h5py, numpy as np
s = json.load(open(sys.argv[1]))
assert s["demonstrations"] == 2, s
for c in s["conditions"]:
    assert abs(c["measured_time_mean_s"] - c["commanded_time_s"]) < 0.3 * c["commanded_time_s"], c
    assert c["judged_ok"] == 1 and c["judged_failed"] == {}, c
with h5py.File(sys.argv[2]) as a, h5py.File(sys.argv[3]) as b:
    assert a.attrs["tempo_kind"] == "recording" and a.attrs["rate_hz"] == 1000
    assert "tiny.json" in a.attrs["inputs"][0]
    for name in ("demo_0", "demo_1"):
        ga, gb = a["data"][name], b["data"][name]
        assert ga.attrs["task"] in ("A", "C")
        for ds in ("t_s", "replica/q_rad", "primary/tau_res_Nm", "replica/contact_force_N"):
            assert np.array_equal(ga[ds][:], gb[ds][:]), ds
        assert ga["replica/contact_force_N"][:, 2].max() > 0.2
PY

echo '{"grid": [{"task": "D", "completion_times_s": [3.0]}]}' > "$tmp/bad.json"
"$bin" --config "$tmp/bad.json" --out "$tmp/bad.h5" 2> "$tmp/err"; rc=$?
[ $rc -eq 3 ] || fail "a bad config exited $rc, expected 3"
grep -q 'bad.json: /grid/0/task: expected one of A, B, C, got "D"' "$tmp/err" || fail "unclear error: $(cat "$tmp/err")"
[ "$(wc -l < "$tmp/err")" -eq 1 ] || fail "error is not one line"
[ ! -e "$tmp/bad.h5" ] || fail "output written despite a bad config"

"$bin" --config "$tmp/tiny.json" 2> "$tmp/err"; rc=$?
[ $rc -eq 2 ] || fail "a missing --out exited $rc, expected 2"
"$bin" --config "$tmp" --out "$tmp/x.h5" 2> "$tmp/err"; rc=$?
[ $rc -eq 3 ] || fail "a directory as config exited $rc, expected 3"
grep -q "is a directory" "$tmp/err" || fail "unclear error: $(cat "$tmp/err")"
echo ok
