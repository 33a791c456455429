#!/usr/bin/env bash
# The third collection (2026-12-22), appended to traces.h5 under new ids: 24 rollouts of the recommended
# SL-TL ensemble (models/ema-ensemble/ensemble-SL-TL.json) under the replica's doubled and eightfold gains in autonomy
# (data/studies/gains/run-replica-2x.json, -8x.json; docs/results/study-gains.md), the first trial of B at
# 2 to 7 s and of A and C at 3, 5 and 8 s on the default grid, where the eightfold gains write a B whose
# lower bowl curls inward. About 20 s.
# usage: tests/judge_labels/make_traces_3.sh [WORKDIR] (default out/judge_labels), from the repository root,
# after make_traces_2.sh (which calls it).
source tests/judge_labels/paths.sh "$@"
args=()
for g in 2x 8x; do
  [ -f "$W/grid-gains-$g/summary.json" ] ||
    $B/tempo-evaluate --config $C/grid-gains-$g.json --model models/ema-ensemble/ensemble-SL-TL.json --out "$W/grid-gains-$g" --quiet > /dev/null
  for f in B_2s B_3s B_4s B_5s B_6s B_7s A_3s A_5s A_8s C_3s C_5s C_8s; do
    args+=("model (ensemble of two, replica gains x ${g%x})=$W/grid-gains-$g/rollouts/SL-TL/$f.h5")
  done
done
$PY scripts/judge_labels.py collect tests/judge_labels/traces.h5 "${args[@]}" --append --seed 31
