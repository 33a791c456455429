#!/usr/bin/env python3
"""A study's or a reproduction's jobs on a Slurm cluster: the same jobs as `make -j`, as sbatch job arrays.

  slurm.py submit JOBS [--account A] [--partition P] [--qos Q] [--set GROUP.KEY=VALUE ...] [--dry-run]
  slurm.py status JOBS

JOBS is the jobs file beside the makefile that runs the same work on one machine: DIR/jobs.json of
`scripts/study.py plan` (study.mk) or of `make reproduce-jobs` (the Makefile). Each of its groups (record,
prepare, train, offline, grid, ...) becomes one job array, a task per target; a task runs
`make -f MAKEFILE TARGET`, so a task whose output is complete exits at once, and a requeued or preempted one
continues from what its rule keeps (a training from its checkpoint, a grid from its saved trials). A group
waits for the groups it needs (afterok), or task by task (aftercorr: a model's grid after that model's
training). The `finish` job (the table, the merge) runs last.

Resources come from the work itself: while the datasets are not made yet, submit sends their jobs and a
`plan` job after them, which runs submit again on a compute node; then each training is probed (a few
iterations of its own config on its own dataset, then a rollout and an offline pass of the probe's model):
CPUs per training = its threads, memory = the probe's peak resident memory x 1.25 + 256 MB, time = the
probe's rate x the iterations x --margin + 10 min. `--set train.time=600` (minutes), `--set grid.mem=2000`
(MB), `--set train.cpus=4` override; --account, --partition and --qos are passed to every sbatch.
Logs: DIR/slurm/logs/GROUP_TASK.log (a requeued task appends). `status` says per group what is done,
queued or running, failed (with the task's last error line) or left.
"""
import argparse
import json
import math
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

MARKER = "tempo-slurm: exit "
DATA_GROUPS = ("record", "prepare")
ACTIVE = {"PENDING", "CONFIGURING", "RUNNING", "SUSPENDED", "REQUEUED", "REQUEUE_HOLD", "RESIZING"}
DEFAULTS = {"cpus": 1, "mem": 4000, "time": 60}  # data jobs and the finish job: minutes, MB


class SlurmError(Exception):
    pass


def load_jobs(path):
    try:
        with open(path) as f:
            jobs = json.load(f)
    except OSError as e:
        raise SlurmError(f"{path}: cannot read the jobs file: {e.strerror}")
    except json.JSONDecodeError as e:
        raise SlurmError(f"{path}: line {e.lineno}: not JSON: {e.msg}")
    if not isinstance(jobs, dict) or jobs.get("tempo_kind") != "jobs":
        raise SlurmError(f"{path}: tempo_kind: expected \"jobs\" (a jobs file of study.py plan or "
                         "make reproduce-jobs)")
    for key in ("name", "makefile", "directory", "groups", "finish"):
        if key not in jobs:
            raise SlurmError(f"{path}: {key}: missing")
    jobs["file"] = os.path.abspath(path)
    return jobs


def make_command(jobs, target):
    cmd = ["make", "--no-print-directory", "-f", jobs["makefile"]]
    cmd += [f"{k}={v}" for k, v in sorted(jobs.get("make_vars", {}).items())]
    return cmd + [target]


def up_to_date(jobs, target):
    """make -q: the target exists and is newer than everything it is made from."""
    cmd = make_command(jobs, target)
    r = subprocess.run(cmd[:1] + ["-q"] + cmd[1:],
                       cwd=jobs.get("cwd", jobs["directory"]), stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
    return r.returncode == 0


def slurm_dir(jobs):
    return os.path.join(jobs["directory"], "slurm")


def log_file(jobs, group, task):
    return os.path.join(slurm_dir(jobs), "logs", f"{group}_{task}.log")


def job_name(jobs, group):
    return f"tempo-{jobs['name']}-{group}"


def queued(jobs):
    """This study's tasks in the queue: {(group, task): (job id, state, reason)}; the calling job left out."""
    if not shutil.which("squeue"):
        return {}
    r = subprocess.run(["squeue", "-h", "-r", "-o", "%j|%A|%K|%T|%r|%i"], capture_output=True, text=True)
    if r.returncode != 0:
        raise SlurmError(f"squeue failed: {(r.stderr.strip().splitlines() or ['?'])[-1]}")
    prefix = f"tempo-{jobs['name']}-"
    found = {}
    own = os.environ.get("SLURM_JOB_ID")
    for line in r.stdout.splitlines():
        name, job, task, state, reason, job_id = line.split("|")
        if not name.startswith(prefix) or job == own or job_id.split("_")[0] == os.environ.get("SLURM_ARRAY_JOB_ID"):
            continue
        if state not in ACTIVE:  # a job that finished and is still completing waits for nothing
            continue
        group = name[len(prefix):]
        found[(group, int(task) if task.isdigit() else -1)] = (job_id, state, reason)
    return found


def run_measured(cmd):
    """Runs cmd; returns (wall seconds, its own peak resident MB, stdout)."""
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        t0 = time.monotonic()
        p = subprocess.Popen(cmd, stdout=out, stderr=err, text=True)
        _, status, usage = os.wait4(p.pid, 0)  # the child's own rusage, not the largest child's so far
        p.returncode = os.waitstatus_to_exitcode(status)
        wall = time.monotonic() - t0
        out.seek(0)
        err.seek(0)
        if p.returncode != 0:
            last = (err.read().strip().splitlines() or ["?"])[-1]
            raise SlurmError(f"the probe `{shlex.join(cmd)}` failed: {last}")
        return wall, usage.ru_maxrss / 1024.0, out.read()


def grid_sim_seconds(evaluate_file):
    """Simulated seconds of one model's grid (every command, task and trial; 3 s margin a rollout)."""
    with open(evaluate_file) as f:
        e = json.load(f)
    times = e.get("completion_times_s", [2, 3, 4, 5, 6, 7, 8, 9, 10]) + e.get("extrapolation_times_s", [1, 11, 12])
    return sum(t + 3.0 for t in times) * len(e.get("tasks", ["A", "B", "C"])) * e.get("trials", 5)


def probe(jobs, trainings, margin):
    """Measured resources of the train, offline and grid groups, the largest over distinct trainings."""
    bin_dir = jobs["bin"]
    seen, need = set(), {}
    for t in trainings:
        with open(t["config"]) as f:
            config = json.load(f)
        key = (json.dumps({k: v for k, v in config.items() if k != "seed"}, sort_keys=True), t["variant"], t["data"])
        if key in seen:
            continue
        seen.add(key)
        steps = max(1, min(int(t.get("iterations") or config.get("iterations", 12000)), 20))
        with tempfile.TemporaryDirectory(prefix="tempo-probe-") as tmp:
            probe_config = os.path.join(tmp, "train.json")
            with open(probe_config, "w") as f:
                json.dump({**config, "iterations": steps, "validation_every": steps, "checkpoint_every": steps,
                           "snapshot_every": 0}, f)
            wall, rss, out = run_measured([os.path.join(bin_dir, "tempo-train"), "--config", probe_config,
                                         "--variant", t["variant"], "--threads", str(t["threads"]), "--data",
                                         t["data"], "--out", os.path.join(tmp, "run"), "--quiet"])
            summary = json.loads(out)
            spi = summary["seconds_per_iteration"]
            validation_s = max(0.0, wall - steps * spi)  # one validation, the data's loading with it
            iterations = int(t.get("iterations") or config.get("iterations", 12000))
            every = int(config.get("validation_every", 200))
            seconds = iterations * spi + (iterations / every + 1) * validation_s
            add(need, "train", {"cpus": int(t["threads"]), "mem": rss,
                                "time": seconds * margin / 60 + 10})
            model = os.path.join(tmp, "run", "model.h5")
            task = next((json.load(open(g["evaluate"])).get("tasks", ["A"])[0] for g in jobs["groups"]
                         if g["name"] == "grid" and "evaluate" in g), "A")
            wall, rss, _ = run_measured([os.path.join(bin_dir, "tempo-run"), "--model", model, "--task", task,
                                         "--time", "10", "--out", os.path.join(tmp, "rollout.h5")])
            per_sim_s = wall / 13.0
            for g in jobs["groups"]:
                if "evaluate" in g:  # grids: a study's, the baseline's, a reproduction's shards and maps
                    # A shard of a reproduction's grid holds part of every model's and the baseline's trials.
                    seconds = grid_sim_seconds(g["evaluate"]) * g.get("grids_per_task", 1) * per_sim_s
                    add(need, g["name"], {"cpus": 1, "mem": rss, "time": seconds * margin / 60 + 10})
            wall, rss, _ = run_measured([os.path.join(bin_dir, "tempo-evaluate"), "offline", "--model", model,
                                         "--data", t["data"], "--out", os.path.join(tmp, "offline.h5")])
            add(need, "offline", {"cpus": 1, "mem": rss, "time": wall * margin / 60 + 10})
    for resources in need.values():
        resources["mem"] = math.ceil(resources["mem"] * 1.25 + 256)
        resources["time"] = math.ceil(resources["time"])
    return need


def add(need, group, r):
    if group not in need:
        need[group] = dict(r)
    else:
        need[group] = {k: max(need[group][k], r[k]) for k in r}


def parse_sets(sets):
    out = {}
    for s in sets or []:
        try:
            lhs, value = s.split("=", 1)
            group, key = lhs.split(".", 1)
            if key not in ("cpus", "mem", "time"):
                raise ValueError
            out.setdefault(group, {})[key] = int(value)
        except ValueError:
            raise SlurmError(f"--set {s}: expected GROUP.cpus|mem|time=INTEGER (mem in MB, time in minutes)")
    return out


class Submitter:
    def __init__(self, jobs, args):
        self.jobs, self.args = jobs, args
        self.sets = parse_sets(args.set)
        self.ids = {}  # group -> job ids of what this call submitted
        self.counter = 0

    def sbatch(self, group, resources, tasks, dependency, command):
        opts = ["--parsable", f"--job-name={job_name(self.jobs, group)}",
                f"--cpus-per-task={resources['cpus']}", f"--mem={resources['mem']}M",
                f"--time={resources['time']}", "--requeue", "--open-mode=append",
                f"--chdir={self.jobs.get('cwd', self.jobs['directory'])}"]
        for key in ("account", "partition", "qos"):
            if getattr(self.args, key):
                opts.append(f"--{key}={getattr(self.args, key)}")
        if tasks is not None:
            opts += [f"--array={','.join(str(t) for t in tasks)}",
                     f"--output={os.path.join(slurm_dir(self.jobs), 'logs', group + '_%a.log')}"]
        else:
            opts.append(f"--output={os.path.join(slurm_dir(self.jobs), 'logs', group + '.log')}")
        if dependency:
            opts.append(f"--dependency={dependency}")
        cmd = ["sbatch"] + opts + command
        if self.args.dry_run:
            self.counter += 1
            print(shlex.join(cmd))
            return f"DRY{self.counter}"
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            raise SlurmError(f"sbatch for {group} failed: {(r.stderr.strip().splitlines() or ['?'])[-1]}")
        job = r.stdout.strip().split(";")[0]
        print(f"slurm.py: {group}: job {job}" + (f", {len(tasks)} task(s)" if tasks is not None else ""),
              file=sys.stderr)
        return job

    def resources(self, group, measured=None):
        r = dict(measured or DEFAULTS)
        r.update(self.sets.get(group, {}))
        return r

    def task_script(self):
        """One batch script for every group: task i of GROUP makes line i of GROUP.targets."""
        d = slurm_dir(self.jobs)
        os.makedirs(os.path.join(d, "logs"), exist_ok=True)
        for g in self.jobs["groups"]:
            write_atomically(os.path.join(d, g["name"] + ".targets"), "\n".join(g["targets"]) + "\n")
        make = shlex.join(make_command(self.jobs, "TARGET")[:-1])
        script = ("#!/bin/bash\n# Task $SLURM_ARRAY_TASK_ID of a group: make its target (scripts/slurm.py).\n"
                  f"target=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" {shlex.quote(d)}/\"$1\".targets)\n"
                  "echo \"tempo-slurm: $1 task $SLURM_ARRAY_TASK_ID: $target (job $SLURM_JOB_ID, "
                  "restart ${SLURM_RESTART_COUNT:-0}, $(hostname))\"\n"
                  f"{make} \"$target\"\nrc=$?\necho \"{MARKER}$rc\"\nexit $rc\n")
        path = os.path.join(d, "task.sh")
        write_atomically(path, script)
        os.chmod(path, 0o755)
        return path

    def pending(self, group):
        return [i for i, t in enumerate(group["targets"]) if not up_to_date(self.jobs, t)]

    def submit(self):
        in_queue = {} if self.args.dry_run else queued(self.jobs)
        # After a failed or cancelled task, what waits on it can never run (Slurm says so of a task's direct
        # dependants; the rest wait on them, with nothing of the study running): submitted again below.
        waiting = {k: v for k, v in in_queue.items() if v[1] == "PENDING" and v[2].startswith("Dependency")}
        never = any("DependencyNeverSatisfied" in v[2] for v in waiting.values())
        if len(waiting) < len(in_queue) or (waiting and not never):
            raise SlurmError(f"{self.jobs['name']} has {len(in_queue)} task(s) queued or running "
                             f"(squeue -n {job_name(self.jobs, '<group>')}); wait for them or scancel them")
        if waiting:
            ids = sorted({v[0].split("_")[0] for v in waiting.values()})
            if not self.args.dry_run:
                subprocess.run(["scancel"] + ids, check=False)
                # Until the queue forgets them, they would count as queued.
                deadline = time.monotonic() + 60
                while queued(self.jobs) and time.monotonic() < deadline:
                    time.sleep(0.5)
            print(f"slurm.py: cancelled {len(waiting)} task(s) whose dependency failed", file=sys.stderr)
        script = self.task_script()
        groups = {g["name"]: g for g in self.jobs["groups"]}
        todo = {name: self.pending(g) for name, g in groups.items()}
        if any(todo.get(n) for n in DATA_GROUPS):
            self.submit_data(groups, todo, script)
            return
        trainings = groups["train"].get("trainings", []) if todo.get("train") else []
        measured = probe(self.jobs, [trainings[i] for i in todo["train"]], self.args.margin) if trainings else {}
        for name, g in groups.items():
            if not todo[name] or name in DATA_GROUPS:
                continue
            self.submit_group(g, todo, measured, script)
        self.submit_finish()

    def submit_data(self, groups, todo, script):
        """The datasets first, then a `plan` job that submits the rest with resources probed on them."""
        for name in DATA_GROUPS:
            if name in groups and todo[name]:
                self.submit_group(groups[name], todo, {}, script)
        after = ":".join(j for n in DATA_GROUPS for j in self.ids.get(n, []))
        again = [sys.executable, os.path.abspath(__file__), "submit", self.jobs["file"], "--margin",
                 str(self.args.margin)]
        for key in ("account", "partition", "qos"):
            if getattr(self.args, key):
                again.append(f"--{key}={getattr(self.args, key)}")
        for s in self.args.set or []:
            again += ["--set", s]
        self.sbatch("plan", self.resources("plan"), None, f"afterok:{after}", ["--wrap", shlex.join(again)])

    def submit_group(self, g, todo, measured, script):
        tasks = todo[g["name"]]
        dependencies = []
        for need in g.get("after", []):
            if not self.ids.get(need):
                continue  # done already, or this call submits nothing of it
            if g.get("corresponds") == need:
                # Task i after task i of `need`; a task whose counterpart is done needs no dependency.
                mine = [t for t in tasks if t in todo.get(need, [])]
                rest = [t for t in tasks if t not in mine]
                if rest:
                    self.ids.setdefault(g["name"], []).append(
                        self.sbatch(g["name"], self.resources(g["name"], measured.get(g["name"])), rest,
                                    self.dependency(g, exclude=need), [script, g["name"]]))
                tasks = mine
                dependencies.append("aftercorr:" + ":".join(self.ids[need]))
            else:
                dependencies.append("afterok:" + ":".join(self.ids[need]))
        if not tasks:
            return
        dependency = ",".join(dependencies)
        self.ids.setdefault(g["name"], []).append(
            self.sbatch(g["name"], self.resources(g["name"], measured.get(g["name"])), tasks, dependency,
                        [script, g["name"]]))

    def dependency(self, g, exclude):
        return ",".join("afterok:" + ":".join(self.ids[n]) for n in g.get("after", [])
                        if n != exclude and self.ids.get(n))

    def submit_finish(self):
        f = self.jobs["finish"]
        after = [j for n in f.get("after", []) for j in self.ids.get(n, [])]
        command = shlex.join(f["command"])  # it writes its outputs itself, atomically
        self.sbatch(f["name"], self.resources(f["name"]), None, "afterok:" + ":".join(after) if after else "",
                    ["--wrap", command])


def write_atomically(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def last_error(log):
    """The exit code a task's log ends with (None: still running or never ran) and its last other line."""
    try:
        with open(log, errors="replace") as f:
            lines = [line.rstrip("\n") for line in f if line.strip()]
    except OSError:
        return None, ""
    rc = None
    if lines and lines[-1].startswith(MARKER):
        rc = int(lines[-1][len(MARKER):])
        lines = lines[:-1]
    return rc, (lines[-1] if lines else "")


def status(jobs):
    try:
        in_queue = queued(jobs)
    except SlurmError as e:  # off the cluster, say: what the files say still holds
        print(f"slurm.py: {e}; queued and running tasks not shown", file=sys.stderr)
        in_queue = {}
    left = 0
    for g in jobs["groups"]:
        counts = {"done": 0, "queued": 0, "running": 0, "failed": 0, "left": 0}
        notes = []
        for i, target in enumerate(g["targets"]):
            q = in_queue.get((g["name"], i))
            rc, line = last_error(log_file(jobs, g["name"], i))
            if up_to_date(jobs, target):
                state = "done"
            elif q:
                state = "running" if q[1] == "RUNNING" else "queued"
                if q[1] != "RUNNING" and "DependencyNeverSatisfied" in q[2]:
                    notes.append(f"  {os.path.relpath(target, jobs['directory'])}: waits on a failed task")
            elif rc not in (None, 0):
                state = "failed"
                notes.append(f"  {os.path.relpath(target, jobs['directory'])}: exit {rc}: {line}")
            else:
                state = "left"
            counts[state] += 1
        left += len(g["targets"]) - counts["done"]
        print(f"{g['name']}: " + ", ".join(f"{n} {k}" for k, n in counts.items() if n))
        for n in notes:
            print(n)
    f = jobs["finish"]
    done = f.get("output") and os.path.isfile(f["output"]) and left == 0
    print(f"{f['name']}: {'done' if done else 'left'}")
    return 0 if done else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("command", choices=["submit", "status"])
    ap.add_argument("jobs", help="the jobs file (DIR/jobs.json)")
    ap.add_argument("--account")
    ap.add_argument("--partition")
    ap.add_argument("--qos")
    ap.add_argument("--set", action="append", metavar="GROUP.KEY=VALUE",
                    help="resources of a group: cpus, mem (MB), time (minutes)")
    ap.add_argument("--margin", type=float, default=1.5, help="time limit over the probed time (submit)")
    ap.add_argument("--dry-run", action="store_true", help="print the sbatch commands instead (submit)")
    a = ap.parse_args()
    try:
        jobs = load_jobs(a.jobs)
        if a.command == "status":
            return status(jobs)
        if not a.dry_run and not shutil.which("sbatch"):
            raise SlurmError("sbatch not found: this is not a Slurm login node (make -j runs the same jobs here)")
        Submitter(jobs, a).submit()
    except SlurmError as e:
        print(f"slurm.py: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
