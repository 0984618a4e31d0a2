#!/usr/bin/env bash
# libFuzzer harnesses (test/fuzz/) for the SCR parsers of both ends, the init parser and the
# checkpoint loader, built with Debian's clang-14 under AddressSanitizer and UndefinedBehaviorSanitizer.
#
#   scripts/fuzz.sh build                  build the fuzzers into $workspace/fuzz
#   scripts/fuzz.sh replay [XML]           run each over its corpus once (CI); XML: a JUnit report
#   scripts/fuzz.sh run [RUNS] [TARGET..]  fuzz each RUNS executions (10000000), growing a corpus
#                                          in $workspace/fuzz/corpus_TARGET; prints execs/s, coverage
#                                          and crashes
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$here/env.sh"

targets_all=(scr_command scr_server_message scr_init checkpoint)
out="$workspace/fuzz"
corpus="$repo_root/test/fuzz/corpus"
cxx=clang++-14
flags=(-std=c++17 -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined
       -I"$repo_root/include" -I/usr/include/eigen3 -DEIGEN_DONT_PARALLELIZE)

build() {
  command -v "$cxx" > /dev/null || { echo "fuzz: $cxx is missing (scripts/install_deps.sh installs it)"; exit 1; }
  # The core's sources once, instrumented for coverage; each harness links what it uses.
  build_core_library "$out" "$cxx" "${flags[@]}" -fsanitize=fuzzer-no-link
  local t
  for t in "${targets_all[@]}"; do
    "$cxx" "${flags[@]}" -fsanitize=fuzzer "$repo_root/test/fuzz/fuzz_$t.cpp" "$out/libcore.a" \
      -lurdfdom_model -lz -lpthread -o "$out/fuzz_$t"
  done
  echo "fuzz: built ${targets_all[*]} in $out"
}

# ASan's leak check stays on; a harness may use up to 1 GB before libFuzzer calls it a bug.
common=(-rss_limit_mb=1024 -max_len=32768)

replay() {
  local xml=${1:-} failures=0 cases="" t log
  for t in "${targets_all[@]}"; do
    log="$out/replay_$t.log"
    if "$out/fuzz_$t" "${common[@]}" -runs=0 "$corpus/$t" > "$log" 2>&1; then
      echo "fuzz: $t: $(ls "$corpus/$t" | wc -l) corpus files replayed, no finding"
      cases+="<testcase name=\"$t\" classname=\"fuzz_replay\"/>"
    else
      failures=$((failures + 1))
      echo "fuzz: $t: FAILED replaying its corpus:"; tail -30 "$log"
      cases+="<testcase name=\"$t\" classname=\"fuzz_replay\"><failure message=\"see $log\"/></testcase>"
    fi
  done
  if [ -n "$xml" ]; then
    mkdir -p "$(dirname "$xml")"
    printf '<?xml version="1.0"?>\n<testsuite name="fuzz_replay" tests="%d" failures="%d" errors="0">%s</testsuite>\n' \
      "${#targets_all[@]}" "$failures" "$cases" > "$xml"
  fi
  [ "$failures" -eq 0 ]
}

run() {
  local runs=${1:-10000000}
  shift || true
  local targets=("$@") t log
  [ ${#targets[@]} -gt 0 ] || targets=("${targets_all[@]}")
  for t in "${targets[@]}"; do
    mkdir -p "$out/corpus_$t" "$out/crashes_$t"
    log="$out/run_$t.log"
    local start=$SECONDS status=0
    "$out/fuzz_$t" "${common[@]}" -runs="$runs" -print_final_stats=1 -artifact_prefix="$out/crashes_$t/" \
      "$out/corpus_$t" "$corpus/$t" > "$log" 2>&1 || status=$?
    local seconds=$((SECONDS - start))
    local execs cov
    execs=$(sed -nE 's/^stat::number_of_executed_units: *([0-9]+)/\1/p' "$log" | tail -1)
    cov=$(grep -oE 'cov: [0-9]+ ft: [0-9]+' "$log" | tail -1)
    echo "fuzz: $t: ${execs:-?} executions in ${seconds} s ($(( ${execs:-0} / (seconds > 0 ? seconds : 1) )) execs/s), $cov, corpus $(ls "$out/corpus_$t" | wc -l) files, crashes $(ls "$out/crashes_$t" | wc -l), exit $status"
  done
}

case "${1:-}" in
  build) build ;;
  replay) shift; replay "$@" ;;
  run) shift; run "$@" ;;
  *) sed -n 2,10p "${BASH_SOURCE[0]}"; exit 2 ;;
esac
