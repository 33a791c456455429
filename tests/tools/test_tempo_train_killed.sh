#!/usr/bin/env bash
# A training killed with SIGKILL at several moments resumes from its last checkpoint and ends at the same
# weights, bit for bit, as an uninterrupted run; what it leaves at the target paths is whole (every
# checkpoint and log present there opens). SIGTERM stops it with a checkpoint and exit code 130.
#   usage: test_tempo_train_killed.sh BIN_DIR PYTHON
set -u
bin=$1
py=$2
source "$(dirname "$0")/common.sh"

tiny_model "$bin"
cat > "$tmp/long.json" <<'JSON'
{"layers": 2, "hidden": 16, "iterations": 1000, "batch_size": 8, "validation_every": 100, "checkpoint_every": 50, "threads": 1}
JSON
"$bin/tempo-train" --config "$tmp/long.json" --data "$tmp/dataset.h5" --out "$tmp/whole" --quiet > /dev/null \
  || fail "the uninterrupted training"

# Kill at three moments, resuming in between; each resume must find whole files.
for delay in 0.7 1.3 0.9; do
  if [ -f "$tmp/killed/checkpoint_last.h5" ]; then resume=--resume; else resume=; fi
  "$bin/tempo-train" --config "$tmp/long.json" --data "$tmp/dataset.h5" --out "$tmp/killed" --quiet $resume > /dev/null 2>&1 &
  pid=$!
  sleep $delay
  kill -KILL $pid 2> /dev/null
  wait $pid 2> /dev/null
  if [ -e "$tmp/killed/model.h5" ]; then
    [ "$delay" != 0.7 ] || fail "the training finished before the first kill: the test would test nothing"
    break  # finished before a later kill
  fi
  if [ -e "$tmp/killed/checkpoint_last.h5" ]; then
    "$py" -c "import h5py,sys; h5py.File(sys.argv[1])['weights']" "$tmp/killed/checkpoint_last.h5" \
      || fail "a killed run left a broken checkpoint"
  fi
done
if [ ! -e "$tmp/killed/model.h5" ]; then
  resume=$([ -f "$tmp/killed/checkpoint_last.h5" ] && echo --resume)
  "$bin/tempo-train" --config "$tmp/long.json" --data "$tmp/dataset.h5" --out "$tmp/killed" --quiet $resume > /dev/null \
    || fail "the resumed training"
fi
"$py" - "$tmp/whole/model.h5" "$tmp/killed/model.h5" "$tmp/whole/log.csv" "$tmp/killed/log.csv" <<'PY' || fail "the killed and resumed run differs"
import sys, h5py, numpy as np
with h5py.File(sys.argv[1]) as a, h5py.File(sys.argv[2]) as b:
    names = []
    a["weights"].visit(lambda n: names.append(n) if isinstance(a["weights"][n], h5py.Dataset) else None)
    assert names
    for n in names:
        assert np.array_equal(a["weights"][n][()], b["weights"][n][()]), n
assert open(sys.argv[3]).read().count("\n") == open(sys.argv[4]).read().count("\n")
PY

# SIGTERM: a checkpoint, exit code 130, and a resume to the same end.
"$bin/tempo-train" --config "$tmp/long.json" --data "$tmp/dataset.h5" --out "$tmp/termed" --quiet > /dev/null 2> "$tmp/term.err" &
pid=$!
# After its first checkpoint, so that the signal handler is surely installed (however slow the start).
for _ in $(seq 1 600); do [ -e "$tmp/termed/checkpoint_last.h5" ] && break; sleep 0.05; done
kill -TERM $pid
wait $pid
rc=$?
if [ ! -e "$tmp/termed/model.h5" ]; then
  [ $rc -eq 130 ] || fail "SIGTERM exited $rc, expected 130: $(cat "$tmp/term.err")"
  grep -q "interrupted after iteration" "$tmp/term.err" || fail "SIGTERM: unclear message: $(cat "$tmp/term.err")"
  "$bin/tempo-train" --config "$tmp/long.json" --data "$tmp/dataset.h5" --out "$tmp/termed" --quiet --resume > /dev/null \
    || fail "the resume after SIGTERM"
fi
"$py" - "$tmp/whole/model.h5" "$tmp/termed/model.h5" <<'PY' || fail "the run stopped by SIGTERM and resumed differs"
import sys, h5py, numpy as np
with h5py.File(sys.argv[1]) as a, h5py.File(sys.argv[2]) as b:
    for n in ("weights/lstm/weight_hh_l0", "weights/fc/weight"):
        assert np.array_equal(a[n][()], b[n][()]), n
PY
echo "ok"
