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
