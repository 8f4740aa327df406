#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ (clang-14, ASan + UBSan, a separate build in build-fuzz)
# and runs each for SECONDS (default 20) from its seed corpus fuzz/corpus/<target>. Fails on any
# crash, CHECK, uncaught exception other than InputError, sanitizer report, input that runs
# longer than 5 s (-timeout=5) or memory beyond 2 GiB, on a target without a seed corpus or one
# that ran no input, and when no target ran at all. A failing input is kept as
# build-fuzz/artifacts/<target>/crash-*; rerun it with `build-fuzz/fuzz/<target> FILE`.
# docs/fuzzing.md has more (one target longer, the corpus).
#   scripts/fuzz.sh [SECONDS] [TARGET...]
# Environment: FUZZ_BUILD_DIR (build-fuzz), JOBS (nproc), CMAKE_CXX_COMPILER_LAUNCHER (ccache).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-20}"
shift || true
build="${FUZZ_BUILD_DIR:-build-fuzz}"
jobs="${JOBS:-$(nproc)}"

launcher=()
if [ -n "${CMAKE_CXX_COMPILER_LAUNCHER:-}" ]; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER="$CMAKE_CXX_COMPILER_LAUNCHER")
fi
# -O1 -g1 as the sanitizer stage of CI: line tables for the stack traces, half the build time of
# -g. NDEBUG stays unset: every CHECK and Eigen assertion is live.
cmake -S . -B "$build" -DTCPCAL_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1" "${launcher[@]}" >/dev/null
cmake --build "$build" -j "$jobs" --target fuzzers

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for source in fuzz/fuzz_*.cc; do targets+=("$(basename "$source" .cc)"); done
fi
if [ ${#targets[@]} -eq 0 ]; then
  echo "fuzz: no fuzz target found in fuzz/" >&2
  exit 1
fi

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:halt_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
ran=0
printf '%-24s %10s %10s %8s %8s\n' target runs exec/s corpus result
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t"  # grows; the committed seeds stay as they are
  artifacts="$build/artifacts/$t/"
  mkdir -p "$corpus" "$artifacts"
  log="$build/artifacts/$t.log"
  result=ok
  if [ ! -x "$build/fuzz/$t" ] || [ ! -d "fuzz/corpus/$t" ]; then
    echo "fuzz: $t: no binary $build/fuzz/$t or no seed corpus fuzz/corpus/$t" >"$log"
    result=FAILED
  elif ! "$build/fuzz/$t" -max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$artifacts" "$corpus" "fuzz/corpus/$t" \
      >"$log" 2>&1; then
    result=FAILED
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  # The corpus libFuzzer ended with (seeds and what it added): "corp: 78/2345b" of its last line.
  size=$(grep -o 'corp: [0-9]*' "$log" | tail -1 | sed 's/corp: //')
  if [ "$result" = ok ] && [ "${runs:-0}" -gt 0 ]; then
    ran=$((ran + 1))
  else
    result=FAILED
    status=1
  fi
  printf '%-24s %10s %10s %8s %8s\n' "$t" "${runs:-?}" "${rate:-?}" "${size:-?}" "$result"
  if [ "$result" = FAILED ]; then
    echo "---- $t: the end of $log"
    tail -40 "$log"
    echo "----"
  fi
done
echo "fuzz: $ran of ${#targets[@]} targets ran ${seconds} s each without a finding"
if [ "$ran" -eq 0 ]; then status=1; fi
exit $status
