#!/usr/bin/env bash
# What `make demo` runs: the paper's cell end to end on the built-in default (paper-2015 rig,
# ABB IRB 2400, the paper's 6 + 6 pose design): simulate -> detect and correct the targets in
# the images -> solve with every method -> compare with the ground truth -> HTML report.
set -euo pipefail
tcpcal=${1:-build/tcpcal}

"$tcpcal" --version
echo
echo "== tcpcal rig show --preset paper-2015"
"$tcpcal" rig show --preset paper-2015
echo
echo "== tcpcal demo --out /tmp/demo1"
# The folder the README shows; a second run into it replaces the dataset and the report.
"$tcpcal" demo --out /tmp/demo1
