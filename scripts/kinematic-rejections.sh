#!/usr/bin/env bash
# How often a calibration on a robot with kinematic errors (0.3 mm / 0.03 deg) loses a pose to
# the outlier tests, and how often a 20 mm error planted in pose t05's x is still rejected
# (BENCHMARKS.md, "Gross outliers"). Usage: scripts/kinematic-rejections.sh [BUILD] [SEEDS]
set -euo pipefail
build=${1:-build}
seeds=${2:-20}
tcpcal="$build/tcpcal"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
lost=0
planted=0
rejected() { "$tcpcal" calibrate "$1" --json 2>/dev/null | python3 -c \
  "import json,sys; print(' '.join(json.load(sys.stdin).get('rejected_poses', [])))"; }
for s in $(seq 1 "$seeds"); do
  d="$work/$s"
  "$tcpcal" simulate --seed "$s" --kinematic-errors --kinematic-error-mm 0.3 \
    --kinematic-error-deg 0.03 --out "$d" >/dev/null
  r=$(rejected "$d")
  [ -n "$r" ] && lost=$((lost + 1)) && echo "seed $s: rejected $r"
  awk -F, 'BEGIN{OFS=","} $1=="t05"{$2=$2+20.0} {print}' "$d/poses.csv" >"$d/poses.tmp"
  mv "$d/poses.tmp" "$d/poses.csv"
  case " $(rejected "$d") " in *" t05 "*) planted=$((planted + 1)) ;; esac
done
echo "seeds $seeds: runs with a pose rejected $lost; planted 20 mm error rejected in $planted"
