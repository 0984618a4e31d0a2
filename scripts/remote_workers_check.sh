#!/usr/bin/env bash
# torcs_worker.launch run as on other machines: a master, train_torcs.launch remote_envs:=true
# envs:=3, and three `roslaunch bamddpg torcs_worker.launch index:=k` as separate roslaunch
# processes, each with its own ROS_HOME and log directory as on its own host (one machine here:
# the SCR links stay on loopback either way, only ROS topics cross between the processes).
# Trains ROUNDS rounds, checks that member k drove worker k's car in every episode, then stops
# worker 2 and checks that the trainer reports it and ends instead of hanging.
#   remote_workers_check.sh [--rounds 10] [--base-port 3301] [--master-port 11491] [--out DIR]
# Prints what it found; exit status 0 when every check held.
set -uo pipefail
here=$(dirname "${BASH_SOURCE[0]}")
source "$here/env.sh"

rounds=10 base_port=3301 master_port=11491 out=
while [ $# -gt 0 ]; do
  case "$1" in
    --rounds) rounds=$2; shift 2 ;;
    --base-port) base_port=$2; shift 2 ;;
    --master-port) master_port=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    *) echo "remote_workers_check: unknown option $1 (see the header of this script)" >&2; exit 2 ;;
  esac
done
[ -f "$workspace/devel/setup.bash" ] || { echo "remote_workers_check: build first (bash scripts/build.sh)" >&2; exit 1; }
set +u
source "$workspace/devel/setup.bash"
set -u
[ -n "$out" ] || out=$(mktemp -d -t bamddpg_workers.XXXXXX)
mkdir -p "$out"
export ROS_MASTER_URI=http://127.0.0.1:$master_port ROS_IP=127.0.0.1
pids=()
cleanup() {
  set +e
  for pid in "${pids[@]}"; do kill -INT "$pid" 2> /dev/null; done
  sleep 3
  for pid in "${pids[@]}"; do kill -KILL "$pid" 2> /dev/null; done
  wait 2> /dev/null
}
trap cleanup EXIT
failed=0
check() {  # $1: 0 when it held; $2: what
  if [ "$1" = 0 ]; then echo "remote_workers_check: ok: $2"; else echo "remote_workers_check: FAILED: $2"; failed=1; fi
}

ROS_HOME=$out/master roscore -p "$master_port" > "$out/master.log" 2>&1 &
pids+=($!)
for _ in $(seq 1 30); do rostopic list > /dev/null 2>&1 && break; sleep 1; done
for k in 0 1 2; do
  ROS_HOME=$out/worker$k roslaunch bamddpg torcs_worker.launch index:=$k base_port:="$base_port" > "$out/worker$k.log" 2>&1 &
  pids+=($!)
  eval "worker_$k=\$!"
done
rostopic echo -p /trainer/episode > "$out/episodes.csv" 2> /dev/null &
pids+=($!)
# Far more rounds than the check waits for: the trainer must still be training when worker 2 stops.
ROS_HOME=$out/trainer roslaunch bamddpg train_torcs.launch remote_envs:=true envs:=3 episodes:=100000 \
  evaluate:=false diagnostics:=false out:="$out/run" force:=true > "$out/trainer.log" 2>&1 &
trainer=$!
pids+=($trainer)

episodes_seen() { tail -n +2 "$out/episodes.csv" 2> /dev/null | grep -c . ; }
started=$(date +%s)
while [ "$(episodes_seen)" -lt $((3 * rounds)) ] && [ $(($(date +%s) - started)) -lt 600 ]; do
  kill -0 "$trainer" 2> /dev/null || break
  sleep 2
done
seen=$(episodes_seen)
check "$([ "$seen" -ge $((3 * rounds)) ] && echo 0 || echo 1)" "$seen episodes of $((3 * rounds)) in $(($(date +%s) - started)) s"
# rostopic's CSV: the header names the columns (field.env, field.member).
mismatched=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) { if ($i == "field.env") e = i; if ($i == "field.member") m = i }; next }
                      $e != $m { n++ } END { print n + 0 }' "$out/episodes.csv")
per_env=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "field.env") e = i; next } { c[$e]++ }
                   END { printf "env0 %d, env1 %d, env2 %d", c[0], c[1], c[2] }' "$out/episodes.csv")
check "$mismatched" "every episode's member drove its own worker's car ($per_env; $mismatched mismatched)"

# A worker machine goes away: its roslaunch ends, with its bridge and TORCS.
stopped=$(date +%s)
kill -INT "$worker_2"
ended=1
for _ in $(seq 1 120); do
  kill -0 "$trainer" 2> /dev/null || { ended=0; break; }
  sleep 1
done
took=$(($(date +%s) - stopped))
check "$ended" "the trainer ended ${took} s after worker 2 stopped (its step_timeout is 30 s)"
reason=$(grep -m1 "training stopped" "$out/trainer.log" | sed 's/\x1b\[[0-9;]*m//g')
check "$([ -n "$reason" ] && echo "$reason" | grep -q env2 && echo 0 || echo 1)" "the trainer named the missing worker: ${reason:-nothing}"
check "$([ -f "$out/run/run.ckpt" ] && echo 0 || echo 1)" "what was learned is saved ($out/run/run.ckpt)"
echo "remote_workers_check: logs in $out"
exit $failed
