#!/usr/bin/env bash
# Makes the pen traces of the labelled set (traces.h5 here) from scratch: demonstrations of their own
# (configs/record.json, seed 7), a weak and a better model trained on them, baseline playbacks and model
# rollouts on one-trial grids of three seeds (the third under rough perturbations), and broken copies of
# the demonstrations (scripts/judge_labels.py collect). About 10 minutes on 2 cores.
# usage: tests/judge_labels/make_traces.sh [WORKDIR] (default out/judge_labels), from the repository root.
source tests/judge_labels/paths.sh "$@"
[ -f "$W/demos.h5" ] || $B/tempo-record --config $C/record.json --out "$W/demos.h5" > "$W/record.json"
[ -f "$W/dataset.h5" ] || $B/tempo-prepare --config data/configs/prepare-paper.json --in "$W/demos.h5" --out "$W/dataset.h5" > /dev/null
[ -f "$W/weak/model.h5" ] || $B/tempo-train --config data/configs/train-demo.json --data "$W/dataset.h5" --out "$W/weak" > /dev/null
[ -f "$W/better/model.h5" ] || $B/tempo-train --config $C/train-3x64.json --data "$W/dataset.h5" --out "$W/better" > /dev/null
args=()
for seed in 11 12; do
  for m in better $([ $seed = 11 ] && echo weak); do
    [ -f "$W/grid$seed-$m/summary.json" ] ||
      $B/tempo-evaluate --config $C/grid-seed$seed.json --model "$W/$m/model.h5" --out "$W/grid$seed-$m" --quiet > /dev/null
  done
  [ -f "$W/grid$seed-baseline/summary.json" ] ||
    $B/tempo-evaluate --config $C/grid-seed$seed.json --baseline "$W/demos.h5" --out "$W/grid$seed-baseline" --quiet > /dev/null
  for f in "$W/grid$seed-baseline"/rollouts/*/*.h5; do args+=("baseline=$f"); done
  for f in "$W/grid$seed-better"/rollouts/*/*.h5; do args+=("model (3 x 64, 3000 iterations)=$f"); done
done
for f in "$W/grid11-weak"/rollouts/*/*.h5; do args+=("model (3 x 32, 400 iterations)=$f"); done
[ -f "$W/grid13-baseline/summary.json" ] ||
  $B/tempo-evaluate --config $C/grid-seed13-rough.json --baseline "$W/demos.h5" --out "$W/grid13-baseline" --quiet > /dev/null
for f in "$W/grid13-baseline"/rollouts/*/*.h5; do args+=("baseline, rough perturbation=$f"); done
$PY scripts/judge_labels.py collect tests/judge_labels/traces.h5 "demonstration=$W/demos.h5" "${args[@]}" \
  --broken 144 --seed 1
tests/judge_labels/make_traces_2.sh "$W"
