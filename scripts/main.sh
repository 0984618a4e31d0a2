#!/usr/bin/env bash
# The main job, driving: installs, builds, then
#   1. evaluates the shipped policy over ROS: every subpolicy and the aggregate drive up to 5000
#      steps of Aalborg, CG1 and CG2 in the real TORCS (Tables 4-6);
#   2. trains a fresh ensemble with the same configuration, showing every episode and a lap
#      check of the aggregate every few episodes, and evaluates the best lap check's ensemble and
#      the one it ended with the same way.
#   --config road|racing|eq14 (road, the default: config/racing_road_pulses.yaml and
#   policies/road_actors.ckpt, eight road tracks for 1.8 M steps; racing: config/racing.yaml and
#   policies/racing_actors.ckpt, Aalborg for 15 minutes; eq14: the package's eq. 14 defaults and
#   policies/aalborg_actors.ckpt, Aalborg for 15 minutes)
#   --minutes M (a wall-time budget; road: none, its steps bound it)  --track T (the configuration's)
#   --seed N (road: 2, the shipped road policy's; otherwise 4)  --members N (3)  --out DIR (out/)
#   --skip-shipped  --skip-training
set -euo pipefail
here=$(dirname "${BASH_SOURCE[0]}")
source "$here/env.sh"

minutes= track= seed= members=3 out="$repo_root/out" shipped=1 training=1 config=road
while [ $# -gt 0 ]; do
  case "$1" in
    --config) config=$2; shift 2 ;;
    --minutes) minutes=$2; shift 2 ;;
    --track) track=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --members) members=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --skip-shipped) shipped=0; shift ;;
    --skip-training) training=0; shift ;;
    *) echo "main.sh: unknown option $1 (see the header of this script)" >&2; exit 2 ;;
  esac
done

case "$config" in
  road) policy=$repo_root/policies/road_actors.ckpt settings=$repo_root/config/racing_road_pulses.yaml ;;
  racing) policy=$repo_root/policies/racing_actors.ckpt settings=$repo_root/config/racing.yaml ;;
  eq14) policy=$repo_root/policies/aalborg_actors.ckpt settings= ;;
  *) echo "main.sh: --config must be road, racing or eq14" >&2; exit 2 ;;
esac
# Aalborg for 15 minutes unless said; the road configuration names its tracks and steps itself.
if [ "$config" = road ]; then seed=${seed:-2}; else minutes=${minutes:-15} track=${track:-road/aalborg} seed=${seed:-4}; fi
bash "$here/install_deps.sh"
mkdir -p "$out"
echo "building (log: $out/build.log)"
bash "$here/build.sh" > "$out/build.log" 2>&1 || { tail -n 40 "$out/build.log" >&2; exit 1; }
set +u
source "$workspace/devel/setup.bash"
set -u
lib="$workspace/devel/lib/bamddpg"

if [ "$shipped" = 1 ]; then
  echo "== 1. The shipped policy ($(basename "$policy")), 5000 steps of each track (roslaunch bamddpg eval_torcs.launch)"
  mkdir -p "$out/shipped"
  rm -f "$out/shipped/table4.md"
  # roslaunch ends with 0 when a required node dies: the table says whether the evaluator finished.
  if ! roslaunch bamddpg eval_torcs.launch checkpoint:="$policy" settings:="$settings" out:="$out/shipped" \
    port:=3081 > "$out/shipped/eval.log" 2>&1 || [ ! -s "$out/shipped/table4.md" ]; then
    tail -n 30 "$out/shipped/eval.log" >&2
    echo "main.sh: the shipped policy's evaluation failed (log: $out/shipped/eval.log)" >&2
    exit 1
  fi
  cat "$out/shipped/table4.md"
fi

if [ "$training" = 1 ]; then
  echo
  budget="${minutes:+$minutes minutes}"
  echo "== 2. A fresh ensemble ($config): $members members, seed $seed, ${budget:-the step budget of $(basename "$settings")} on ${track:-its tracks}"
  # An interrupted run of this seed goes on from its last checkpoint; a finished one is kept and
  # the new run gets the next free directory.
  run="$out/torcs_seed$seed"
  for n in 2 3 4 5 6 7 8 9; do
    [ -e "$run/result.json" ] || break
    run="$out/torcs_seed$seed.$n"
  done
  if [ -e "$run/run.ckpt" ] && [ ! -e "$run/result.json" ]; then
    echo "resuming the interrupted run in $run"
    "$lib/bamddpg_torcs_experiment" --resume "$run" --port 3001
  else
    # Each member drives its own race (the default) up to 5 races; larger ensembles take turns on one.
    envs=$members; [ "$members" -le 5 ] || envs=1
    "$lib/bamddpg_torcs_experiment" --race-script "$here/torcs_race.sh" --driver-dir "$lib/torcs_driver" \
      --members "$members" --envs "$envs" --seed "$seed" ${track:+--track "$track"} ${minutes:+--minutes "$minutes"} \
      --episodes 100000 --port 3001 --out "$run" --force ${settings:+--settings "$settings"}
  fi
  /usr/bin/python3 "$here/plot_runs.py" "$run" --out "$run/learning_curves.png" > /dev/null
  echo "Learning curves: $run/learning_curves.png"
  # A run none of whose lap checks lapped keeps no best_actors.ckpt: the last actors are then the ones to drive.
  if [ -f "$run/best_actors.ckpt" ]; then
    echo "Checkpoints in $run: run.ckpt (everything, for --resume), best_actors.ckpt (the kept lap check),"
    echo "  actors.ckpt (the last); to drive one:"
    drive=$run/best_actors.ckpt
  else
    echo "Checkpoints in $run: run.ckpt (everything, for --resume) and actors.ckpt (the last; no lap check"
    echo "  lapped, so none was kept); to drive it:"
    drive=$run/actors.ckpt
  fi
  echo "  roslaunch bamddpg drive_torcs.launch checkpoint:=$drive${settings:+ settings:=$settings}"
fi
