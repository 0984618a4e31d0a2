#!/usr/bin/env bash
# The install space as a user of the package gets it: `catkin_make install` into the workspace's
# install/, then, with only install/setup.bash sourced, drive_torcs.launch drives the shipped
# policy in the real TORCS, recording it into a new directory, until the car has answered STEPS
# packets, and the bag is there. Writes a JUnit result for catkin_test_results when given a path;
# prints what it found.
#   install_check.sh [--steps 300] [--port 3071] [--xml FILE]
set -uo pipefail
here=$(dirname "${BASH_SOURCE[0]}")
source "$here/env.sh"

steps=300 port=3071 xml=
while [ $# -gt 0 ]; do
  case "$1" in
    --steps) steps=$2; shift 2 ;;
    --port) port=$2; shift 2 ;;
    --xml) xml=$2; shift 2 ;;
    *) echo "install_check: unknown option $1 (see the header of this script)" >&2; exit 2 ;;
  esac
done
install_dir=$workspace/install
log=$workspace/install_check.log
: > "$log"
verdict() {  # $1: empty when passed, else the failure
  if [ -n "$xml" ]; then
    junit_one_case "$xml" install_space drive_torcs_from_the_install_space "$([ -n "$1" ] && echo failed || echo passed)" "$1"
  fi
  if [ -n "$1" ]; then echo "install_check: FAILED: $1 (log: $log)"; exit 1; fi
  echo "install_check: passed"
  exit 0
}

torcs_headers=
[ "${BAMDDPG_SKIP_TORCS:-0}" != 1 ] && torcs_headers=$(bash "$here/fetch_torcs_headers.sh")
if [ -z "$torcs_headers" ] && [ "${BAMDDPG_REQUIRE_TORCS:-0}" != 1 ]; then
  [ -n "$xml" ] && junit_one_case "$xml" install_space drive_torcs_from_the_install_space skipped \
    "built without TORCS (BAMDDPG_SKIP_TORCS=1)"
  echo "install_check: skipped (built without TORCS)"
  exit 0
fi
catkin_make "${catkin_args[@]}" -DBAMDDPG_TORCS_HEADERS="$torcs_headers" install >> "$log" 2>&1 \
  || verdict "catkin_make install failed"
[ -f "$install_dir/lib/bamddpg/torcs_driver/bamddpg_scr.so" ] || verdict "no robot module in the install space"

# A shell that knows only the install space (not devel/ nor the sources), with its own master.
(
  unset ROS_PACKAGE_PATH CMAKE_PREFIX_PATH LD_LIBRARY_PATH PYTHONPATH ROSLISP_PACKAGE_DIRECTORIES PKG_CONFIG_PATH
  set +u
  source "$install_dir/setup.bash"
  set -u
  export ROS_MASTER_URI=http://127.0.0.1:11471 ROS_HOME=$workspace/ros_home_install
  share=$(rospack find bamddpg)
  echo "install_check: bamddpg found at $share" >> "$log"
  case "$share" in "$install_dir"/*) ;; *) echo "install_check: rospack finds bamddpg at $share, not in $install_dir" >> "$log"; exit 3 ;; esac
  # Recorded into a directory that does not exist yet: the launch makes it.
  bag_dir=$workspace/install_check_bag/drive
  rm -rf "$workspace/install_check_bag"
  roslaunch -p 11471 bamddpg drive_torcs.launch port:="$port" use_sim_time:=false diagnostics:=false races:=0 \
    record:=true out:="$bag_dir" >> "$log" 2>&1 &
  launch=$!
  reached=0
  for _ in $(seq 1 90); do
    sleep 1
    kill -0 "$launch" 2> /dev/null || break
    step=$(timeout 5 rostopic echo -n 1 /env0/car_command/step 2> /dev/null | head -1)
    if [[ "$step" =~ ^[0-9]+$ ]] && [ "$step" -ge "$steps" ]; then reached=$step; break; fi
  done
  kill -INT "$launch" 2> /dev/null
  wait "$launch" 2> /dev/null
  echo "install_check: the driver answered step ${reached:-none}" >> "$log"
  [ "$reached" -ge "$steps" ] || exit 4
  [ -s "$bag_dir/drive.bag" ] || exit 5
) >> "$log" 2>&1
case $? in
  0) tail -n 2 "$log"; verdict "" ;;
  3) verdict "rospack does not find bamddpg in the install space" ;;
  4) verdict "drive_torcs.launch from the install space did not reach step $steps" ;;
  5) verdict "drive_torcs.launch record:=true left no bag in a new directory" ;;
  *) verdict "the install-space run failed" ;;
esac
