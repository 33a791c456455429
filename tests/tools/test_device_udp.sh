#!/usr/bin/env bash
# tempo-run over UDP to a tempo-device-sim process (docs/devices.md, "UDP"): the same rollout as in process;
# the device process killed mid-rollout (SIGKILL, as a crash or a pulled cable ends it) gives the safe hold
# within 2 ms of simulated time, a complete rollout file and exit 1 with one line naming the device; SIGTERM
# to a real-time rollout over UDP gives exit 130, a complete file, and the device closed; bad input to
# tempo-device-sim gives one line and the documented exit code.
#   usage: test_device_udp.sh BIN_DIR PYTHON
set -u
bin=$1
py=$2
source "$(dirname "$0")/common.sh"
model=models/sl-ti.json

"$bin/tempo-device-sim" --help | grep -q -- "--kill-after-ticks" || fail "tempo-device-sim --help lacks --kill-after-ticks"

# serve NAME ARGS...: a device process in the background; its port in $port, its pid in $pid.
serve() {
  local name=$1
  shift
  "$bin/tempo-device-sim" --port 0 --port-file "$tmp/$name.port" "$@" > "$tmp/$name.served" 2>&1 &
  pid=$!
  for _ in $(seq 100); do [ -s "$tmp/$name.port" ] && break; sleep 0.05; done
  [ -s "$tmp/$name.port" ] || fail "tempo-device-sim did not start: $(cat "$tmp/$name.served")"
  port=$(cat "$tmp/$name.port")
  # The shipped run config (the in-process rollouts' default) with the device process as its device.
  "$py" -c 'import json, sys; c = json.load(open("data/configs/run.json"))
c["device"] = {"udp": "127.0.0.1:" + sys.argv[1], "timeout_ms": 1000}  # no answer is late on a loaded machine
json.dump(c, open(sys.argv[2], "w"))' "$port" "$tmp/$name.json"
}

# In process and over UDP: the same rollout.
"$bin/tempo-run" --model $model --task B --time 2 --seed 4 --out "$tmp/local.h5" > "$tmp/local.out" \
  || fail "tempo-run in process: $(cat "$tmp/local.out")"
serve same
"$bin/tempo-run" --config "$tmp/same.json" --model $model --task B --time 2 --seed 4 --out "$tmp/udp.h5" \
  > "$tmp/udp.out" || fail "tempo-run over UDP: $(cat "$tmp/udp.out")"

# tempo-record's pair over UDP: both arms of every demonstration served by the device process.
"$py" -c 'import json, sys; c = json.load(open("data/configs/record-demo.json"))
c["device"] = {"udp": "127.0.0.1:" + sys.argv[1], "timeout_ms": 1000}
json.dump(c, open(sys.argv[2], "w"))' "$port" "$tmp/record-udp.json"
"$bin/tempo-record" --config data/configs/record-demo.json --out "$tmp/demos-local.h5" --quiet > /dev/null \
  || fail "tempo-record in process"
"$bin/tempo-record" --config "$tmp/record-udp.json" --out "$tmp/demos-udp.h5" --quiet > /dev/null \
  || fail "tempo-record over UDP"
kill -TERM $pid && wait $pid || fail "tempo-device-sim did not stop on SIGTERM with 0"
grep -q '"sessions":25' "$tmp/same.served" || fail "expected 1 + 2 x 12 sessions: $(cat "$tmp/same.served")"

# Killed after 1500 ticks (1.5 s of simulated time).
serve killed --kill-after-ticks 1500
"$bin/tempo-run" --config "$tmp/killed.json" --model $model --task B --time 2 --seed 4 --out "$tmp/killed.h5" \
  > "$tmp/killed.out" 2> "$tmp/killed.err"
rc=$?
wait $pid 2> /dev/null
[ $rc -eq 1 ] || fail "tempo-run with its device killed exited $rc, expected 1: $(cat "$tmp/killed.err")"
[ "$(wc -l < "$tmp/killed.err")" -eq 1 ] || fail "not one line: $(cat "$tmp/killed.err")"
grep -q "tempo-run: .*udp://127.0.0.1:$port: the device is gone" "$tmp/killed.err" \
  || fail "the line does not name the device: $(cat "$tmp/killed.err")"

# SIGTERM to a real-time rollout over UDP, 1 s in.
serve paced
"$bin/tempo-run" --config "$tmp/paced.json" --model $model --task B --time 2 --seed 4 --realtime \
  --out "$tmp/paced.h5" > "$tmp/paced.out" 2> "$tmp/paced.err" &
run_pid=$!
sleep 1
kill -TERM $run_pid
wait $run_pid
rc=$?
[ $rc -eq 130 ] || fail "tempo-run --realtime stopped by SIGTERM exited $rc, expected 130: $(cat "$tmp/paced.err")"
grep -q "stopped by a signal" "$tmp/paced.err" || fail "no reason for the stop: $(cat "$tmp/paced.err")"
kill -TERM $pid && wait $pid

"$py" - "$tmp" <<'PY' || fail "the rollouts over UDP are not what they should be"
import json, sys, h5py, numpy as np
tmp = sys.argv[1]
def rollout(name):
    f = h5py.File(f"{tmp}/{name}.h5", "r")
    (group,) = f["data"].values()
    return {"t_s": group["t_s"][()]} | {k: group["replica/" + k][()] for k in ("pen_tip_m", "contact_force_N")} | {
        "q": group["replica/q_rad"][()], "tau": group["replica/tau_res_Nm"][()]}
local, udp = rollout("local"), rollout("udp")
for k in local:
    assert np.array_equal(local[k], udp[k]), f"{k} differs over UDP"
a, b = json.load(open(f"{tmp}/local.out")), json.load(open(f"{tmp}/udp.out"))
assert a["verdict"] == b["verdict"], (a["verdict"], b["verdict"])
assert b["device"] == {"transport": "udp", "exchanges": len(local["t_s"]), "lost": 0, "late": 0, "corrupt": 0}, b
# The recordings: every group's traces and attributes equal.
ra, rb = h5py.File(f"{tmp}/demos-local.h5", "r")["data"], h5py.File(f"{tmp}/demos-udp.h5", "r")["data"]
assert sorted(ra) == sorted(rb) and len(ra) == 12, (list(ra), list(rb))
for name in ra:
    ra[name].visititems(lambda n, o: None if not isinstance(o, h5py.Dataset) or np.array_equal(o[()], rb[name][n][()])
                        else sys.exit(f"{name}/{n} differs over UDP"))
    for k, v in ra[name].attrs.items():
        assert np.array_equal(v, rb[name].attrs[k]), (name, k)
# Killed: the hold within 2 ms of the last answered tick, the rows before it whole and equal to the local ones.
k = json.load(open(f"{tmp}/killed.out"))
hold = k["ended_early"]
assert k["safe_hold"]["reason"] == "device lost" and k["safe_hold"]["at_s"] == hold["at_s"], k
assert hold["reason"] == "device lost" and "the device is gone" in hold["detail"], hold
killed = rollout("killed")
n = len(killed["t_s"])
assert n == 1500, n
assert 0 <= hold["at_s"] - killed["t_s"][-1] <= 0.002, (hold, killed["t_s"][-1])
for key in killed:
    assert np.array_equal(killed[key], local[key][:n]), f"{key} differs before the kill"
assert k["device"]["lost"] == 2, k["device"]
# Stopped by SIGTERM: a whole file, the reason recorded, the device closed (its process says no open session).
p = json.load(open(f"{tmp}/paced.out"))
# (the loaded machine may have held it already for a deadline overrun: the end is recorded apart)
assert p["ended_early"]["reason"] == "interrupted" and "realtime" in p, p
assert p["safe_hold"]["at_s"] <= p["ended_early"]["at_s"], p
paced = rollout("paced")
assert 100 < len(paced["t_s"]) < len(local["t_s"]), len(paced["t_s"])  # a loaded machine starts slower
assert np.isfinite(paced["q"]).all()
PY
# The device process's last line: what it served, no session left open.
tail -1 "$tmp/paced.served" | grep -q '"open":0' || fail "the device was not closed: $(cat "$tmp/paced.served")"
tail -1 "$tmp/same.served" | grep -q '"open":0' || fail "a session left open: $(cat "$tmp/same.served")"

# Bad input to tempo-device-sim.
expect_error 2 "port" "$tmp/none" -- "$bin/tempo-device-sim" --port 70000
serve busy
expect_error 5 "127.0.0.1:$port: cannot bind" "$tmp/none" -- "$bin/tempo-device-sim" --port "$port"
kill -TERM $pid && wait $pid
echo "PASS"
