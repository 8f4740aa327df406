#!/usr/bin/env bash
# What `make bench` runs: the quick versions of every benchmark, a few minutes on 2 cores
# (BENCHMARKS.md says what each table means and which full command produced it). The quick
# accuracy tables use 4 trials per setting: they show the pipeline runs end to end, not figures
# to quote.
set -euo pipefail
build=${1:-build}
echo "== $build/bench/accuracy --quick --threads 2"
"$build"/bench/accuracy --quick --threads 2
echo "== $build/bench/centre_accuracy --quick"
"$build"/bench/centre_accuracy --quick
echo "== $build/bench/tool_frame --quick"
"$build"/bench/tool_frame --quick
echo "== $build/bench/cluttered_scenes --seeds 4 --occlusion-fraction 0"
"$build"/bench/cluttered_scenes --seeds 4 --occlusion-fraction 0
echo "== PYTHONPATH=$build/python /usr/bin/python3 bench/python_overhead.py --build $build --rounds 5 --reps 50"
PYTHONPATH="$build/python" /usr/bin/python3 "$(dirname "$0")/../bench/python_overhead.py" \
  --build "$build" --rounds 5 --reps 50
for b in "$build"/bench/*_bench; do
  echo "== $b"
  "$b" --benchmark_min_time=0.3
done
