#!/usr/bin/env bash
# Timed tool runs: the default evaluation grid (data/configs/evaluate.json: A, B, C x 2..10 s x 5 trials and
# the extrapolated 1, 11, 12 s; 180 trials, each the replica simulated at 1 kHz with the model in the loop,
# first-trial rollouts written) of one model of the paper's size, on 1 thread and on every hardware thread.
# The model is trained briefly (300 iterations on 2 s windows, under a minute): its weights change what it
# draws, not what a trial costs, unless it is safe-held (the model is then no longer stepped, so the safe
# holds are printed; an untrained model is held at once, this one was not: 0 of 180). The reference is real time: the simulated
# seconds of the grid. Writes rows for scripts/bench_table.py.
#   usage: bench_grid.sh BIN_DIR PYTHON DATASET OUT_JSON
set -eu
bin=$1
py=$2
data=$3
out_json=$4
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo '{"iterations": 300, "validation_every": 300, "checkpoint_every": 300, "window_steps": 100, "window_start": "random"}' > "$tmp/train.json"
"$bin/tempo-train" --config "$tmp/train.json" --data "$data" --out "$tmp/model" --quiet > /dev/null
echo '[]' > "$tmp/rows.json"
for jobs in 1 0; do
  rm -rf "$tmp/grid"
  t0=$(date +%s.%N)
  "$bin/tempo-evaluate" --model "$tmp/model/model.h5" --out "$tmp/grid" --jobs "$jobs" --quiet > /dev/null
  t1=$(date +%s.%N)
  "$py" - "$tmp/grid/trials.json" "$t0" "$t1" "$jobs" "$tmp/rows.json" <<'PY'
import json, os, sys
trials = json.load(open(sys.argv[1]))["trials"]
wall = float(sys.argv[3]) - float(sys.argv[2])
simulated = sum(t["simulated_s"] for t in trials)
held = sum(1 for t in trials if t["safe_hold"])
threads = "1 thread" if sys.argv[4] == "1" else f"{os.cpu_count()} threads"
rows = json.load(open(sys.argv[5]))
rows.append({"benchmark": f"evaluation grid of one 8x50 model, {len(trials)} trials, {threads} (tempo-evaluate)",
             "tempo": f"{wall:.2f} s ({simulated / wall:.0f}x real time; {held} safe holds)", "tempo_s": wall,
             "reference": f"{simulated:.0f} s [real time, the simulated seconds]", "reference_s": simulated})
json.dump(rows, open(sys.argv[5], "w"))
PY
done
"$py" -c "import json,sys; json.dump({'rows': json.load(open(sys.argv[1]))}, open(sys.argv[2], 'w'), indent=1)" "$tmp/rows.json" "$out_json"
