#!/usr/bin/env bash
# A picture of what a user sees: drive_torcs.launch rviz:=true in a real rviz window on a virtual
# X display (Debian's xvfb), captured after a few seconds of driving into a PNG.
#   rviz_screenshot.sh [--out docs/rviz_torcs.png] [--seconds 40] [--track road/aalborg]
#                      [--checkpoint FILE] [--settings FILE] [--port 3061]
# --settings: the YAML the policy was trained with (config/racing.yaml: its gearbox).
# Needs the packages rviz, xvfb, x11-apps (xwd) and netpbm (xwdtopnm, pnmtopng); builds nothing.
set -euo pipefail
here=$(dirname "${BASH_SOURCE[0]}")
source "$here/env.sh"

out=$repo_root/docs/rviz_torcs.png seconds=40 track=road/aalborg checkpoint= settings= port=3061
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --track) track=$2; shift 2 ;;
    --checkpoint) checkpoint=$2; shift 2 ;;
    --settings) settings=$(realpath "$2"); shift 2 ;;
    --port) port=$2; shift 2 ;;
    *) echo "rviz_screenshot: unknown option $1 (see the header of this script)" >&2; exit 2 ;;
  esac
done
for tool in rviz Xvfb xwd xwdtopnm pnmtopng; do
  command -v "$tool" > /dev/null || { echo "rviz_screenshot: $tool is missing (apt-get install rviz xvfb x11-apps netpbm)" >&2; exit 1; }
done
[ -f "$workspace/devel/setup.bash" ] || { echo "rviz_screenshot: build first (bash scripts/build.sh)" >&2; exit 1; }
set +u
source "$workspace/devel/setup.bash"
set -u

# A free display number; the lock file is how X servers claim one.
display=99
while [ -e "/tmp/.X$display-lock" ]; do display=$((display + 1)); done
work=$(mktemp -d -t bamddpg_rviz.XXXXXX)
pids=()
cleanup() {
  set +e
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill -INT "${pids[i]}" 2> /dev/null; done
  sleep 3
  for pid in "${pids[@]}"; do kill -KILL "$pid" 2> /dev/null; done
  wait 2> /dev/null
  rm -rf "$work"
}
trap cleanup EXIT
Xvfb ":$display" -screen 0 1280x800x24 -nolisten tcp > "$work/xvfb.log" 2>&1 &
pids+=($!)
export DISPLAY=:$display
sleep 2
launch_args=(track:="$track" port:="$port" rviz:=true laps:=3 diagnostics:=false)
[ -n "$checkpoint" ] && launch_args+=(checkpoint:="$checkpoint")
[ -n "$settings" ] && launch_args+=(settings:="$settings")
roslaunch bamddpg drive_torcs.launch "${launch_args[@]}" > "$work/launch.log" 2>&1 &
pids+=($!)
sleep "$seconds"
kill -0 "${pids[1]}" 2> /dev/null || { tail -n 30 "$work/launch.log" >&2; exit 1; }
mkdir -p "$(dirname "$out")"
xwd -root -display ":$display" -silent | xwdtopnm 2> /dev/null | pnmtopng > "$out"
echo "rviz_screenshot: $out ($(stat -c %s "$out") bytes)"
