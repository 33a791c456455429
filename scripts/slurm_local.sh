#!/usr/bin/env bash
# A throw-away single-node Slurm cluster (Debian's slurm-wlm 22.05) for tests.
#
#   scripts/slurm_local.sh start DIR   install (as root) and start munged, slurmctld and slurmd with
#                                      DIR/slurm.conf; prints `export SLURM_CONF=DIR/slurm.conf` on stdout
#                                      (eval it), everything else goes to stderr
#   scripts/slurm_local.sh stop DIR    stop what `start DIR` started; harmless to repeat
#
# Exit 77 when it cannot run here (not root, and packages missing or munged not running): tests skip.
# Knobs (environment): SLURM_LOCAL_TIMEOUT (60 s to wait for the node), SLURM_LOCAL_CTLD_PORT (6817),
# SLURM_LOCAL_SLURMD_PORT (6818), SLURM_LOCAL_MIN_JOB_AGE (3600 s that finished jobs stay queryable).
# No cgroups, no accounting database: containers rarely allow the former, and the latter needs slurmdbd.
set -euo pipefail

PACKAGES=(munge slurmctld slurmd slurm-client)
TIMEOUT=${SLURM_LOCAL_TIMEOUT:-60}
CTLD_PORT=${SLURM_LOCAL_CTLD_PORT:-6817}
SLURMD_PORT=${SLURM_LOCAL_SLURMD_PORT:-6818}

log() { echo "slurm_local: $*" >&2; }
die() { log "$*"; exit 1; }
skip() { echo "slurm_local: skipped: $*" >&2; exit 77; }

# A pid file names a live process.
alive() { [ -s "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }

installed() { [ "$(dpkg-query -W -f='${Status}' "$1" 2>/dev/null)" = "install ok installed" ]; }

ensure_packages() {
  local missing=() p
  for p in "${PACKAGES[@]}"; do installed "$p" || missing+=("$p"); done
  [ ${#missing[@]} -eq 0 ] && return 0
  [ "$(id -u)" -eq 0 ] || skip "not root and missing packages: ${missing[*]}"
  log "installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  # Package lists may be absent or stale on a fresh machine: update only when a plain install fails.
  apt-get install -y --no-install-recommends "${missing[@]}" >&2 ||
    { apt-get update >&2 && apt-get install -y --no-install-recommends "${missing[@]}" >&2; } ||
    skip "apt-get install ${missing[*]} failed (no package mirror?)"
}

munge_works() { munge -n 2>/dev/null | unmunge >/dev/null 2>&1; }

ensure_munged() {
  local dir=$1 key=/etc/munge/munge.key
  if munge_works; then return 0; fi
  [ "$(id -u)" -eq 0 ] || skip "munged is not running and only root can start it"
  if [ ! -s "$key" ]; then
    log "creating $key"
    mkdir -p /etc/munge
    mungekey --create --keyfile="$key" 2>/dev/null ||
      dd if=/dev/urandom of="$key" bs=1 count=1024 status=none
  fi
  mkdir -p /run/munge /var/lib/munge /var/log/munge
  # Run it as the package's own user when there is one; as root, munged needs --force.
  if id munge >/dev/null 2>&1; then
    chown munge:munge /etc/munge "$key" /run/munge /var/lib/munge /var/log/munge
    chmod 0700 /etc/munge; chmod 0400 "$key"; chmod 0755 /run/munge
    runuser -u munge -- munged >&2 || die "munged failed to start (see /var/log/munge/munged.log)"
  else
    chmod 0400 "$key"
    munged --force >&2 || die "munged failed to start (see /var/log/munge/munged.log)"
  fi
  local i
  for i in $(seq 50); do munge_works && break; sleep 0.1; done
  munge_works || die "munged started but munge -n | unmunge fails (see /var/log/munge/munged.log)"
  # Recorded so that stop ends munged only when this script started it.
  cat /run/munge/munged.pid > "$dir/munged.pid" 2>/dev/null || pgrep -xn munged > "$dir/munged.pid"
}

write_conf() {
  local dir=$1 host=$2 user cpus mem
  user=$(id -un)
  cpus=$(nproc)
  # Leave headroom: slurmd drains a node that reports less memory than RealMemory says.
  mem=$(awk '/^MemTotal:/ { printf "%d", $2 / 1024 * 0.9 }' /proc/meminfo)
  cat > "$dir/slurm.conf" <<EOF
# Written by scripts/slurm_local.sh: a single-node test cluster.
ClusterName=tempo-test
# The address is given so that nothing depends on how this host name resolves.
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
# A requeued job waits for its credential to expire (120 s by default) before it may run again.
AuthInfo=cred_expire=5
# Silences "Configured MailProg is invalid": there is no mail here.
MailProg=/bin/true
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# Finished jobs, one line each, since there is no accounting database for sacct.
JobCompType=jobcomp/filetxt
JobCompLoc=$dir/log/jobcomp.log
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
# Schedule (dependencies included) every second rather than every minute.
SchedulerParameters=sched_interval=1,bf_interval=1,sched_min_interval=100000
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
# Reject at submission what the node can never run, rather than leave it pending forever.
EnforcePartLimits=ALL
# Finished jobs stay in squeue -t all / scontrol show job this long.
MinJobAge=${SLURM_LOCAL_MIN_JOB_AGE:-3600}
KillWait=5
InactiveLimit=0
SlurmdTimeout=30
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
}

# Give up on a start: show the logs' tails, stop what was started, exit 1.
fail() {
  local dir=$1; shift
  tail -n 20 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" >&2 2>/dev/null || true
  stop "$dir" 2>/dev/null || true
  die "$*; see $dir/log/slurmctld.log and $dir/log/slurmd.log"
}

listening() { timeout 2 bash -c "exec 3<>/dev/tcp/127.0.0.1/$1" 2>/dev/null; }

start() {
  local dir=$1 host conf state port i d
  mkdir -p "$dir"
  dir=$(cd "$dir" && pwd)
  conf=$dir/slurm.conf
  ensure_packages
  host=$(hostname -s)
  if alive "$dir/slurmctld.pid" && alive "$dir/slurmd.pid"; then
    log "already running in $dir"
    echo "export SLURM_CONF=$conf"
    return 0
  fi
  stop "$dir" 2>/dev/null || true
  # Another cluster on these ports would answer sinfo in place of ours.
  for port in "$CTLD_PORT" "$SLURMD_PORT"; do
    if listening "$port"; then
      die "port $port is in use (another Slurm?); set SLURM_LOCAL_CTLD_PORT / SLURM_LOCAL_SLURMD_PORT"
    fi
  done
  mkdir -p "$dir/state" "$dir/spool" "$dir/log"
  ensure_munged "$dir"
  write_conf "$dir" "$host"
  export SLURM_CONF=$conf
  slurmctld -f "$conf" >&2 || fail "$dir" "slurmctld failed to start"
  slurmd -f "$conf" -N "$host" >&2 || fail "$dir" "slurmd failed to start"
  for i in $(seq $((TIMEOUT * 2))); do
    state=$(sinfo -h -N -n "$host" -o %t 2>/dev/null | head -1 || true)
    [ "$state" = idle ] && break
    # A node whose hardware falls short of slurm.conf stays invalid for good.
    [ "$state" = inval ] && fail "$dir" "node $host is invalid (slurm.conf asks for more than it has)"
    # Daemons write their pid file once they run; one that is gone after that has failed.
    for d in slurmctld slurmd; do
      if [ "$i" -gt 4 ] && ! alive "$dir/$d.pid"; then fail "$dir" "$d exited"; fi
    done
    sleep 0.5
  done
  [ "$state" = idle ] || fail "$dir" "node $host not idle after ${TIMEOUT}s (state '${state:-none}')"
  log "node $host idle in $dir (logs in $dir/log)"
  echo "export SLURM_CONF=$conf"
}

# Stop daemons by pid file: TERM to all at once (each takes about 2 s to exit), KILL to those that linger.
stop_pids() {
  local file pid i pids=()
  for file in "$@"; do
    if alive "$file"; then pids+=("$(cat "$file")"); kill -TERM "${pids[-1]}" 2>/dev/null || true; fi
  done
  for pid in "${pids[@]}"; do
    for i in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
  done
  rm -f "$@"
}

stop() {
  local dir=$1
  [ -d "$dir" ] || return 0
  dir=$(cd "$dir" && pwd)
  # Without cgroups nothing reaps a job's processes once slurmd is gone, so cancel the jobs first.
  if alive "$dir/slurmctld.pid" && [ -f "$dir/slurm.conf" ]; then
    SLURM_CONF=$dir/slurm.conf timeout 10 scancel --quiet --full --user="$(id -un)" 2>/dev/null || true
    local i
    for i in $(seq 50); do
      [ -z "$(SLURM_CONF=$dir/slurm.conf timeout 5 squeue -h -t running,completing -o %i 2>/dev/null)" ] &&
        break
      sleep 0.2
    done
  fi
  stop_pids "$dir/slurmd.pid" "$dir/slurmctld.pid" "$dir/munged.pid"
}

case "${1:-}" in
  start|stop)
    [ $# -eq 2 ] || die "usage: $0 start|stop DIR"
    "$1" "$2"
    ;;
  *) die "usage: $0 start|stop DIR" ;;
esac
