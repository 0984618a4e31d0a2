#!/usr/bin/env bash
# The core's threaded parts under ThreadSanitizer (Debian's clang-14): the core built with
# -fsanitize=thread into $workspace/tsan, then the gtests that run threads (the lock-step threads,
# the parallel loop, the update scheduler, the ensemble, training with several environments side by
# side, the training run), each run once. Any report of a data race fails its test.
#
#   scripts/tsan.sh [XML]     XML: a JUnit report of the tests (one case each)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$here/env.sh"

tests=(test_lockstep_threads test_parallel_for test_update_scheduler test_ensemble test_train test_train_order)
out="$workspace/tsan"
cxx=clang++-14
flags=(-std=c++17 -O1 -g -fno-omit-frame-pointer -fsanitize=thread -I"$repo_root/include" -I/usr/include/eigen3)
command -v "$cxx" > /dev/null || { echo "tsan: $cxx is missing (scripts/install_deps.sh installs it)"; exit 1; }
build_core_library "$out" "$cxx" "${flags[@]}"

xml=${1:-}
cases="" failures=0
for t in "${tests[@]}"; do
  "$cxx" "${flags[@]}" "$repo_root/test/core/$t.cpp" "$out/libcore.a" -lgtest -lgtest_main -lurdfdom_model -lz \
    -lpthread -o "$out/$t"
  log="$out/$t.log"
  # halt_on_error: the first race ends the test, with its report in the log.
  if TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" "$out/$t" > "$log" 2>&1; then
    echo "tsan: $t: $(grep -c '^\[       OK \]' "$log") tests, no data race"
    cases+="<testcase name=\"$t\" classname=\"tsan\"/>"
  else
    failures=$((failures + 1))
    echo "tsan: $t: FAILED:"; grep -A30 "WARNING: ThreadSanitizer" "$log" | head -60 || tail -30 "$log"
    cases+="<testcase name=\"$t\" classname=\"tsan\"><failure message=\"see $log\"/></testcase>"
  fi
done
if [ -n "$xml" ]; then
  mkdir -p "$(dirname "$xml")"
  printf '<?xml version="1.0"?>\n<testsuite name="tsan" tests="%d" failures="%d" errors="0">%s</testsuite>\n' \
    "${#tests[@]}" "$failures" "$cases" > "$xml"
fi
[ "$failures" -eq 0 ]
