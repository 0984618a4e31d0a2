#!/usr/bin/env bash
# Runs one headless TORCS race with bamddpg_scr cars, which SCR clients drive over UDP, and prints
# the results file. No root needed and nothing written under /usr: a private library directory
# (stock modules linked, our driver added) and a fresh local directory per run.
#   torcs_race.sh --driver-dir DIR [--track road/aalborg] [--laps 1] [--cars 1] [--port 3001]
#                 [--sync] [--timeout-ms 10] [--time-limit 600] [--work DIR] [--address 127.0.0.1]
#                 [--borders FILE] [--serve] [--robot MODULE:INDEX] [--id SCR] [--identify-s 60]
#                 [--sync-limit-s 30]
# DIR holds bamddpg_scr.so. --id: the SCR id our robot answers (SCR(init ...) from the client);
# TorcsRace gives every set of races a random one, so that no other local process can drive them. --robot: the race's one car is TORCS's own robot MODULE (berniw, bt,
# inferno, ...) driving its car INDEX, no SCR client (scripts/robot_laps.py); no --driver-dir needed. --borders: the robot writes the track's borders to FILE (for rviz).
# --identify-s: how long a race waits for its client's init; --sync-limit-s: how long a --sync race
# waits for an answer. Every BAMDDPG_SCR_* variable the robot reads is set here from these options,
# and no other is passed on: the caller's shell cannot change a race.
# Exit status: 0 when the race ran and wrote results, 1 otherwise.
# --serve (TorcsRace's mode, for a program that starts many races of one configuration): prepares
# the race files once and, instead of racing, prints how to start torcs-bin, one item a line
# ("dir D", "log F", "results D", "group G", "env NAME=VALUE", "arg A", then "ready"; a failure
# prints its message and exits 1). The program then starts each race itself, in process group G
# (no shell, no process but torcs-bin), and keeps this script's standard input open. Its end (the
# program gone, SIGKILL included) makes the guard below kill group G and remove the race files.
# --time-limit does not apply: the program that starts the races ends them.
set -euo pipefail

track=road/aalborg laps=1 cars=1 port=3001 sync=0 timeout_ms=10 time_limit=600 driver_dir= work= address=127.0.0.1 borders= serve=0 robot= id=SCR identify_s=60 sync_limit_s=30
while [ $# -gt 0 ]; do
  case "$1" in
    --driver-dir) driver_dir=$2; shift 2 ;;
    --track) track=$2; shift 2 ;;
    --laps) laps=$2; shift 2 ;;
    --cars) cars=$2; shift 2 ;;
    --port) port=$2; shift 2 ;;
    --sync) sync=1; shift ;;
    --timeout-ms) timeout_ms=$2; shift 2 ;;
    --time-limit) time_limit=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    --address) address=$2; shift 2 ;;
    --borders) borders=$2; shift 2 ;;
    --serve) serve=1; shift ;;
    --robot) robot=$2; shift 2 ;;
    --id) id=$2; shift 2 ;;
    --identify-s) identify_s=$2; shift 2 ;;
    --sync-limit-s) sync_limit_s=$2; shift 2 ;;
    *) echo "torcs_race: unknown option $1" >&2; exit 2 ;;
  esac
done
data=/usr/share/games/torcs
stock=/usr/lib/x86_64-linux-gnu/torcs
[ -x "$stock/torcs-bin" ] || { echo "torcs_race: TORCS is not installed ($stock/torcs-bin)" >&2; exit 1; }
robot_module= robot_index=
if [ -n "$robot" ]; then
  robot_module=${robot%%:*} robot_index=${robot#*:}
  [[ "$robot_module" =~ ^[a-z0-9_]+$ && "$robot_index" =~ ^[0-9]$ ]] \
    || { echo "torcs_race: --robot must be MODULE:INDEX (berniw:3), not '$robot'" >&2; exit 1; }
  [ -f "$stock/drivers/$robot_module/$robot_module.so" ] \
    || { echo "torcs_race: no TORCS robot $robot_module in $stock/drivers" >&2; exit 1; }
  [ "$serve" = 0 ] || { echo "torcs_race: --robot races are not served (--serve)" >&2; exit 1; }
else
  [ -f "$driver_dir/bamddpg_scr.so" ] || { echo "torcs_race: no bamddpg_scr.so in --driver-dir '$driver_dir'" >&2; exit 1; }
fi
[ -d "$data/tracks/$track" ] || { echo "torcs_race: no track $track under $data/tracks" >&2; exit 1; }
[ "$cars" -ge 1 ] && [ "$cars" -le 10 ] || { echo "torcs_race: --cars must be 1..10" >&2; exit 1; }
[[ "$id" =~ ^[A-Za-z0-9_-]{1,64}$ ]] || { echo "torcs_race: --id must be 1-64 letters, digits, _ or -" >&2; exit 1; }
for seconds in "$identify_s" "$sync_limit_s" "$timeout_ms"; do
  [[ "$seconds" =~ ^[0-9]+([.][0-9]+)?$ && ! "$seconds" =~ ^0+([.]0+)?$ ]] \
    || { echo "torcs_race: --identify-s, --sync-limit-s and --timeout-ms must be positive numbers, not '$seconds'" >&2; exit 1; }
done

# The guard: torcs-bin and the temporary directories must not outlive this script however it
# ends, SIGKILL included, when no trap of ours runs. The guard holds the only read end of a pipe
# that this script alone writes to; the pipe's end of file (this script gone) makes it kill the
# race's process group and remove the paths it was told of. Each path is told before it exists.
guard() {
  set +e
  trap '' INT TERM HUP  # a Ctrl-C meant for the launcher must not stop its cleaning up
  local line group= paths=()
  while IFS= read -r line; do
    case "$line" in
      group\ *) group=${line#group } ;;
      path\ *) paths+=("${line#path }") ;;
    esac
  done
  # The process first, then its group: once it is dead it cannot start a group that the kill
  # of the group would miss (it may be killed before or after its setsid).
  [ "$group" = - ] || [ -z "$group" ] || kill -9 -- "$group" "-$group" 2> /dev/null
  # Only what is still there: after a normal end the launcher removed it, and a race start
  # should not pay for an rm of nothing.
  local left=() path
  for path in "${paths[@]}"; do
    [ -e "$path" ] || [ -L "$path" ] && left+=("$path")
  done
  [ "${#left[@]}" -eq 0 ] || rm -rf -- "${left[@]}"
}
# In a session of its own: a SIGKILL of this script's process group (a shell's job kill, `timeout
# -s KILL` of a process group) must not take the guard with it.
exec {guard_fd}> >(exec setsid bash -c "$(declare -f guard); guard" > /dev/null 2>&1)
# Nothing is made until the guard has left this script's process group: before its setsid (a busy
# machine may not have run it yet) a SIGKILL of the group would take it along, and what it was
# told of would stay.
group_of() {  # sets $group to process $1's process group, read from /proc without a fork; empty when it is gone
  local stat=
  group=
  read -r stat 2> /dev/null < "/proc/$1/stat" || return 0
  read -r _ _ group _ <<< "${stat##*) }"
}
guard_pid=$!
group_of $$
own_group=$group
group_of "$guard_pid"
while [ "$group" = "$own_group" ]; do
  sleep 0.005
  group_of "$guard_pid"
done
# A guard gone (killed by hand) makes a tell fail, not kill this script before its cleanup.
trap '' PIPE
tell_guard() { echo "$1" >&"$guard_fd" 2> /dev/null || true; }
# Makes directory $1 after telling the guard; fails on a name that exists (mktemp -u names it).
make_guarded_dir() {
  tell_guard "path $1"
  mkdir -m 700 -- "$1"
}

# Without --work the race runs in a temporary directory that goes with it (training starts
# thousands of races); its results file is then printed whole instead of by name.
temporary=0
if [ -z "$work" ]; then
  work=$(mktemp -u -d -t bamddpg_torcs.XXXXXX)
  make_guarded_dir "$work" || { echo "torcs_race: cannot make $work" >&2; exit 1; }
  temporary=1
fi
lib=$work/lib local=$work/local
# Training starts a race every episode: each command here costs a process start, so builtins do
# what they can (a temporary directory is new, so it has nothing to remove).
[ "$temporary" = 1 ] || rm -rf "$lib" "$local"
mkdir -p "$lib/drivers" "$local/drivers/bamddpg_scr"
ln -s "$stock/modules" "$stock/lib" "$lib/"
if [ -n "$robot_module" ]; then
  ln -s "$stock/drivers/$robot_module" "$lib/drivers/$robot_module"
else
  case "$driver_dir" in
    /*) driver_path=$driver_dir ;;
    *) driver_path=$PWD/$driver_dir ;;
  esac
  ln -s "$driver_path" "$lib/drivers/bamddpg_scr"
fi
# TORCS's own set-up of a local directory takes half a second, more than the rest of a race start:
# it runs once into a cache, and every race copies the result (milliseconds). A set-up that did
# not write the Quick Race configuration is not cached: the next race tries again.
template=${XDG_CACHE_HOME:-$HOME/.cache}/bamddpg/torcs-local-$(stat -c %Y "$stock/setup_linux.sh")
if [ ! -d "$template" ]; then
  mkdir -p "${template%/*}"
  fresh=$(mktemp -u -d "$template.XXXXXX")
  make_guarded_dir "$fresh" || { echo "torcs_race: cannot make $fresh" >&2; exit 1; }
  (cd "$data" && bash "$stock/setup_linux.sh" "$fresh" > /dev/null 2>&1) || true
  if [ ! -f "$fresh/config/raceman/quickrace.xml" ]; then
    rm -rf "$fresh"
    echo "torcs_race: TORCS's setup_linux.sh did not set up a local directory in $fresh" >&2
    exit 1
  fi
  mv -T "$fresh" "$template" 2> /dev/null || rm -rf "$fresh"  # a parallel race made it first
fi
cp -a "$template/." "$local/"
{
  echo '<?xml version="1.0" encoding="UTF-8"?>'
  echo '<params name="bamddpg_scr" type="robotdef"><section name="Robots"><section name="index">'
  for ((i = 0; i < 10; i++)); do
    echo "<section name=\"$i\"><attstr name=\"name\" val=\"bamddpg_scr $i\"/><attstr name=\"desc\" val=\"SCR client car\"/>"
    echo "<attstr name=\"team\" val=\"bamddpg\"/><attstr name=\"author\" val=\"bamddpg\"/><attstr name=\"car name\" val=\"car1-trb1\"/>"
    echo "<attnum name=\"race number\" val=\"$((i + 1))\"/></section>"
  done
  echo '</section></section></params>'
} > "$local/drivers/bamddpg_scr/bamddpg_scr.xml"

race=$work/race.xml
{
  echo '<?xml version="1.0" encoding="UTF-8"?>'
  echo '<params name="Quick Race" type="param" mode="mw">'
  echo '<section name="Header"><attstr name="name" val="Quick Race"/><attnum name="priority" val="10"/></section>'
  echo "<section name=\"Tracks\"><attnum name=\"maximum number\" val=\"1\"/><section name=\"1\">"
  echo "<attstr name=\"name\" val=\"${track##*/}\"/><attstr name=\"category\" val=\"${track%/*}\"/></section></section>"
  echo '<section name="Races"><section name="1"><attstr name="name" val="Quick Race"/></section></section>'
  echo '<section name="Quick Race"><attnum name="distance" val="0"/><attstr name="type" val="race"/>'
  echo '<attstr name="starting order" val="drivers list"/><attstr name="restart" val="yes"/>'
  echo "<attstr name=\"display mode\" val=\"results only\"/><attnum name=\"laps\" val=\"$laps\"/>"
  echo '<section name="Starting Grid"><attnum name="rows" val="2"/><attnum name="distance to start" val="25"/>'
  echo '<attnum name="distance between columns" val="20"/><attnum name="offset within a column" val="10"/>'
  echo '<attnum name="initial speed" val="0"/><attnum name="initial height" val="0.2"/></section></section>'
  echo '<section name="Drivers"><attnum name="maximum number" val="40"/>'
  if [ -n "$robot_module" ]; then
    echo "<section name=\"1\"><attnum name=\"idx\" val=\"$robot_index\"/><attstr name=\"module\" val=\"$robot_module\"/></section>"
  else
    for ((i = 0; i < cars; i++)); do
      echo "<section name=\"$((i + 1))\"><attnum name=\"idx\" val=\"$i\"/><attstr name=\"module\" val=\"bamddpg_scr\"/></section>"
    done
  fi
  echo '</section></params>'
} > "$race"

race_env=(BAMDDPG_SCR_ID="$id" BAMDDPG_SCR_ADDRESS="$address" BAMDDPG_SCR_TRACK_BORDERS="$borders" BAMDDPG_SCR_PORT="$port"
  BAMDDPG_SCR_SYNC="$sync" BAMDDPG_SCR_TIMEOUT_MS="$timeout_ms" BAMDDPG_SCR_IDENTIFY_S="$identify_s"
  BAMDDPG_SCR_SYNC_LIMIT_S="$sync_limit_s" LD_LIBRARY_PATH="$stock/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}")
race_command=("$stock/torcs-bin" -l "$local" -L "$lib" -D "$data" -r "$race")

if [ "$serve" = 1 ]; then
  # Every race of this launcher runs in one process group, led by a placeholder from before the
  # first race until the guard kills the group whole. A torcs-bin is in the group from its first
  # instruction, so there is no moment at which the guard could miss it, and the group's number
  # cannot pass to another process while the placeholder holds it. (With job control on, a
  # background job gets a group of its own.)
  set -m
  (
    tell_guard "group $BASHPID"
    exec {guard_fd}>&- < /dev/null > /dev/null 2>&1
    exec sleep infinity
  ) &
  holder=$!
  set +m
  spec=("dir $data" "log $work/torcs.log" "results $local/results" "group $holder")
  for item in "${race_env[@]}"; do spec+=("env $item"); done
  for item in "${race_command[@]}"; do spec+=("arg $item"); done
  for item in "${spec[@]}"; do
    case "$item" in *$'\n'*) echo "torcs_race: a path holds a line break: $item" >&2; exit 1 ;; esac
  done
  printf '%s\n' "${spec[@]}" ready
  exec > /dev/null
  trap 'exit 130' INT TERM
  # Nothing is said on standard input: its end (the program gone, however) is the message.
  while IFS= read -r _; do :; done
  # Removed here, not left to the guard, so that the directory is gone once this script is.
  [ "$temporary" = 0 ] || rm -rf -- "$work"
  exit 0
fi

# torcs-bin must never outlive this script, nor run past the time limit. `timeout` enforces the
# limit; both run in a process group of their own (setsid), which the cleanup here, or the
# guard after a SIGKILL, kills whole. Not the script's own group: that is its caller's.
pid=
cleanup() {
  # Every step must run whatever the one before returned (errexit would stop at the first kill
  # of a process already gone, leaving torcs-bin or the directory behind).
  set +e
  if [ -n "$pid" ]; then
    kill -9 -- "$pid" "-$pid" 2> /dev/null
    wait "$pid" 2> /dev/null
  fi
  tell_guard "group -"  # reaped: its number may be another process's soon
  [ "$temporary" = 1 ] && rm -rf "$work"
  true
}
trap cleanup EXIT
trap 'exec 2> /dev/null; exit 130' INT TERM  # quiet: bash would report the job it kills
cd "$data"
# The robot's variables are set here, none inherited: a stray BAMDDPG_SCR_ADDRESS in the caller's
# shell would open every race to the network, a BAMDDPG_SCR_ZYGOTE_FD name another process's
# socket (this torcs-bin drives its one race itself). The child tells the guard its number before
# it can start anything, and keeps no write end of the guard's pipe.
(
  tell_guard "group $BASHPID"
  exec {guard_fd}>&- < /dev/null
  for inherited in $(compgen -e BAMDDPG_SCR_ || true); do unset "$inherited"; done
  export "${race_env[@]}"
  exec setsid timeout --signal=KILL "$time_limit" "${race_command[@]}"
) > "$work/torcs.log" 2>&1 &
pid=$!
status=0
wait "$pid" || status=$?
tell_guard "group -"
pid=
[ "$status" -eq 137 ] && echo "torcs_race: time limit of $time_limit s reached" >&2
results=
for file in "$local"/results/*/results-*.xml; do
  [ -f "$file" ] && { [ -z "$results" ] || [ "$file" -nt "$results" ]; } && results=$file
done
if [ -z "$results" ]; then
  echo "torcs_race: no results (torcs-bin status $status); its log:" >&2
  tail -n 20 "$work/torcs.log" >&2
  exit 1
fi
if [ "$temporary" = 1 ]; then cat "$results"; else echo "$results"; fi
