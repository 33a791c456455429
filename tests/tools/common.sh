# Shared by the tool tests (sourced): a temporary folder removed at exit, fail, and expect_error.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# expect_error CODE PATTERN OUTPUT -- command...: the command exits with CODE, says one line on stderr that
# contains PATTERN, and leaves nothing at OUTPUT.
expect_error() {
  local code=$1 pattern=$2 output=$3
  shift 4
  "$@" > /dev/null 2> "$tmp/err"
  local rc=$?
  [ $rc -eq "$code" ] || fail "$* exited $rc, expected $code: $(cat "$tmp/err")"
  grep -q -- "$pattern" "$tmp/err" || fail "unclear error for $*: $(cat "$tmp/err")"
  [ "$(wc -l < "$tmp/err")" -eq 1 ] || fail "error of $* is not one line: $(cat "$tmp/err")"
  [ ! -e "$output" ] || fail "$* left $output"
}

# tiny_model BIN_DIR: a tiny trained model at $tmp/run/model.h5 from 4 demonstrations (A at 3 s, C at 2 s,
# twice each; $tmp/demos.h5), their dataset ($tmp/dataset.h5, 2 phases) and 10 iterations of a 2 x 8 SI-TL
# (config $tmp/train.json).
tiny_model() {
  local bin=$1
  cat > "$tmp/record.json" <<'JSON'
{"grid": [{"task": "A", "completion_times_s": [3.0]}, {"task": "C", "completion_times_s": [2.0]}], "repetitions": 2, "seed": 3}
JSON
  echo '{"phase_offsets": 2}' > "$tmp/prepare.json"
  cat > "$tmp/train.json" <<'JSON'
{"layers": 2, "hidden": 8, "iterations": 10, "batch_size": 4, "validation_every": 10, "checkpoint_every": 10, "threads": 1}
JSON
  "$bin/tempo-record" --config "$tmp/record.json" --out "$tmp/demos.h5" --quiet > /dev/null || fail "tempo-record"
  "$bin/tempo-prepare" --config "$tmp/prepare.json" --in "$tmp/demos.h5" --out "$tmp/dataset.h5" > /dev/null \
    || fail "tempo-prepare"
  "$bin/tempo-train" --config "$tmp/train.json" --data "$tmp/dataset.h5" --out "$tmp/run" --quiet > /dev/null \
    || fail "tempo-train"
}

# write_fails REASON DIR CMD...: CMD writes under DIR (an older file DIR/out.h5 is put there first) and must
# fail as a failing disk does: exit 5, one line with REASON (strerror's words) and none of HDF5's own text,
# the older file's bytes kept, no temporary file left; DIR is emptied after.
write_fails() {
  local reason=$1 dir=$2
  shift 2
  head -c 20000 /dev/urandom > "$tmp/older"
  cp "$tmp/older" "$dir/out.h5"
  "$@" > /dev/null 2> "$tmp/err"
  local rc=$?
  [ $rc -eq 5 ] || fail "$* exited $rc ($reason), expected 5: $(cat "$tmp/err")"
  grep -q "$reason" "$tmp/err" || fail "no plain reason from $*: $(cat "$tmp/err")"
  [ "$(wc -l < "$tmp/err")" -eq 1 ] || fail "error of $* is not one line: $(cat "$tmp/err")"
  grep -q "errno\|file descriptor\|buf = " "$tmp/err" && fail "HDF5's text in the error of $*: $(cat "$tmp/err")"
  cmp -s "$tmp/older" "$dir/out.h5" || fail "$* changed the older file at the target"
  [ -z "$(find "$dir" -name '*.tmp.*')" ] || fail "$* left a temporary file: $(find "$dir" -name '*.tmp.*')"
  rm -rf "${dir:?}"/*
}
