#!/usr/bin/env bash
# A study as Slurm job arrays (scripts/slurm.py) on a single-node Slurm started here (scripts/slurm_local.sh,
# Debian's slurm-wlm; as root, skipped otherwise): two recipes x two variants x one seed, a small grid. The
# submission's tables equal those of the same study run by make -j; one training cancelled mid-run is
# resubmitted, continues from its checkpoint and gives the same model. Also without Slurm: the dry run's
# arrays, dependencies and measured resources, and refusals.
#   usage: test_slurm.sh BIN_DIR PYTHON SOURCE_DIR
set -u
bin=$1
py=$2
src=$3
source "$(dirname "$0")/common.sh"
study="$src/scripts/study.py"
slurm="$src/scripts/slurm.py"

cat > "$tmp/record.json" <<'JSON'
{"grid": [{"task": "A", "completion_times_s": [3.0]}, {"task": "C", "completion_times_s": [2.0]}], "repetitions": 2, "seed": 3}
JSON
echo '{"phase_offsets": 2}' > "$tmp/prepare.json"
echo '{"layers": 2, "hidden": 8, "iterations": 1500, "batch_size": 4, "validation_every": 100, "checkpoint_every": 100, "threads": 1}' \
  > "$tmp/train.json"
echo '{"tasks": ["A", "C"], "completion_times_s": [2, 3], "extrapolation_times_s": [4], "trials": 1, "keep_rollouts": false}' \
  > "$tmp/evaluate.json"
name=slurmtest$$
cat > "$tmp/$name.json" <<'JSON'
{"description": "tiny", "record": "record.json", "prepare": "prepare.json", "evaluate": "evaluate.json",
 "train": "train.json", "variants": ["SI-TL", "SL-TI"], "seeds": [1],
 "recipes": {"plain": {}, "noisy": {"train": {"input_noise": 0.1}}}}
JSON

# --- Without a cluster: the dry run -------------------------------------------------------------------
dry=$tmp/dry
"$py" "$study" plan "$tmp/$name.json" --out "$dry" --bin "$bin" > /dev/null || fail "plan"
"$py" "$slurm" submit "$dry/jobs.json" --dry-run --account lab --partition cpu > "$tmp/dry1" || fail "dry run"
# The datasets do not exist yet: their jobs, then a plan job after them that submits the rest.
[ "$(wc -l < "$tmp/dry1")" -eq 3 ] || fail "first dry run: $(cat "$tmp/dry1")"
grep -q -- "--job-name=tempo-$name-record .*--account=lab --partition=cpu --array=0 " "$tmp/dry1" || fail "record job: $(cat "$tmp/dry1")"
grep -q -- "--job-name=tempo-$name-prepare .*--dependency=afterok:DRY1 " "$tmp/dry1" || fail "prepare job"
grep -q -- "--job-name=tempo-$name-plan .*--dependency=afterok:DRY1:DRY2 .*slurm.py submit .*--account=lab" "$tmp/dry1" \
  || fail "plan job: $(cat "$tmp/dry1")"
for t in $("$py" -c "import json,sys; print(' '.join(t for g in json.load(open(sys.argv[1]))['groups'] if g['name'] in ('record','prepare') for t in g['targets']))" "$dry/jobs.json"); do
  make -s -f "$dry/study.mk" "$t" > /dev/null 2>&1 || fail "make $t"
done
"$py" "$slurm" submit "$dry/jobs.json" --dry-run --set grid.time=45 --set train.cpus=2 > "$tmp/dry2" || fail "second dry run"
"$py" - "$tmp/dry2" "$name" <<'PY' || fail "the dry run's arrays: $(cat "$tmp/dry2")"
import re, sys
lines = open(sys.argv[1]).read().splitlines()
jobs = {re.search(r"--job-name=tempo-[^-]+-(\w+)", l).group(1): l for l in lines}
assert list(jobs) == ["train", "offline", "grid", "baseline", "table"], list(jobs)
opt = lambda job, key: re.search(rf"--{key}=(\S+)", jobs[job]).group(1)
assert opt("train", "array") == "0,1,2,3" and opt("train", "cpus-per-task") == "2", jobs["train"]
# Measured: the probe's peak memory (libtorch alone is 100s of MB) and a time from its rate.
assert 150 < int(opt("train", "mem").rstrip("M")) < 4000 and 10 < int(opt("train", "time")) < 60, jobs["train"]
assert opt("offline", "dependency") == "aftercorr:DRY1" and opt("grid", "dependency") == "aftercorr:DRY1"
assert opt("grid", "time") == "45", jobs["grid"]
assert "--dependency" not in jobs["baseline"], jobs["baseline"]  # its demonstrations are there
assert opt("table", "dependency") == "afterok:DRY2:DRY3:DRY4", jobs["table"]
assert all("--requeue" in l for l in lines)
PY
# make reproduce's chain as jobs: the same groups, its Makefile's targets made from the repository.
make -s -C "$src" reproduce-jobs RESULTS="$tmp/rep" > /dev/null || fail "make reproduce-jobs"
"$py" - "$tmp/rep/jobs.json" <<'PY' || fail "reproduce-jobs: $(cat "$tmp/rep/jobs.json")"
import json, sys
j = json.load(open(sys.argv[1]))
assert [(g["name"], len(g["targets"]), g.get("after")) for g in j["groups"]] == [
    ("record", 1, None), ("prepare", 1, ["record"]), ("train", 8, ["prepare"]), ("maps", 3, ["train"]),
    ("grid", 2, ["train", "maps"])], j["groups"]
assert len(j["groups"][2]["trainings"]) == 8 and j["make_vars"]["SEEDS"] == "1 2", j["make_vars"]
assert j["finish"]["command"][-1] == "reproduce-figures", j["finish"]
PY
"$py" "$slurm" submit "$tmp/rep/jobs.json" --dry-run > "$tmp/dry3" || fail "dry run of the reproduction"
[ "$(grep -c -- "--chdir=$src " "$tmp/dry3")" -eq 3 ] || fail "the reproduction's jobs: $(cat "$tmp/dry3")"
expect_error 2 "tempo_kind" "$tmp/none" -- "$py" "$slurm" submit "$tmp/$name.json" --dry-run
expect_error 2 "GROUP.cpus|mem|time" "$tmp/none" -- "$py" "$slurm" submit "$dry/jobs.json" --dry-run --set train.gpus=1
expect_error 2 "cannot read the jobs file" "$tmp/none" -- "$py" "$slurm" status "$tmp/missing.json"

# --- The same study by make -j ----------------------------------------------------------------------------
made=$tmp/made
"$py" "$study" plan "$tmp/$name.json" --out "$made" --bin "$bin" > /dev/null || fail "plan"
make -s -f "$made/study.mk" -j 2 > "$tmp/make.log" 2>&1 || fail "the study's make: $(tail -5 "$tmp/make.log")"
"$py" "$study" table "$tmp/$name.json" --out "$made" > /dev/null || fail "table of the make run"

# --- A single-node Slurm ------------------------------------------------------------------------------
export SLURM_LOCAL_CTLD_PORT=${SLURM_LOCAL_CTLD_PORT:-16817} SLURM_LOCAL_SLURMD_PORT=${SLURM_LOCAL_SLURMD_PORT:-16818}
env=$(bash "$src/scripts/slurm_local.sh" start "$tmp/cluster" 2> "$tmp/cluster.log")
rc=$?
if [ $rc -eq 77 ]; then
  echo "SKIP: no Slurm here: $(tail -1 "$tmp/cluster.log")"
  exit 77
fi
[ $rc -eq 0 ] || fail "slurm_local.sh start: $(tail -5 "$tmp/cluster.log")"
eval "$env"
trap 'bash "$src/scripts/slurm_local.sh" stop "$tmp/cluster" > /dev/null 2>&1; rm -rf "$tmp"' EXIT

# mine: this study's tasks in the queue, "JOBID STATE REASON" a line.
mine() { squeue -h -r -o '%j %i %T %r' | awk -v p="tempo-$name-" 'index($1, p) == 1 {print $2, $3, $4}'; }
# settle SECONDS: until nothing of the study runs or waits but on a failed task (for 5 s: a finished job's
# dependants show "Dependency" for a moment before they start).
settle() {
  local deadline=$((SECONDS + $1)) calm=0
  while [ $SECONDS -lt $deadline ]; do
    if mine | grep -v " PENDING Dependency" | grep -q .; then calm=0; else calm=$((calm + 1)); fi
    [ $calm -ge 5 ] && return 0
    sleep 1
  done
  fail "the queue did not settle in $1 s: $(mine)"
}

sub=$tmp/submitted
"$py" "$study" plan "$tmp/$name.json" --out "$sub" --bin "$bin" > /dev/null || fail "plan"
"$py" "$slurm" submit "$sub/jobs.json" 2> "$tmp/submit1.log" || fail "submit: $(cat "$tmp/submit1.log")"
grep -q "plan: job" "$tmp/submit1.log" || fail "the first submission sends the datasets and a plan job: $(cat "$tmp/submit1.log")"
# Cancel the first training mid-run (Slurm's SIGTERM: tempo-train checkpoints and stops).
run0=$sub/runs/plain/SI-TL-s1
deadline=$((SECONDS + 240))
until [ -f "$run0/log.csv" ] && [ "$(tail -1 "$run0/log.csv" | cut -d, -f1)" -ge 300 ] 2>/dev/null; do
  [ $SECONDS -lt $deadline ] || fail "the first training did not start: $(mine); $(cat "$sub/slurm/logs/"*.log 2>/dev/null | tail -5)"
  sleep 0.5
done
job=$(squeue -h -r -o '%j %i' | awk -v n="tempo-$name-train" '$1 == n && $2 ~ /_0$/ {print $2}')
[ -n "$job" ] || fail "the training task is not in the queue: $(mine)"
scancel "$job"
settle 300
[ ! -f "$run0/model.h5" ] || fail "the cancelled training finished anyway"
stopped_at=$("$py" -c "import h5py, sys; print(int(h5py.File(sys.argv[1]).attrs['step']))" "$run0/checkpoint_last.h5") \
  || fail "no checkpoint of the cancelled training"
[ "$stopped_at" -ge 300 ] && [ "$stopped_at" -lt 1500 ] || fail "cancelled at $stopped_at"
"$py" "$slurm" status "$sub/jobs.json" > "$tmp/status1" && fail "status of an unfinished study exits 0"
grep -q "^train: 3 done, 1 left$" "$tmp/status1" || fail "status after the cancel: $(cat "$tmp/status1")"
grep -q "waits on a failed task" "$tmp/status1" || fail "status names the waiting tasks: $(cat "$tmp/status1")"
# Resubmitted: what can never run is cancelled, the training continues from its checkpoint.
"$py" "$slurm" submit "$sub/jobs.json" 2> "$tmp/submit2.log" || fail "resubmit: $(cat "$tmp/submit2.log")"
grep -q "cancelled .* whose dependency failed" "$tmp/submit2.log" || fail "resubmit: $(cat "$tmp/submit2.log")"
grep -q "train: job [0-9]*, 1 task" "$tmp/submit2.log" || fail "resubmit sends the one training: $(cat "$tmp/submit2.log")"
settle 300
[ -z "$(mine)" ] || fail "left in the queue: $(mine)"
"$py" "$slurm" status "$sub/jobs.json" > "$tmp/status2" || fail "status of the finished study: $(cat "$tmp/status2")"
grep -q "^train: 4 done$" "$tmp/status2" && grep -q "^table: done$" "$tmp/status2" || fail "status: $(cat "$tmp/status2")"
grep -q "restart 0" "$sub/slurm/logs/train_0.log" || fail "the task's log"

"$py" - "$made" "$sub" "$stopped_at" <<'PY' || fail "the submission's results differ from make's"
import json, sys
import h5py
made, sub, stopped = sys.argv[1], sys.argv[2], int(sys.argv[3])
resumed = json.load(open(f"{sub}/runs/plain/SI-TL-s1/train.json"))
assert resumed["finished"] and resumed["resumed_from"] == stopped > 0, resumed
def weights(path):
    with h5py.File(path) as f:
        out = {}
        f.visititems(lambda k, v: out.__setitem__(k, v[()].tobytes()) if isinstance(v, h5py.Dataset) else None)
        return out
for recipe in ("plain", "noisy"):
    for variant in ("SI-TL", "SL-TI"):
        a, b = (weights(f"{d}/runs/{recipe}/{variant}-s1/model.h5") for d in (made, sub))
        assert a == b, (recipe, variant, [k for k in a if a[k] != b.get(k)])
# The tables the same but for the folder in the offline results' paths.
a, b = (json.loads(open(f"{d}/table.json").read().replace(d, "DIR")) for d in (made, sub))
assert a["rows"] == b["rows"] and a["baseline"] == b["baseline"], "the tables differ"
assert not b["missing"] and len(b["rows"]) == 4 and b["baseline"]["grid"]["trials"] == 4, b["missing"]
ta, tb = (open(f"{d}/table.md").read().replace(d, "DIR").splitlines() for d in (made, sub))
# The first line names the study file relative to where the table was made.
assert ta[0].split("/")[-1] == tb[0].split("/")[-1] and ta[1:] == tb[1:], [(x, y) for x, y in zip(ta, tb) if x != y][:2]
PY
# make reproduce's chain under Slurm (tiny configs, two variants, one with a time map): the same trials,
# summary and table as the chain made by make.
echo '{"layers": 2, "hidden": 8, "iterations": 6, "batch_size": 4, "validation_every": 3, "checkpoint_every": 3}' \
  > "$tmp/train-tiny.json"
echo '{"tasks": ["A", "C"], "completion_times_s": [2, 3], "extrapolation_times_s": [], "trials": 1, "keep_rollouts": false}' \
  > "$tmp/calibrate.json"
chain() {  # TARGET RESULTS
  make -C "$src" --no-print-directory "$1" RESULTS="$2" SEEDS="1 2" VARIANTS="SI-TL SL-TI" BIN="$bin" JOBS=2 \
    RECORD_CONFIG="$tmp/record.json" PREPARE_CONFIG="$tmp/prepare.json" TRAIN_CONFIG="$tmp/train-tiny.json" \
    EVALUATE_CONFIG="$tmp/evaluate.json" CALIBRATE_CONFIG="$tmp/calibrate.json" TIME_MAP_VARIANTS=SL-TI
}
chain "$tmp/rmade/evaluate/summary.json" "$tmp/rmade" -j 2 > "$tmp/rmake.log" 2>&1 || fail "make's chain: $(tail -5 "$tmp/rmake.log")"
chain reproduce-jobs "$tmp/rslurm" > /dev/null || fail "reproduce-jobs"
name=reproduce-rslurm
"$py" "$slurm" submit "$tmp/rslurm/jobs.json" 2> "$tmp/submit3.log" || fail "submit the chain: $(cat "$tmp/submit3.log")"
settle 300
[ -z "$(mine)" ] || fail "left in the queue: $(mine); $("$py" "$slurm" status "$tmp/rslurm/jobs.json"; tail -n 5 "$tmp/rslurm/slurm/logs/"*.log)"
"$py" "$slurm" status "$tmp/rslurm/jobs.json" > "$tmp/status3" || fail "status of the chain: $(cat "$tmp/status3")"
[ -f "$tmp/rslurm/evaluate/letters_baseline.png" ] || fail "the last job made no figures: $(tail -3 "$tmp/rslurm/slurm/logs/merge.log")"
"$py" - "$tmp/rmade" "$tmp/rslurm" <<'PY' || fail "the chain under Slurm differs from make's"
import json, sys
made, sub = sys.argv[1], sys.argv[2]
# The same verdicts and tables; the model files' hashes differ with the folder their provenance names.
def bare(x):
    if isinstance(x, dict):
        return {k: bare(v) for k, v in x.items() if k != "sha256"}
    return [bare(v) for v in x] if isinstance(x, list) else x
for name in ("trials.json", "summary.json"):
    a, b = (bare(json.loads(open(f"{d}/evaluate/{name}").read().replace(d, "DIR"))) for d in (made, sub))
    assert a == b, name
a, b = (open(f"{d}/evaluate/table.md").read().replace(d, "DIR") for d in (made, sub))
assert a == b, "table.md"
assert len(json.load(open(f"{sub}/evaluate/trials.json"))["trials"]) == 18
PY
echo "PASS"
