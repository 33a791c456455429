#!/usr/bin/env bash
# Timed tool runs: one training iteration of the paper's configuration (batch 100, eight LSTM layers of 50,
# SI-TL) on the same dataset, in one run: tempo-train with its fused LSTM layers (the default), tempo-train
# with torch::nn::LSTM (config "lstm": "libtorch": same binary, same process settings, same batches) and
# PyTorch from Python (Debian's python3-torch), at the default window (whole sequences from their start,
# about 580 steps) and at a fixed window of 200 steps, on 1 and 2 threads. Each figure is the mean over
# ITERATIONS iterations after one warm-up iteration. Also the machine's matrix-product throughput (OpenBLAS
# sgemm, 1000 x 1000 x 1000, as numpy calls it) on 1 and 2 threads, and the fused run's share of it.
# Prints a markdown table; with OUT_JSON, also writes its rows for scripts/bench_table.py.
#   usage: bench_train.sh BIN_DIR PYTHON DATASET [ITERATIONS] [OUT_JSON]
set -eu
bin=$1
py=$2
data=$3
n=${4:-3}
out_json=${5:-}
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo '[]' > "$tmp/rows.json"
field() { "$py" -c "import json,sys; print(json.load(sys.stdin)['$1'])"; }

# GFLOP/s of one sgemm of 1000^3 on T threads.
sgemm() {
  OPENBLAS_NUM_THREADS=$1 "$py" -c '
import numpy as np, time
a = np.random.rand(1000, 1000).astype(np.float32); b = a.copy(); c = a @ b
t = time.perf_counter()
for _ in range(20): np.matmul(a, b, out=c)
print(2e9 * 20 / (time.perf_counter() - t) / 1e9)'
}
declare -A peak
for threads in 1 2; do peak[$threads]=$(sgemm "$threads"); done

# FLOPs of the LSTM stacks' products in one iteration, for a batch of T steps: per layer 2 T B 4H (I + H)
# forward (input projections, recurrence), 2 T B 4H (I + 2H) backward (W_ih's and W_hh's gradients, the
# recurrence) and 2 T B 4H I for the input's gradient above the first layer. The first layer's input is the dataset's inputs plus the commands.
flops() {
  "$py" - "$data" "$1" <<'PY'
import sys, h5py
with h5py.File(sys.argv[1]) as f:
    F = f["sequences"]["inputs"].shape[1]
    length = f["sequences"]["length"][()]
T = int(sys.argv[2]) or int(length.max())
B, H, L = 100, 50, 8
total = 0
for l in range(L):
    I = F + 1 if l == 0 else H + (3 if l == L - 1 else 0)   # SI-TL: time first, task at the last layer
    total += 2 * T * B * 4 * H * (2 * I + 3 * H) + (2 * T * B * 4 * H * I if l > 0 else 0)
print(total)
PY
}

printf '| window | threads | tempo-train, fused s/it | tempo-train, torch::nn::LSTM s/it | PyTorch (Python) s/it | fused vs torch::nn::LSTM | fused vs Python | fused GFLOP/s (share of sgemm peak) |\n'
printf '|---|---|---|---|---|---|---|---|\n'
for window in 0 200; do
  for threads in 1 2; do
    for lstm in fused libtorch; do
      echo "{\"iterations\": $((n + 1)), \"window_steps\": $window, \"validation_every\": 1000000, \"checkpoint_every\": 1000000, \"threads\": $threads, \"lstm\": \"$lstm\"}" > "$tmp/c.json"
      "$bin/tempo-train" --config "$tmp/c.json" --data "$data" --out "$tmp/run" --quiet | field seconds_per_iteration > "$tmp/$lstm"
      rm -rf "$tmp/run"
    done
    "$py" "$here/bench_train_torch.py" "$data" --iterations "$n" --window "$window" --threads "$threads" \
      | field seconds_per_iteration > "$tmp/python"
    # Whole sequences: the batch is as long as its longest sequence, which varies; the longest in the
    # dataset is an upper bound of the FLOPs (so the throughput is at most what is printed).
    f=$(flops "$window")
    label=$([ "$window" -eq 0 ] && echo "whole sequences" || echo "$window steps")
    "$py" -c "
fu, lt, py, f, peak = $(cat "$tmp/fused"), $(cat "$tmp/libtorch"), $(cat "$tmp/python"), $f, ${peak[$threads]}
print(f'| $label | $threads | {fu:.3f} | {lt:.3f} | {py:.3f} | {lt/fu:.1f}x | {py/fu:.1f}x | {f/fu/1e9:.0f} ({f/fu/1e9/peak:.0%} of {peak:.0f}) |')
import json
rows = json.load(open('$tmp/rows.json'))
what = f'training iteration, paper config, $label, $threads thread(s)'
tempo = f'{fu:.3f} s ({f/fu/1e9:.0f} GFLOP/s, {f/fu/1e9/peak:.0%} of sgemm)'
rows.append({'benchmark': what, 'tempo': tempo, 'tempo_s': fu, 'reference': f'{lt:.3f} s [torch::nn::LSTM, tempo-train]', 'reference_s': lt})
rows.append({'benchmark': what, 'tempo': tempo, 'tempo_s': fu, 'reference': f'{py:.3f} s [PyTorch, Python]', 'reference_s': py})
json.dump(rows, open('$tmp/rows.json', 'w'))"
  done
done
if [ -n "$out_json" ]; then "$py" -c "import json,sys; json.dump({'rows': json.load(open(sys.argv[1]))}, open(sys.argv[2], 'w'), indent=1)" "$tmp/rows.json" "$out_json"; fi
