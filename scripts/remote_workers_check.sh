#!/usr/bin/env bash
# torcs_worker.launch run as on other machines: a master, train_torcs.launch remote_envs:=true
# envs:=3, and three `roslaunch bamddpg torcs_worker.launch index:=k` as separate roslaunch
# processes, each with its own ROS_HOME and log directory as on its own host. Trains ROUNDS
# rounds, checks that member k drove worker k's car in every episode, then stops worker 2 and
# checks that the trainer reports it and ends, saving what it learned, instead of hanging.
# With --netns, the trainer (with the master) and each worker run in a network namespace of their
# own, joined by veth pairs on a bridge (10.231.0.0/24, ROS_IP per namespace), so ROS's topics
# cross real links; before worker 2 stops, two faults: worker 2's links rate-limited (tc tbf;
# steps/s with and without), then worker 1's link cut for 30 s (ip link down): the trainer
# waits (its step_timeout is 120 s here) and worker 1's episodes go on after it. This kernel has
# no netem qdisc, so delay and loss are not emulated. The namespaces need root; the script
# removes what it made. The SCR links stay on each worker's own loopback either way.
#   remote_workers_check.sh [--netns] [--rounds 10] [--base-port 3301] [--master-port 11491] [--out DIR]
# Prints what it found; exit status 0 when every check held.
set -uo pipefail
here=$(dirname "${BASH_SOURCE[0]}")
source "$here/env.sh"

rounds=10 base_port=3301 master_port=11491 out= netns=0
while [ $# -gt 0 ]; do
  case "$1" in
    --netns) netns=1; shift ;;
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
name=remote_workers_check
[ "$netns" = 0 ] || name=netns_workers_check
failed=0
check() {  # $1: 0 when it held; $2: what
  if [ "$1" = 0 ]; then echo "$name: ok: $2"; else echo "$name: FAILED: $2"; failed=1; fi
}

# Hosts: "trainer" (the master, the trainer, the episode log) and worker0-2.
prefix=bw$$
declare -A address=([trainer]=127.0.0.1 [worker0]=127.0.0.1 [worker1]=127.0.0.1 [worker2]=127.0.0.1)
hosts=(trainer worker0 worker1 worker2)
if [ "$netns" = 1 ]; then
  address=([trainer]=10.231.0.1 [worker0]=10.231.0.10 [worker1]=10.231.0.11 [worker2]=10.231.0.12)
fi
master_uri=http://${address[trainer]}:$master_port
# Sets `run` to "$@" on host $1: in its namespace with --netns, with its ROS_IP and ROS_HOME. Run
# as "${run[@]}", so that `$!` of a background one is the program itself (each step execs).
on() {
  local host=$1
  shift
  run=(env ROS_MASTER_URI="$master_uri" ROS_IP="${address[$host]}" ROS_HOME="$out/$host" "$@")
  [ "$netns" = 0 ] || run=(ip netns exec "$prefix-$host" "${run[@]}")
}
link_of() { local k=${1#worker}; echo "${prefix}v${k:0:1}"; }  # a host's veth end on the bridge (trainer: vt)

netns_up() {
  ip link add "$prefix-br" type bridge && ip link set "$prefix-br" up || return 1
  for host in "${hosts[@]}"; do
    ip netns add "$prefix-$host" || return 1
    ip link add "$(link_of "$host")" type veth peer name eth0 netns "$prefix-$host" || return 1
    ip link set "$(link_of "$host")" master "$prefix-br" up
    ip -n "$prefix-$host" addr add "${address[$host]}/24" dev eth0
    ip -n "$prefix-$host" link set eth0 up
    ip -n "$prefix-$host" link set lo up  # each worker's SCR link
  done
}
netns_down() {
  for host in "${hosts[@]}"; do
    ip netns pids "$prefix-$host" 2> /dev/null | xargs -r kill -KILL 2> /dev/null  # a namespace lives while they do
    ip netns del "$prefix-$host" 2> /dev/null
  done
  ip link del "$prefix-br" 2> /dev/null
}

pids=()
cleanup() {
  set +e
  for pid in "${pids[@]}"; do kill -INT "$pid" 2> /dev/null; done
  sleep 3
  for pid in "${pids[@]}"; do kill -KILL "$pid" 2> /dev/null; done
  wait 2> /dev/null
  [ "$netns" = 0 ] || netns_down
}
trap cleanup EXIT
trap 'exit 130' INT TERM  # through the EXIT trap: the namespaces go too
if [ "$netns" = 1 ]; then
  netns_up || { echo "$name: FAILED: cannot make the network namespaces (root is needed)"; exit 1; }
fi

on trainer roscore -p "$master_port"
"${run[@]}" > "$out/master.log" 2>&1 &
pids+=($!)
on trainer rostopic list
for _ in $(seq 1 30); do "${run[@]}" > /dev/null 2>&1 && break; sleep 1; done
for k in 0 1 2; do
  on worker$k roslaunch bamddpg torcs_worker.launch index:=$k base_port:="$base_port"
  "${run[@]}" > "$out/worker$k.log" 2>&1 &
  pids+=($!)
  eval "worker_$k=\$!"
done
on trainer rostopic echo -p /trainer/episode
"${run[@]}" > "$out/episodes.csv" 2> "$out/episodes.err" &
pids+=($!)
# With --netns, longer than the link cut below and TCP's retransmissions after it.
settings=()
if [ "$netns" = 1 ]; then
  echo "step_timeout: 120.0" > "$out/settings.yaml"
  settings=(settings:="$out/settings.yaml")
fi
# Far more rounds than the check waits for: the trainer must still be training when worker 2 stops.
on trainer roslaunch bamddpg train_torcs.launch remote_envs:=true envs:=3 episodes:=100000 evaluate:=false \
  diagnostics:=false out:="$out/run" force:=true "${settings[@]}"
"${run[@]}" > "$out/trainer.log" 2>&1 &
trainer=$!
pids+=($trainer)

# rostopic's CSV: the header names the columns. Episodes of env $1 (all: -1) so far.
episodes_of() {
  awk -F, -v env="$1" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "field.env") e = i; next }
                       env < 0 || $e == env { n++ } END { print n + 0 }' "$out/episodes.csv" 2> /dev/null
}
# Waits up to $2 s for env $1 (-1: all) to reach $3 episodes; false when the trainer ended first.
wait_episodes() {
  local deadline=$(($(date +%s) + $2))
  while [ "$(episodes_of "$1")" -lt "$3" ] && [ "$(date +%s)" -lt "$deadline" ]; do
    kill -0 "$trainer" 2> /dev/null || return 1
    sleep 1
  done
  [ "$(episodes_of "$1")" -ge "$3" ]
}
# Steps per second, all environments together, over the episodes that ended in the last $1 s
# (the trainer's wall_time): what the trainer learns from.
steps_per_s() {
  awk -F, -v window="$1" '
    NR == 1 { for (i = 1; i <= NF; i++) { if ($i == "field.steps") s = i; if ($i == "field.wall_time") w = i }; next }
    { t[n + 0] = $w; steps[n + 0] = $s; n++ }
    END { if (n < 2) { print 0; exit } first = n - 1; while (first > 0 && t[n - 1] - t[first - 1] <= window) first--
          sum = 0; for (i = first + 1; i < n; i++) sum += steps[i]
          span = t[n - 1] - t[first]; printf "%.0f\n", (span > 0 ? sum / span : 0) }' "$out/episodes.csv"
}

started=$(date +%s)
wait_episodes -1 600 $((3 * rounds))
seen=$(episodes_of -1)
check "$([ "$seen" -ge $((3 * rounds)) ] && echo 0 || echo 1)" "$seen episodes of $((3 * rounds)) in $(($(date +%s) - started)) s"
mismatched=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) { if ($i == "field.env") e = i; if ($i == "field.member") m = i }; next }
                      $e != $m { n++ } END { print n + 0 }' "$out/episodes.csv")
check "$mismatched" "every episode's member drove its own worker's car (env0 $(episodes_of 0), env1 $(episodes_of 1), env2 $(episodes_of 2); $mismatched mismatched)"

injected=0 survived=0
if [ "$netns" = 1 ]; then
  # A slow link: worker 2's both directions through a token bucket.
  sleep 20
  unlimited=$(steps_per_s 20)
  tc qdisc add dev "$(link_of worker2)" root tbf rate 2mbit burst 32kbit latency 400ms
  ip netns exec "$prefix-worker2" tc qdisc add dev eth0 root tbf rate 2mbit burst 32kbit latency 400ms
  injected=$((injected + 1))
  sleep 30
  limited=$(steps_per_s 20)
  tc qdisc del dev "$(link_of worker2)" root
  ip netns exec "$prefix-worker2" tc qdisc del dev eth0 root
  kill -0 "$trainer" 2> /dev/null && survived=$((survived + 1))
  check "$([ "$limited" -gt 0 ] && kill -0 "$trainer" 2> /dev/null && echo 0 || echo 1)" \
    "worker 2 behind 2 Mbit/s each way: the trainer learnt from $limited steps/s against $unlimited unlimited; training went on"

  # A cut link: worker 1 unreachable for 30 s, then back.
  before=$(episodes_of 1)
  ip link set "$(link_of worker1)" down
  injected=$((injected + 1))
  sleep 30
  alive=$(kill -0 "$trainer" 2> /dev/null && echo 0 || echo 1)
  ip link set "$(link_of worker1)" up
  cut_at=$(date +%s)
  if wait_episodes 1 150 $((before + 2)); then
    survived=$((survived + 1))
    check "$alive" "worker 1's link down for 30 s: the trainer waited and worker 1's episodes went on $(($(date +%s) - cut_at)) s after it came back"
  else
    check 1 "worker 1's link down for 30 s: its episodes did not go on within 150 s after it came back (alive during the cut: $([ "$alive" = 0 ] && echo yes || echo no))"
  fi
fi

# A worker machine goes away: its roslaunch ends, with its bridge and TORCS.
stopped=$(date +%s)
kill -INT "$worker_2"
injected=$((injected + 1))
ended=1
for _ in $(seq 1 180); do
  kill -0 "$trainer" 2> /dev/null || { ended=0; break; }
  sleep 1
done
took=$(($(date +%s) - stopped))
check "$ended" "the trainer ended ${took} s after worker 2 stopped"
reason=$(grep -m1 "training stopped" "$out/trainer.log" | sed 's/\x1b\[[0-9;]*m//g')
check "$([ -n "$reason" ] && echo "$reason" | grep -q env2 && echo 0 || echo 1)" "the trainer named the missing worker: ${reason:-nothing}"
check "$([ -f "$out/run/run.ckpt" ] && echo 0 || echo 1)" "what was learned is saved ($out/run/run.ckpt)"
designed=$((1 - ended))  # a stopped worker ends the run, saved
echo "$name: faults injected $injected, survived $survived, ended the run as designed $designed, lost $((injected - survived - designed))"
echo "$name: logs in $out"
exit $failed
