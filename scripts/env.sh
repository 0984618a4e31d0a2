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

# A JUnit file of one test case, for the checks that are scripts (catkin_test_results counts it):
#   junit_one_case FILE SUITE CASE passed|failed|skipped [MESSAGE]
junit_one_case() {
  local file=$1 suite=$2 name=$3 verdict=$4 message body="" failures=0 skipped=0
  message=$(printf '%s' "${5:-}" | tr -d '<>&"\n' | cut -c1-300)
  case "$verdict" in
    failed) body="<failure message=\"$message\"/>"; failures=1 ;;
    skipped) body="<skipped message=\"$message\"/>"; skipped=1 ;;
  esac
  mkdir -p "$(dirname "$file")"
  printf '<?xml version="1.0"?>\n<testsuite name="%s" tests="1" failures="%d" errors="0" skipped="%d"><testcase name="%s" classname="%s">%s</testcase></testsuite>\n' \
    "$suite" "$failures" "$skipped" "$name" "$suite" "$body" > "$file"
}

# The core's sources (src/core) compiled into OUT/libcore.a by CXX with the flags after it, two at a
# time; an object is compiled again when its source or any header is newer (the fuzzers' and the
# ThreadSanitizer tests' instrumented builds).
#   build_core_library OUT CXX FLAG...
build_core_library() {
  local out=$1 cxx=$2
  shift 2
  mkdir -p "$out/obj"
  local objects=() pids=() src obj
  for src in $(find "$repo_root/src/core" -name "*.cpp" | sort); do
    obj="$out/obj/$(basename "$src" .cpp).o"
    objects+=("$obj")
    if [ ! -e "$obj" ] || [ "$src" -nt "$obj" ] \
      || [ -n "$(find "$repo_root/include" "$repo_root/src/core" -name '*.h' -newer "$obj" -print -quit)" ]; then
      "$cxx" "$@" -c "$src" -o "$obj" &
      pids+=($!)
      if [ ${#pids[@]} -ge 2 ]; then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
    fi
  done
  for pid in "${pids[@]}"; do wait "$pid"; done
  rm -f "$out/libcore.a"
  ar rcs "$out/libcore.a" "${objects[@]}"
}
