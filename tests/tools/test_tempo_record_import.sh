#!/usr/bin/env bash
# tempo-record import: a demonstration written as a device CSV log comes back unchanged (and with the pen
# tip and contact force estimated when the log lacks them); broken logs give exit 4, one clear line and
# no output.   usage: test_tempo_record_import.sh BIN_DIR PYTHON SOURCE_DIR
set -u
bin=$1/tempo-record
py=$2
src=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

echo '{"grid": [{"task": "B", "completion_times_s": [4.0]}], "repetitions": 1, "seed": 3}' > "$tmp/one.json"
"$bin" --config "$tmp/one.json" --out "$tmp/rec.h5" --quiet > /dev/null || fail "recording failed"
"$py" "$src/tests/tools/make_csv.py" "$tmp/rec.h5" demo_0 "$tmp/full.csv" || fail "make_csv failed"
"$py" "$src/tests/tools/make_csv.py" "$tmp/rec.h5" demo_0 "$tmp/nopen.csv" --no-pen || fail "make_csv failed"
"$bin" import --task B --time 4 --out "$tmp/imp.h5" "$tmp/full.csv" "$tmp/nopen.csv" > /dev/null || fail "import failed"
"$py" - "$tmp/rec.h5" "$tmp/imp.h5" <<'PY' || fail "imported data differ"
import sys, h5py, numpy as np
with h5py.File(sys.argv[1]) as a, h5py.File(sys.argv[2]) as b:
    assert b.attrs["source"] == "import"
    o, full, nopen = a["data/demo_0"], b["data/demo_0"], b["data/demo_1"]
    for ds in ("t_s", "primary/q_rad", "replica/tau_res_Nm", "replica/pen_tip_m", "replica/contact_force_N"):
        assert np.array_equal(o[ds][:], full[ds][:]), ds
    assert abs(full.attrs["measured_time_s"] - o.attrs["measured_time_s"]) < 1e-9
    # Estimated from the encoder angles and the reaction torque: close, not equal.
    assert np.abs(o["replica/pen_tip_m"][:] - nopen["replica/pen_tip_m"][:]).max() < 5e-4
    assert abs(nopen.attrs["measured_time_s"] - o.attrs["measured_time_s"]) < 0.1
PY

# A spreadsheet's "CSV UTF-8" export (byte order mark, quoted names) imports the same.
"$py" "$src/tests/tools/make_csv.py" "$tmp/rec.h5" demo_0 "$tmp/bom.csv" --bom-quoted || fail "make_csv failed"
"$bin" import --task B --time 4 --out "$tmp/bom.h5" "$tmp/bom.csv" > /dev/null || fail "import of a BOM, quoted header failed"
# --robot relative to data/, as schemas/recording.md writes it, from a folder without robots/.
(cd "$tmp" && "$bin" import --robot robots/touch.json --task B --time 4 --out "$tmp/rel.h5" "$tmp/full.csv" > /dev/null) \
  || fail "import --robot robots/touch.json (relative to data/) failed"
"$py" - "$tmp/imp.h5" "$tmp/bom.h5" <<'PY' || fail "the BOM, quoted header import differs"
import sys, h5py, numpy as np
with h5py.File(sys.argv[1]) as a, h5py.File(sys.argv[2]) as b:
    assert np.array_equal(a["data/demo_0/replica/q_rad"][:], b["data/demo_0/replica/q_rad"][:])
PY
# A log whose sample times jitter: refused as it is, imported with --resample onto the 1 kHz grid, where it
# is the original up to the interpolation. A gap of 20 samples is refused even then.
"$py" "$src/tests/tools/make_csv.py" "$tmp/rec.h5" demo_0 "$tmp/jitter.csv" --break jitter || fail "make_csv failed"
"$bin" import --task B --time 4 --out "$tmp/jit.h5" "$tmp/jitter.csv" 2> "$tmp/err"; rc=$?
[ $rc -eq 4 ] && grep -q "jitter.csv: line 3, column t_s: sample period" "$tmp/err" || fail "a jittered log without --resample: $rc $(cat "$tmp/err")"
"$bin" import --resample --task B --time 4 --out "$tmp/jit.h5" "$tmp/jitter.csv" > /dev/null || fail "import --resample failed"
"$py" - "$tmp/rec.h5" "$tmp/jit.h5" <<'PY' || fail "the resampled log is not the original"
import json, sys, h5py, numpy as np
with h5py.File(sys.argv[1]) as a, h5py.File(sys.argv[2]) as b:
    o, r = a["data/demo_0"], b["data/demo_0"]
    assert json.loads(b.attrs["config"])["resampled"] is True
    assert r["t_s"].shape == o["t_s"].shape, (r["t_s"].shape, o["t_s"].shape)
    assert np.allclose(r["t_s"][:], o["t_s"][:], atol=1e-9)
    # The samples were taken on the grid and stamped off it: each is moved by up to 0.3 ms, so an angle is
    # off by up to 0.3 ms times its speed.
    err = np.abs(r["replica/q_rad"][:] - o["replica/q_rad"][:]).max()
    bound = 3e-4 * np.abs(o["replica/dq_radps"][:]).max() + 1e-6
    assert 0 < err < bound, (err, bound)
PY
"$py" "$src/tests/tools/make_csv.py" "$tmp/rec.h5" demo_0 "$tmp/gap.csv" --break gap || fail "make_csv failed"
"$bin" import --resample --task B --time 4 --out "$tmp/gap.h5" "$tmp/gap.csv" 2> "$tmp/err"; rc=$?
[ $rc -eq 4 ] && grep -q "gap.csv: line 502, column t_s: a gap of 0.021 s, more than 10 sample periods" "$tmp/err" \
  && [ ! -e "$tmp/gap.h5" ] || fail "a log with a gap: $rc $(cat "$tmp/err")"
# A real device's logs come one condition per import; tempo-prepare takes several recordings as one dataset.
"$bin" import --task B --time 7 --out "$tmp/imp7.h5" "$tmp/full.csv" "$tmp/nopen.csv" > /dev/null || fail "import at 7 s failed"
"$(dirname "$bin")/tempo-prepare" --in "$tmp/imp.h5" "$tmp/imp7.h5" --out "$tmp/both.h5" > "$tmp/both.json" \
  || fail "tempo-prepare of two imported recordings failed"
"$py" - "$tmp/both.json" "$tmp/both.h5" "$tmp/imp.h5" "$tmp/imp7.h5" <<'PY' || fail "the dataset of two recordings is wrong"
import json, sys, h5py
summary = json.load(open(sys.argv[1]))
assert summary["demonstrations"] == 4, summary
with h5py.File(sys.argv[2]) as f:
    names = sorted({n.decode() if isinstance(n, bytes) else n for n in f["sequences/demo_names"][:]})
    assert names == [f"{sys.argv[3]}:demo_0", f"{sys.argv[3]}:demo_1", f"{sys.argv[4]}:demo_0", f"{sys.argv[4]}:demo_1"], names
    inputs = [i.decode() if isinstance(i, bytes) else i for i in f.attrs["inputs"]]
    assert inputs[0].startswith(sys.argv[3] + " ") and inputs[1].startswith(sys.argv[4] + " "), inputs
PY
"$(dirname "$bin")/tempo-prepare" --in "$tmp/imp.h5" "$tmp/imp.h5" --out "$tmp/twice.h5" 2> "$tmp/err"; rc=$?
[ $rc -eq 2 ] && grep -q "imp.h5 is given twice" "$tmp/err" && [ ! -e "$tmp/twice.h5" ] \
  || fail "the same recording twice: exit $rc: $(cat "$tmp/err")"

check_bad() {  # kind, expected text
  "$py" "$src/tests/tools/make_csv.py" "$tmp/rec.h5" demo_0 "$tmp/$1.csv" --break "$1" || fail "make_csv $1 failed"
  "$bin" import --task B --time 4 --out "$tmp/bad.h5" "$tmp/$1.csv" 2> "$tmp/err"; rc=$?
  [ $rc -eq 4 ] || fail "$1: exited $rc, expected 4: $(cat "$tmp/err")"
  grep -q "$2" "$tmp/err" || fail "$1: unclear error: $(cat "$tmp/err")"
  [ "$(wc -l < "$tmp/err")" -eq 1 ] || fail "$1: error is not one line"
  [ ! -e "$tmp/bad.h5" ] || fail "$1: output written"
}
check_bad nan "nan.csv: line 102, column primary_dq2_radps: expected a finite number, got \"nan\""
check_bad backwards "backwards.csv: line 202, column t_s: time does not increase (0.2 s then 0.151 s)"
check_bad rate "rate.csv: line 3, column t_s: sample period 0.002 s does not match rate_hz = 1000"
check_bad short-row "line 302: expected 31 values, got 30"
check_bad missing-column "missing column 'primary_tau_res1_Nm'"
check_bad misspelt-column "missing column 'primary_tau_res1_Nm' (columns not in the layout: \"primary_tau_rs1_Nm\")"
check_bad partial-tip "missing column 'pen_tip_x_m'"
: > "$tmp/empty.csv"
"$bin" import --task B --time 4 --out "$tmp/bad.h5" "$tmp/empty.csv" 2> "$tmp/err"; rc=$?
[ $rc -eq 4 ] || fail "empty file exited $rc"
"$bin" import --task D --time 4 --out "$tmp/bad.h5" "$tmp/full.csv" 2> /dev/null; rc=$?
[ $rc -eq 2 ] || fail "unknown task exited $rc, expected 2"
echo ok
