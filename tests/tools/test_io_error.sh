#!/usr/bin/env bash
# A disk that fails with an I/O error (EIO) in the middle of a write, made by a test library preloaded into
# the tools (fault_io.c: writes to the output's folder fail once a few kB went there): every tool that
# writes ends with exit 5 and one line naming the target and the reason in plain words, no crash at exit, no
# HDF5 error stack; an older file at the target keeps its bytes and no temporary file is left. Runs as any
# user (the full disk of test_disk_full.sh needs root).
#   usage: test_io_error.sh BIN_DIR PYTHON FAULT_LIBRARY
set -u
bin=$1
lib=$3
source "$(dirname "$0")/common.sh"

tiny_model "$bin"
model=$tmp/run/model.h5 dataset=$tmp/dataset.h5 demos=$tmp/demos.h5
"$2" "$(dirname "$0")/make_csv.py" "$demos" demo_0 "$tmp/log.csv" || fail "make_csv"
echo '{"tasks": ["A"], "completion_times_s": [2], "extrapolation_times_s": [], "trials": 1}' > "$tmp/grid.json"
eio=$tmp/eio
mkdir -p "$eio"

# Under AddressSanitizer (make test-sanitize) its runtime must come first among the preloaded libraries.
asan=$(ldd "$bin/tempo-record" | awk '/libasan/ {print $3}')
preload="${asan:+$asan }$lib"
# eio CMD...: the command writes $eio/out.h5 (or a folder under $eio) and must fail as a failing disk does.
eio() { write_fails "Input/output error" "$eio" env LD_PRELOAD="$preload" TEMPO_FAULT_PATH="$eio/" TEMPO_FAULT_AFTER=4096 "$@"; }
# The library works: the same write without it succeeds, with it fails.
"$bin/tempo-record" --quiet --config "$tmp/record.json" --out "$eio/ok.h5" > /dev/null || fail "tempo-record alone"
rm -f "$eio/ok.h5"
eio "$bin/tempo-record" --quiet --config "$tmp/record.json" --out "$eio/out.h5"
eio "$bin/tempo-record" import --task A --time 3 --out "$eio/out.h5" "$tmp/log.csv"
eio "$bin/tempo-prepare" --config "$tmp/prepare.json" --in "$demos" --out "$eio/out.h5"
eio "$bin/tempo-run" --task A --time 2 --model "$model" --out "$eio/out.h5"
eio "$bin/tempo-bilateral" --out "$eio/out.h5"
eio "$bin/tempo-evaluate" offline --model "$model" --data "$dataset" --out "$eio/out.h5"
eio "$bin/tempo-evaluate" --quiet --config "$tmp/grid.json" --model "$model" --out "$eio/grid"
eio "$bin/tempo-train" --quiet --config "$tmp/train.json" --data "$dataset" --out "$eio/run"
echo "ok"
