#!/usr/bin/env bash
# What `make demo` runs: the main job on the built-in default (the paper-2015 rig).
set -euo pipefail
tcpcal=${1:-build/tcpcal}
"$tcpcal" --version
