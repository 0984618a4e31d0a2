#!/usr/bin/env bash
# Builds bamddpg in Release in its catkin workspace (.ws in the repository, or $BAMDDPG_WS).
# Then: source .ws/devel/setup.bash
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"

mkdir -p "$sources" "$workspace"
ln -sfn "$repo_root" "$sources/bamddpg"
catkin_make "${catkin_args[@]}" "$@"
