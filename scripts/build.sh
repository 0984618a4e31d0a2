#!/usr/bin/env bash
# Builds bamddpg in Release in its catkin workspace (.ws in the repository, or $BAMDDPG_WS).
# Then: source .ws/devel/setup.bash
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"

mkdir -p "$sources" "$workspace"
ln -sfn "$repo_root" "$sources/bamddpg"
# The TORCS robot module needs TORCS's headers, fetched once into a cache outside the repository.
# BAMDDPG_SKIP_TORCS=1 builds without the module (and without its tests) on purpose.
torcs_headers=
if [ "${BAMDDPG_SKIP_TORCS:-0}" != 1 ]; then
  torcs_headers=$(bash "$(dirname "${BASH_SOURCE[0]}")/fetch_torcs_headers.sh")
fi
catkin_make "${catkin_args[@]}" -DBAMDDPG_TORCS_HEADERS="$torcs_headers" "$@"
