# Sourced by the other scripts: where the catkin workspace lives and a PATH whose python3 has the
# ROS modules (a pyenv python3 earlier on PATH does not).
repo_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
workspace=${BAMDDPG_WS:-$repo_root/.ws}
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
export ROS_HOME=${ROS_HOME:-$workspace/ros_home}
