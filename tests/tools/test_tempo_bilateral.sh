#!/usr/bin/env bash
# End-to-end check of tempo-bilateral: help, a good run writing a readable recording, and bad inputs that
# must give one clear line and the documented exit code without writing output.
# usage: test_tempo_bilateral.sh BIN_DIR PYTHON
set -u
bin=$1/tempo-bilateral
py=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$bin" --help > "$tmp/help" || fail "--help exited non-zero"
grep -q -- "--config" "$tmp/help" || fail "--help does not list --config"

"$bin" --out "$tmp/log.h5" > "$tmp/summary.json" || fail "good run exited non-zero"
"$py" - "$tmp/summary.json" "$tmp/log.h5" <<'PY' || fail "outputs do not parse or hold insane values"
import json, sys, h5py
s = json.load(open(sys.argv[1]))
assert 0 < s["tracking_rms_free_mrad"] < 5, s
assert 0.1 < s["contact_force_mean_N"] < 2, s
with h5py.File(sys.argv[2]) as f:
    assert f.attrs["tempo_kind"] == "recording"
    assert f["data/demo_0/replica/q_rad"].shape[1] == 3
    assert "tempo-bilateral" in f.attrs["config"]
PY

echo '{"plant_substep": 4}' > "$tmp/bad.json"
"$bin" --config "$tmp/bad.json" --out "$tmp/bad.h5" 2> "$tmp/err"; rc=$?
[ $rc -eq 3 ] || fail "a bad config exited $rc, expected 3"
grep -q "bad.json: /plant_substep: unknown key" "$tmp/err" || fail "unclear error: $(cat "$tmp/err")"
[ "$(wc -l < "$tmp/err")" -eq 1 ] || fail "error is not one line"
[ ! -e "$tmp/bad.h5" ] || fail "output written despite a bad config"

"$bin" --config "$tmp/missing.json" 2> "$tmp/err"; rc=$?
[ $rc -eq 3 ] || fail "a missing config exited $rc, expected 3"
grep -q "missing.json: no such file" "$tmp/err" || fail "unclear error: $(cat "$tmp/err")"

"$bin" --hand-stiffness -1 2> "$tmp/err"; rc=$?
[ $rc -eq 2 ] || fail "a bad option exited $rc, expected 2"

"$bin" --out /nonexistent-dir/x.h5 > /dev/null 2> "$tmp/err"; rc=$?
[ $rc -eq 5 ] || fail "an unwritable output exited $rc, expected 5: $(cat "$tmp/err")"
echo "ok"
