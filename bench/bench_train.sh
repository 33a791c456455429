#!/usr/bin/env bash
# Timed tool runs: one training iteration of the paper's configuration (batch 100, eight LSTM layers of 50,
# SI-TL) in tempo-train (libtorch, C++) and in PyTorch from Python, on the same dataset, in one run, at the
# default window (whole sequences from their start) and at a fixed window of 200 steps.
#   usage: bench_train.sh BIN_DIR PYTHON DATASET [ITERATIONS]
set -eu
bin=$1
py=$2
data=$3
n=${4:-5}
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '| window | tempo-train (libtorch) s/it | PyTorch (Python) s/it | ratio |\n|---|---|---|---|\n'
for window in 0 200; do
  # Validation and checkpoints are not in the iteration time; tempo's figure includes its first iteration,
  # Python's does not (it runs one warm-up iteration more).
  echo "{\"iterations\": $((n + 1)), \"window_steps\": $window, \"validation_every\": 1000000, \"checkpoint_every\": 1000000}" > "$tmp/c.json"
  tempo=$("$bin/tempo-train" --config "$tmp/c.json" --data "$data" --out "$tmp/run$window" --quiet \
          | "$py" -c 'import json,sys; print(json.load(sys.stdin)["seconds_per_iteration"])')
  torch=$("$py" "$here/bench_train_torch.py" "$data" --iterations "$n" --window "$window" \
          | "$py" -c 'import json,sys; print(json.load(sys.stdin)["seconds_per_iteration"])')
  label=$([ "$window" -eq 0 ] && echo "whole sequences" || echo "$window steps")
  "$py" -c "print(f'| $label | {$tempo:.3f} | {$torch:.3f} | {$torch/$tempo:.2f}x |')"
done
