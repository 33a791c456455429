#!/usr/bin/env bash
# A disk that fills up in the middle of a write: every tool that writes ends with exit 5 and one line naming
# the target and the reason in plain words (no crash at exit: HDF5 once segfaulted in its own clean-up after
# a failed close, exit 139; no HDF5 error stack), an older file at the target keeps its bytes, and no
# temporary file is left. Needs a small tmpfs, so it runs as root where mount is allowed; skipped otherwise
# (exit 77, ctest's SKIP_RETURN_CODE).
#   usage: test_disk_full.sh BIN_DIR PYTHON
set -u
bin=$1
source "$(dirname "$0")/common.sh"

full=$tmp/full
mkdir -p "$full"
if [ "$(id -u)" -ne 0 ] || ! mount -t tmpfs -o size=64k tmpfs "$full" 2> /dev/null; then
  echo "skipped: mounting a 64 kB tmpfs needs root (and a system that allows mount)"
  exit 77
fi
trap 'umount "$full" 2> /dev/null; rm -rf "$tmp"' EXIT

tiny_model "$bin"
model=$tmp/run/model.h5 dataset=$tmp/dataset.h5 demos=$tmp/demos.h5
"$2" "$(dirname "$0")/make_csv.py" "$demos" demo_0 "$tmp/log.csv" || fail "make_csv"
echo '{"tasks": ["A"], "completion_times_s": [2], "extrapolation_times_s": [], "trials": 1}' > "$tmp/grid.json"

# full CMD...: the command writes $full/out.h5 (or a folder under $full) and must fail as a full disk does.
full() { write_fails "No space left on device" "$full" "$@"; }
full "$bin/tempo-record" --quiet --config "$tmp/record.json" --out "$full/out.h5"
full "$bin/tempo-record" import --task A --time 3 --out "$full/out.h5" "$tmp/log.csv"
full "$bin/tempo-prepare" --config "$tmp/prepare.json" --in "$demos" --out "$full/out.h5"
full "$bin/tempo-run" --task A --time 2 --model "$model" --out "$full/out.h5"
full "$bin/tempo-bilateral" --out "$full/out.h5"
full "$bin/tempo-evaluate" offline --model "$model" --data "$dataset" --out "$full/out.h5"
full "$bin/tempo-evaluate" --quiet --config "$tmp/grid.json" --model "$model" --out "$full/grid"
# A training's checkpoint fills the disk: exit 5, and its folder holds no half-written file.
full "$bin/tempo-train" --quiet --config "$tmp/train.json" --data "$dataset" --out "$full/run"

# A read-only file system (EROFS): the error names the output the user gave, never a probe file of tempo's.
ro=$tmp/ro
mkdir -p "$ro"
mount -t tmpfs -o ro,size=64k tmpfs "$ro" || fail "cannot mount a read-only tmpfs"
trap 'umount "$full" "$ro" 2> /dev/null; rm -rf "$tmp"' EXIT
readonly_fs() {  # readonly_fs TARGET CMD...
  local target=$1
  shift
  "$@" > /dev/null 2> "$tmp/err"
  local rc=$?
  [ $rc -eq 5 ] || fail "$* exited $rc on a read-only file system, expected 5: $(cat "$tmp/err")"
  grep -q "^[a-z-]*: error: $target: cannot create the .*: Read-only file system$" "$tmp/err" \
    || fail "unclear error for $*: $(cat "$tmp/err")"
  grep -q "tempo-probe" "$tmp/err" && fail "a probe file named by $*: $(cat "$tmp/err")"
  [ "$(wc -l < "$tmp/err")" -eq 1 ] || fail "error of $* is not one line: $(cat "$tmp/err")"
}
readonly_fs "$ro/run" "$bin/tempo-train" --quiet --config "$tmp/train.json" --data "$dataset" --out "$ro/run"
readonly_fs "$ro/grid" "$bin/tempo-evaluate" --quiet --config "$tmp/grid.json" --model "$model" --out "$ro/grid"
readonly_fs "$ro/out.h5" "$bin/tempo-record" --quiet --config "$tmp/record.json" --out "$ro/out.h5"
readonly_fs "$ro/out.h5" "$bin/tempo-run" --task A --time 2 --model "$model" --out "$ro/out.h5"
echo "ok"
