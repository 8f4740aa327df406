#!/usr/bin/env bash
# What `make bench` runs: the quick versions of every benchmark (BENCHMARKS.md says what each
# table means and which command produced it).
set -euo pipefail
build=${1:-build}
for b in "$build"/bench/*_bench; do
  echo "== $b"
  "$b" --benchmark_min_time=0.5
done
