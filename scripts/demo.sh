#!/usr/bin/env bash
# What `make demo` runs. Until the end-to-end TCP calibration demo exists, it shows the built-in
# stereo rig of the paper (Liu et al. 2015) and triangulates one known point with it.
set -euo pipefail
tcpcal=${1:-build/tcpcal}

"$tcpcal" --version
echo
echo "== tcpcal rig show --preset paper-2015"
"$tcpcal" rig show --preset paper-2015
echo

# The exact projections of the point (5, -3, 165) mm in the sensor (left camera) frame, about
# where the optical axes of the paper's rig pass closest. Obtained once with
# tcpcal::Camera::Project on the paper-2015 preset (left: rig.left.Project(p), right:
# rig.right.Project(rig.right_from_left * p)) and printed with 9 decimals, which is 4e-11 mm at
# this distance; triangulating them must return the point to 1e-6 mm.
left=722.299060941,486.858223576
right=689.274383593,529.242850248
echo "== tcpcal triangulate --preset paper-2015 --left $left --right $right"
echo "   (exact projections of the point [5, -3, 165] mm)"
"$tcpcal" triangulate --preset paper-2015 --left "$left" --right "$right"
