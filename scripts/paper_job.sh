#!/usr/bin/env bash
# The paper-scale `make reproduce-paper` (8 x 50 on whole sequences, 12,000 iterations, four variants: about
# 3.6 hours a training on one core) as a detached batch job that outlives the shell and resumes where it
# stopped, also on a fresh machine that kept only the repository.
#
#   scripts/paper_job.sh start     record, prepare, restore saved checkpoints, then train and judge in the
#                                  background at the lowest priority (make -j JOBS, log in results/paper/make.log)
#   scripts/paper_job.sh status    what the trainings and the grid have reached
#   scripts/paper_job.sh save      copy each training's last and best checkpoints (and the previews' lines) to
#                                  models/paper/progress/, to commit before a session ends (a few MB; removed
#                                  when the models land); while the job runs too, so that it can go on after
#   scripts/paper_job.sh stop      SIGTERM the job (each training writes a checkpoint first)
#   scripts/paper_job.sh preview   while it runs: each training's model at its last checkpoint (a copy resumed
#                                  to that step writes it) judged on the paper's grid, in seconds, beside the
#                                  job; results/paper/preview/<variant>-<step>/, one line each on stdout
#                                  (start runs it every few minutes beside the job: results/paper/preview.log)
#   scripts/paper_job.sh land      when it has finished: the four models to models/paper/ (with the train config,
#                                  the inputs' sha256 and each model's grid successes), the same grid under
#                                  the first judge (data/configs/judge-v1/evaluate.json), both summaries and
#                                  Table II under the two judges and the previews' curve to
#                                  docs/results/table2-paper/, the saved checkpoints removed
#
# The job runs copies of build/apps (results/paper/bin), so that rebuilding the tree beside it changes nothing
# it runs. The recording and the dataset are deterministic: a fresh machine makes the same dataset.h5, bit for
# bit, so the saved checkpoints (which name the dataset's sha256) continue on it.
set -euo pipefail
cd "$(dirname "$0")/.."

RESULTS=results/paper
BIN=$RESULTS/bin
PROGRESS=models/paper/progress
JOBS=${JOBS:-2}
VARIANTS=(SI-TI SL-TL SI-TL SL-TI)
VARS=(RESULTS=$RESULTS BIN=$BIN RECORD_CONFIG=data/configs/record-paper.json
      PREPARE_CONFIG=data/configs/prepare-paper.json TRAIN_CONFIG=data/configs/train-paper.json
      EVALUATE_CONFIG=data/configs/evaluate-paper.json SEEDS=1 TIME_MAP_VARIANTS=)

PIDFILE=$RESULTS/job.pid
# The job is the session of the make whose pid start wrote (this tree's job, not another checkout's).
running() {
  local pid
  pid=$(cat "$PIDFILE" 2>/dev/null) || return 1
  { tr '\0' ' ' < "/proc/$pid/cmdline"; } 2> /dev/null | grep -q "^make .*RESULTS=$RESULTS "
}

# The training iteration a checkpoint was written at.
checkpoint_step() {
  /usr/bin/python3 -c "import h5py, sys; print(h5py.File(sys.argv[1], 'r').attrs['step'])" "$1"
}

# Every preview line so far, this machine's and those saved on earlier ones, by variant and step.
previews() {
  local f
  for f in "$PROGRESS/preview.log" "$RESULTS/preview.log"; do { [ -f "$f" ] && grep ' at [0-9]*: ' "$f"; } || true; done |
    sort -u -t' ' -k1,1 -k3,3n
  return 0
}

case "${1:-}" in
  start)
    if running; then echo "paper_job: already running (scripts/paper_job.sh status)" >&2; exit 1; fi
    [ -x build/apps/tempo-train ] || { echo "paper_job: build first (make build)" >&2; exit 1; }
    mkdir -p "$BIN"
    for tool in build/apps/tempo-*; do cmp -s "$tool" "$BIN/$(basename "$tool")" || cp "$tool" "$BIN/"; done
    make --no-print-directory -s "${VARS[@]}" "$RESULTS/dataset.h5"
    # Saved checkpoints go back where the trainings look for them, newer than the dataset (make resumes a
    # training from a checkpoint newer than its dataset), unless the job already has later ones. They name
    # the dataset they were trained on: a tree whose recorder or preparation writes other bytes (a new
    # config key in the recorded config, say) cannot continue them; it says so and trains afresh.
    restore=1
    if [ -f "$PROGRESS/dataset.sha256" ] && ! sha256sum --status -c "$PROGRESS/dataset.sha256"; then
      echo "paper_job: $RESULTS/dataset.h5 is not the dataset the saved checkpoints were trained on" \
           "($PROGRESS/dataset.sha256, made at commit $(cat "$PROGRESS/commit" 2>/dev/null)); not restoring them" >&2
      restore=0
    fi
    for v in "${VARIANTS[@]}"; do
      [ "$restore" = 1 ] || break
      saved=$PROGRESS/$v
      here=$RESULTS/models/$v/s1
      [ -f "$saved/checkpoint_last.h5" ] || continue
      [ -f "$here/model.h5" ] && continue
      if [ -f "$here/checkpoint_last.h5" ] && [ "$here/checkpoint_last.h5" -nt "$saved/checkpoint_last.h5" ]; then
        continue
      fi
      mkdir -p "$here"
      cp "$saved"/checkpoint_*.h5 "$here/"
      touch "$here"/checkpoint_*.h5
      echo "paper_job: $v continues from the saved checkpoint" >&2
    done
    echo "$(date -u +%FT%TZ) start" >> "$RESULTS/wall.log"
    setsid nohup nice -n 19 make --no-print-directory -j "$JOBS" "${VARS[@]}" \
      "$RESULTS/evaluate/summary.json" >> "$RESULTS/make.log" 2>&1 < /dev/null &
    pid=$!
    echo "$pid" > "$PIDFILE"
    # Under the kernel's autogroups a nice value counts only inside its session: the job's session is set to
    # the lowest priority as a whole, so that the machine's other work goes first.
    sleep 1
    echo 19 > "/proc/$pid/autogroup" 2>/dev/null || true
    # Beside it, every new checkpoint judged in closed loop (preview), for the success-by-iteration curve.
    # The loop is bash -c's own text, not this file's: a file bash is running must not change under it.
    setsid nohup nice -n 19 bash -c 'while kill -0 "$1" 2> /dev/null; do "$2" preview || true; sleep 240; done' \
      watch "$pid" "$0" >> "$RESULTS/preview.log" 2>&1 < /dev/null &
    echo $! > "$RESULTS/watch.pid"
    sleep 1
    echo 19 > "/proc/$!/autogroup" 2>/dev/null || true
    echo "paper_job: started (pid $pid), log $RESULTS/make.log; previews in $RESULTS/preview.log" >&2
    ;;
  status)
    if running; then echo "running"; else echo "not running"; fi
    for v in "${VARIANTS[@]}"; do
      d=$RESULTS/models/$v/s1
      if [ -f "$d/model.h5" ]; then echo "$v: trained"
      elif [ -f "$d/log.csv" ]; then echo "$v: iteration $(tail -1 "$d/log.csv" | cut -d, -f1) of 12000"
      elif [ -f "$d/checkpoint_last.h5" ]; then
        echo "$v: iteration $(checkpoint_step "$d/checkpoint_last.h5") of 12000 (its last checkpoint)"
      elif [ -d "$d" ]; then echo "$v: started (its first validation, at iteration 200, not yet)"
      else echo "$v: not started"; fi
    done
    [ -f "$RESULTS/evaluate/summary.json" ] && echo "grid: done ($RESULTS/evaluate/table.md)"
    true
    ;;
  save)
    for v in "${VARIANTS[@]}"; do
      d=$RESULTS/models/$v/s1
      [ -f "$d/checkpoint_last.h5" ] || continue
      mkdir -p "$PROGRESS/$v"
      # While the job runs, a training's best checkpoint can be newer than the best its last checkpoint
      # records (until its next last checkpoint, at most checkpoint_every iterations later), and a resumed
      # training refuses such a pair: copy both until they agree (each file is written whole by rename).
      for try in $(seq 1 120); do
        cp "$d"/checkpoint_last.h5 "$PROGRESS/$v/"
        [ -f "$d/checkpoint_best.h5" ] && cp "$d/checkpoint_best.h5" "$PROGRESS/$v/"
        /usr/bin/python3 -c "
import h5py, sys
last, best = (h5py.File(f'{sys.argv[1]}/checkpoint_{k}.h5', 'r') for k in ('last', 'best'))
sys.exit(int(last.attrs['best_iteration']) != int(best.attrs['step']))" "$PROGRESS/$v" && break
        [ "$try" = 1 ] && echo "paper_job: $v's last and best checkpoints disagree, waiting for its next one" >&2
        sleep 10
      done
      echo "paper_job: saved $v at $(checkpoint_step "$PROGRESS/$v/checkpoint_last.h5")" >&2
    done
    mkdir -p "$PROGRESS"
    previews > "$PROGRESS/preview.log.tmp" && mv "$PROGRESS/preview.log.tmp" "$PROGRESS/preview.log"
    sha256sum "$RESULTS/dataset.h5" > "$PROGRESS/dataset.sha256"
    git rev-parse HEAD > "$PROGRESS/commit"
    ;;
  preview)
    for v in "${VARIANTS[@]}"; do
      d=$RESULTS/models/$v/s1
      [ -f "$d/checkpoint_last.h5" ] || continue
      tmp=$(mktemp -d)
      # The last checkpoint's weights; the copy stands as its own best too (a training's best checkpoint may
      # be newer than its last one while it runs, and the preview judges the last weights only).
      cp "$d/checkpoint_last.h5" "$tmp/checkpoint_last.h5"
      step=$(/usr/bin/python3 -c "
import h5py, sys
with h5py.File(sys.argv[1], 'r+') as f:
    f.attrs['best_iteration'] = f.attrs['step']
    print(int(f.attrs['step']))" "$tmp/checkpoint_last.h5")
      cp "$tmp/checkpoint_last.h5" "$tmp/checkpoint_best.h5"
      out=$RESULTS/preview/$v-$step
      if [ ! -f "$out/summary.json" ]; then
        # The paper's recipe stopped at this step: tempo-train resumed with as many iterations as it has done
        # trains none and writes the model.
        python3 -c "import json, sys; c = json.load(open(sys.argv[1])); c['iterations'] = int(sys.argv[2]); \
print(json.dumps(c))" data/configs/train-paper.json "$step" > "$tmp/train.json"
        nice "$BIN/tempo-train" --config "$tmp/train.json" --variant "$v" --seed 1 --threads 1 \
          --data "$RESULTS/dataset.h5" --out "$tmp" --resume > /dev/null 2> "$tmp/err" ||
          { echo "paper_job: preview of $v: $(tail -1 "$tmp/err")" >&2; rm -rf "$tmp"; continue; }
        rm -rf "$out" && mkdir -p "$out"
        cp "$tmp/model.h5" "$out/"
        nice "$BIN/tempo-evaluate" --config data/configs/evaluate-paper.json --model "$out/model.h5" \
          --out "$out" --jobs 1 --quiet > /dev/null
        rm -rf "$out/rollouts"  # 40 MB a grid; tempo-run on $out/model.h5 writes any of them again
      fi
      rm -rf "$tmp"
      python3 -c "import json, sys; m = json.load(open(sys.argv[1]))['models'][0]; lo, hi = m['grid_success_wilson95']; \
print(f\"{sys.argv[2]} at {sys.argv[3]}: {m['grid_successes']}/{m['grid_trials']} of the grid \
({100 * m['grid_successes'] / m['grid_trials']:.1f} % [{100 * lo:.1f}-{100 * hi:.1f}]), $out\")" \
        "$out/summary.json" "$v" "$step"
    done
    ;;
  land)
    if running; then echo "paper_job: still running (scripts/paper_job.sh status)" >&2; exit 1; fi
    for v in "${VARIANTS[@]}"; do
      [ -f "$RESULTS/models/$v/s1/model.h5" ] || { echo "paper_job: $v is not trained (start the job again)" >&2; exit 1; }
    done
    [ -f "$RESULTS/evaluate/summary.json" ] || { echo "paper_job: the grid has not finished (start the job again)" >&2; exit 1; }
    # The same models, trials and baseline under the first judge (the paper's grid: evaluate-paper.json with
    # data/configs/judge-v1/record.json's judge). Rerunning is deterministic and takes minutes.
    models=()
    for v in "${VARIANTS[@]}"; do models+=("$RESULTS/models/$v/s1/model.h5"); done
    if [ ! -f "$RESULTS/evaluate-v1/summary.json" ]; then
      "$BIN/tempo-evaluate" --config data/configs/judge-v1/evaluate.json --model "${models[@]}" \
        --baseline "$RESULTS/demos.h5" --out "$RESULTS/evaluate-v1" --quiet > /dev/null
    fi
    out=docs/results/table2-paper
    mkdir -p "$out"
    cp "$RESULTS/evaluate-v1/summary.json" "$out/first-judge-summary.json"
    cp "$RESULTS/evaluate/summary.json" "$out/calibrated-judge-summary.json"
    python3 scripts/compare_judges.py "$RESULTS/evaluate-v1" "$RESULTS/evaluate" > "$out/table.md.tmp"
    mv "$out/table.md.tmp" "$out/table.md"
    for v in "${VARIANTS[@]}"; do
      mkdir -p "models/paper/$v"
      cp "$RESULTS/models/$v/s1/model.h5" "$RESULTS/models/$v/s1/train.json" "$RESULTS/models/$v/s1/log.csv" "models/paper/$v/"
    done
    cp data/configs/train-paper.json models/paper/
    (cd "$RESULTS" && sha256sum demos.h5 dataset.h5) > models/paper/inputs.sha256
    # Each model's successes of the grid's 135 (2 to 10 s) under the calibrated judge, as the other folders'
    # grid.json (named by variant: one seed), which tests/tools/test_committed_models.sh reruns.
    python3 - "$RESULTS/evaluate/summary.json" > models/paper/grid.json <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(json.dumps({m["variant"]: m["grid_successes"] for m in s["models"] if m["variant"] != "baseline"}, indent=1))
PY
    previews > "$out/preview.log"
    /usr/bin/python3 scripts/plot_preview.py "$out/preview.png" "$out/preview.log" \
      $(for v in "${VARIANTS[@]}"; do echo "$v=models/paper/$v"; done) > /dev/null
    git rm -rq --ignore-unmatch "$PROGRESS" && rm -rf "$PROGRESS"
    echo "paper_job: landed models/paper/ and $out/ (write docs/results/table2-paper.md from $out/table.md)" >&2
    ;;
  stop)
    if ! running; then echo "paper_job: not running" >&2; exit 0; fi
    pid=$(cat "$PIDFILE")
    pkill -TERM -s "$pid" -f "$BIN/tempo-" || true
    kill -TERM "$pid" 2>/dev/null || true
    watch=$(cat "$RESULTS/watch.pid" 2>/dev/null) &&
      { tr '\0' ' ' < "/proc/$watch/cmdline"; } 2> /dev/null | grep -q " preview " && kill -TERM "$watch" || true
    ;;
  *)
    sed -n '2,25p' "$0" | sed 's/^# \{0,1\}//'
    exit 2
    ;;
esac
