# Sourced by the other scripts: where the catkin workspace lives and a PATH whose python3 has the
# ROS modules (a pyenv python3 earlier on PATH does not).
# The workspace (build/, devel/) is .ws in the repository, or $BAMDDPG_WS. Its source folder, which
# holds a link to the repository, lives outside the repository: inside, the link would make a
# loop that tools walking the tree with `find -L` (rosrun) complain about.
repo_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
workspace=${BAMDDPG_WS:-$repo_root/.ws}
sources=${BAMDDPG_SOURCES:-${XDG_CACHE_HOME:-$HOME/.cache}/bamddpg/src-$(printf '%s' "$repo_root" | md5sum | cut -c1-12)}
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
export ROS_HOME=${ROS_HOME:-$workspace/ros_home}
catkin_args=(-C "$workspace" --source "$sources" -DCMAKE_BUILD_TYPE=Release
             -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3)
