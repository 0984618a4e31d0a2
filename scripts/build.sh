#!/usr/bin/env bash
# Builds bamddpg in a catkin workspace (default: .ws in the repository, or $BAMDDPG_WS), Release.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"

mkdir -p "$workspace/src"
ln -sfn "$repo_root" "$workspace/src/bamddpg"
cd "$workspace"
catkin_make -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 "$@"
