#!/usr/bin/env bash
# Installs every Debian package bamddpg needs to build, test and run. Safe to run again.
set -euo pipefail

packages=(
  # build
  cmake g++ make catkin
  # ROS 1 from Debian
  ros-core-dev libroscpp-dev ros-message-generation ros-message-runtime
  libstd-msgs-dev libstd-srvs-dev libsensor-msgs-dev libgeometry-msgs-dev ros-rosgraph-msgs
  libtf2-dev libtf2-ros-dev libnav-msgs-dev libvisualization-msgs-dev
  librosbag-dev python3-rosbag python3-rostopic python3-rosgraph rosout
  # Python bindings of the standard messages, for rostopic, rosservice and rosbag
  python3-std-msgs python3-std-srvs python3-sensor-msgs python3-geometry-msgs python3-tf2-msgs python3-rosgraph-msgs
  python3-diagnostic-msgs python3-nav-msgs python3-visualization-msgs
  librostest-dev python3-rostest libdiagnostic-updater-dev python3-diagnostic-updater ros-robot-state-publisher
  librobot-state-publisher-dev rosbash tf2-tools
  # diagnostic_aggregator's node and its package.xml (launch/diagnostics.launch)
  libdiagnostic-aggregator-tools libdiagnostic-aggregator-dev
  # rosdep and Debian's own rosdep data (scripts/rosdep_check.sh)
  python3-rosdep2
  # core library
  libeigen3-dev liburdfdom-dev liburdfdom-headers-dev zlib1g-dev
  # the tools read config/*.yaml
  libyaml-cpp-dev
  # the TORCS simulator (its robot headers come from the source package: fetch_torcs_headers.sh)
  torcs libplib-dev
  # tests; the fuzzers (scripts/fuzz.sh: libFuzzer, ASan, UBSan)
  libgtest-dev googletest clang-14 libclang-rt-14-dev
  # the C++ style check (scripts/check_format.sh)
  clang-format-14
  # learning-curve plots (scripts/plot_runs.py); a German locale for the SCR locale test
  python3-matplotlib locales
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages already installed"
  exit 0
fi
echo "install_deps: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
"${sudo_cmd[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
