#!/usr/bin/env bash
# Installs, builds and runs every test (gtest and rostest); ends with "N passed, N failed".
# The exit code is catkin_test_results' verdict (catkin_make run_tests itself exits 0 on failures).
set -uo pipefail
here=$(dirname "${BASH_SOURCE[0]}")
source "$here/env.sh"

bash "$here/install_deps.sh" || { echo "0 passed, 1 failed"; exit 1; }
bash "$here/build.sh" tests || { echo "build failed"; echo "0 passed, 1 failed"; exit 1; }

results="$workspace/build/test_results"
rm -rf "$results"
# -j1: the tests that train and time things get both cores to themselves.
catkin_make "${catkin_args[@]}" run_tests -j1 \
  || echo "test: run_tests returned an error (the results decide)"

# The fuzzers (clang-14, ASan, UBSan) replay their seed corpus: a parser or loader regression on
# any of those inputs fails the run, counted with the other tests.
if bash "$here/fuzz.sh" build > "$workspace/fuzz_build.log" 2>&1; then
  bash "$here/fuzz.sh" replay "$results/bamddpg/fuzz_replay.xml"
else
  tail -20 "$workspace/fuzz_build.log"
  junit_one_case "$results/bamddpg/fuzz_replay.xml" fuzz_replay build failed "the fuzzers did not build"
fi

# The core's threaded tests under ThreadSanitizer (clang-14): a data race fails the run.
if ! bash "$here/tsan.sh" "$results/bamddpg/tsan.xml" > "$workspace/tsan.log" 2>&1; then
  tail -40 "$workspace/tsan.log"
  [ -e "$results/bamddpg/tsan.xml" ] || junit_one_case "$results/bamddpg/tsan.xml" tsan build failed "see tsan.log"
fi
grep '^tsan:' "$workspace/tsan.log" || true

# The C++ tree against .clang-format (clang-format-14).
failure=$(bash "$here/check_format.sh" 2>&1) && failure=
echo "${failure:-check_format: the tree matches .clang-format}" | head -5
junit_one_case "$results/bamddpg/style.xml" style clang_format "$([ -n "$failure" ] && echo failed || echo passed)" "$failure"
# No function over 60 lines in src/ and include/ (scripts/function_lengths.py).
failure=$(/usr/bin/python3 "$here/function_lengths.py" 2>&1) && failure=
echo "${failure:-function_lengths: none over 60 lines}" | head -5
junit_one_case "$results/bamddpg/function_lengths.xml" style function_lengths "$([ -n "$failure" ] && echo failed || echo passed)" "$failure"

# package.xml against Debian's own rosdep data (offline).
bash "$here/rosdep_check.sh" --xml "$results/bamddpg/rosdep_check.xml"

# The install space, as a user gets it: drive_torcs.launch from install/ alone, a few hundred steps.
bash "$here/install_check.sh" --xml "$results/bamddpg/install_space.xml"

# A public-style Python SCR client drives our robot module in the real TORCS (interoperability).
if [ -f "$workspace/devel/lib/bamddpg/torcs_driver/bamddpg_scr.so" ]; then
  /usr/bin/python3 "$repo_root/test/interop/scr_python_client.py" --race-script "$here/torcs_race.sh" \
    --driver-dir "$workspace/devel/lib/bamddpg/torcs_driver" --xml "$results/bamddpg/scr_python_client.xml"
fi

# torcs_worker.launch as on three other machines: separate roslaunch processes, a worker stopped.
if [ -f "$workspace/devel/lib/bamddpg/torcs_driver/bamddpg_scr.so" ]; then
  failure=
  bash "$here/remote_workers_check.sh" --out "$workspace/remote_workers" > "$workspace/remote_workers.log" 2>&1 \
    || failure=$(grep -m1 FAILED "$workspace/remote_workers.log" || echo "remote_workers_check.sh failed")
  grep "remote_workers_check:" "$workspace/remote_workers.log"
  junit_one_case "$results/bamddpg/remote_workers.xml" remote_workers three_workers_then_one_stopped \
    "$([ -n "$failure" ] && echo failed || echo passed)" "$failure"
  # The same with each host in a network namespace of its own, a slow link and a cut one (root:
  # CI is; elsewhere skipped, saying so).
  if [ "$(id -u)" = 0 ]; then
    failure=
    bash "$here/remote_workers_check.sh" --netns --out "$workspace/netns_workers" \
      > "$workspace/netns_workers.log" 2>&1 \
      || failure=$(grep -m1 FAILED "$workspace/netns_workers.log" || echo "remote_workers_check.sh --netns failed")
    grep "netns_workers_check:" "$workspace/netns_workers.log"
    junit_one_case "$results/bamddpg/netns_workers.xml" netns_workers faults_across_namespaces \
      "$([ -n "$failure" ] && echo failed || echo passed)" "$failure"
  else
    junit_one_case "$results/bamddpg/netns_workers.xml" netns_workers faults_across_namespaces skipped \
      "network namespaces need root"
  fi
fi

# Tests CMake could not build (the TORCS ones without TORCS's robot headers): skipped by name, or
# failed when BAMDDPG_REQUIRE_TORCS=1 (CI, where TORCS is installed).
not_built="$workspace/build/bamddpg/tests_not_built.txt"
if [ -s "$not_built" ]; then
  kind=skipped; [ "${BAMDDPG_REQUIRE_TORCS:-0}" = 1 ] && kind=failure
  count=$(grep -c . "$not_built")
  cases=$(sed -e "s|.*|<testcase name=\"&\" classname=\"not_built\"><$kind message=\"not built: no TORCS robot headers (or BAMDDPG_SKIP_TORCS=1)\"/></testcase>|" "$not_built" | tr -d '\n')
  failures=0; skips=$count; [ "$kind" = failure ] && failures=$count && skips=0
  mkdir -p "$results/bamddpg"
  printf '<?xml version="1.0"?>\n<testsuite name="not_built" tests="%d" failures="%d" errors="0" skipped="%d">%s</testsuite>\n' \
    "$count" "$failures" "$skips" "$cases" > "$results/bamddpg/not_built.xml"
  echo "test: not built ($kind): $(tr '\n' ' ' < "$not_built")"
fi

summary=$(catkin_test_results --verbose "$results")
verdict=$?
echo "$summary" | grep -vE '^(Summary|$)' | grep -E 'Failure|failure|error|Error|Missing' | head -50
line=$(echo "$summary" | grep -E '^Summary:' | tail -1)
echo "$line"
tests=$(echo "$line" | sed -nE 's/^Summary: ([0-9]+) tests.*/\1/p')
errors=$(echo "$line" | sed -nE 's/.* ([0-9]+) errors.*/\1/p')
failures=$(echo "$line" | sed -nE 's/.* ([0-9]+) failures.*/\1/p')
skipped=$(echo "$line" | sed -nE 's/.* ([0-9]+) skipped.*/\1/p')
tests=${tests:-0}; errors=${errors:-0}; failures=${failures:-0}; skipped=${skipped:-0}
failed=$((errors + failures))
passed=$((tests - failed - skipped))
if [ "$tests" -eq 0 ]; then failed=$((failed + 1)); verdict=1; echo "test: no test result was found"; fi
echo "$passed passed, $failed failed, $skipped skipped"
exit $verdict
