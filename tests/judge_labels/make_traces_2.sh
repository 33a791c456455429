#!/usr/bin/env bash
# The second collection (2026-12-22), appended to traces.h5 under new ids: 72 slow demonstrations (7 to
# 12 s, two of each letter and command, half from each operator: data/studies/record-every-command.json and
# record-steady-every-command.json, the groups in configs/slow-demos-*.txt) and 72 rollouts of the default
# grid (data/configs/evaluate-paper.json, the first trial of every condition) of a committed model and of an
# ensemble of two (models/quick-rate6-phase-ema/: SI-TI-s1/model_last.h5, ensemble-last.json). About a minute.
# usage: tests/judge_labels/make_traces_2.sh [WORKDIR] (default out/judge_labels), from the repository root,
# after make_traces.sh (which calls it) has made the first collection.
source tests/judge_labels/paths.sh "$@"
for r in record-every-command record-steady-every-command; do
  [ -f "$W/$r.h5" ] || $B/tempo-record --config data/studies/$r.json --out "$W/$r.h5" --quiet > /dev/null
done
E=models/quick-rate6-phase-ema
[ -f "$W/grid-ema/summary.json" ] ||
  $B/tempo-evaluate --config data/configs/evaluate-paper.json --model $E/SI-TI-s1/model_last.h5 $E/ensemble-last.json \
    --out "$W/grid-ema" --quiet > /dev/null
args=("demonstration, slow (minimum-jerk operator)=$W/record-every-command.h5::$(cat $C/slow-demos-minimum-jerk.txt)"
      "demonstration, slow (steady operator)=$W/record-steady-every-command.h5::$(cat $C/slow-demos-steady.txt)")
for f in "$W/grid-ema/rollouts/SI-TI#2"/*.h5; do args+=("model (3 x 64, moving average, ensemble of two)=$f"); done
for f in "$W/grid-ema/rollouts/SI-TI"/*.h5; do args+=("model (3 x 64, moving average)=$f"); done
$PY scripts/judge_labels.py collect tests/judge_labels/traces.h5 "${args[@]}" --append --seed 21
tests/judge_labels/make_traces_3.sh "$W"
