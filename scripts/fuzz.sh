#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ (clang-14, ASan + UBSan, a separate build in build-fuzz)
# and runs each for SECONDS (default 20) from its seed corpus fuzz/corpus/<target>. Fails on any
# crash, CHECK, uncaught exception other than InputError, sanitizer report, input that runs
# longer than 5 s (-timeout=5) or memory beyond 2 GiB. A failing input is kept as
# build-fuzz/artifacts/<target>/crash-*; rerun it with `build-fuzz/fuzz/<target> FILE`.
# docs/fuzzing.md has more (one target longer, the corpus).
#   scripts/fuzz.sh [SECONDS] [TARGET...]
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
  for dir in fuzz/corpus/*/; do targets+=("$(basename "$dir")"); done
fi

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:halt_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
printf '%-24s %10s %10s %8s\n' target runs exec/s result
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t"          # grows; the committed seeds stay as they are
  artifacts="$build/artifacts/$t/"
  mkdir -p "$corpus" "$artifacts"
  log="$build/artifacts/$t.log"
  result=ok
  if ! "$build/fuzz/$t" -max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$artifacts" "$corpus" "fuzz/corpus/$t" \
      >"$log" 2>&1; then
    result=FAILED
    status=1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  printf '%-24s %10s %10s %8s\n' "$t" "${runs:-?}" "${rate:-?}" "$result"
  if [ "$result" = FAILED ]; then
    echo "---- $t: the end of $log"
    tail -40 "$log"
    echo "----"
  fi
done
exit $status
