#!/usr/bin/env bash
# rosdep check of package.xml against Debian's own rosdep data (python3-rosdep2 ships it in
# /usr/share/python3-rosdep2/debian.yaml), offline: a private sources list holding only that file
# and an empty rosdistro index, so nothing is fetched from GitHub and /etc/ros is not touched.
# Debian's data maps the ROS packages; the keys it has no rule for are listed and skipped (their
# Debian packages are in install_deps.sh). Exit status: rosdep's.
#   rosdep_check.sh [--xml FILE]
set -uo pipefail
here=$(dirname "${BASH_SOURCE[0]}")
source "$here/env.sh"

xml=
[ "${1:-}" = --xml ] && xml=$2
data=/usr/share/python3-rosdep2/debian.yaml
[ -f "$data" ] || { echo "rosdep_check: $data is missing (apt-get install python3-rosdep2)" >&2; exit 1; }
work=$(mktemp -d -t bamddpg_rosdep.XXXXXX)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/sources"
echo "yaml file://$data debian" > "$work/sources/10-debian.list"
printf '%%YAML 1.1\n---\ndistributions: {}\ntype: index\nversion: 4\n' > "$work/index-v4.yaml"
export ROSDEP_SOURCE_PATH=$work/sources ROS_HOME=$work/home ROSDISTRO_INDEX_URL=file://$work/index-v4.yaml
rosdep update -q > "$work/update.log" 2>&1 || { cat "$work/update.log" >&2; exit 1; }
keys=$(rosdep keys --from-paths "$repo_root" --ignore-src 2> /dev/null | sort)
covered=() uncovered=()
for key in $keys; do
  if rosdep resolve "$key" --os=debian:bookworm > /dev/null 2>&1; then covered+=("$key"); else uncovered+=("$key"); fi
done
echo "rosdep_check: Debian's rosdep data covers ${#covered[@]} of $(echo "$keys" | wc -w) keys; not covered: ${uncovered[*]:-none}"
rosdep check --from-paths "$repo_root" --ignore-src --os=debian:bookworm --skip-keys "${uncovered[*]:-}" > "$work/check.log" 2>&1
status=$?
cat "$work/check.log"
if [ -n "$xml" ]; then
  junit_one_case "$xml" rosdep_check debian_rosdep_data "$([ "$status" = 0 ] && echo passed || echo failed)" \
    "$(cat "$work/check.log")"
fi
exit $status
