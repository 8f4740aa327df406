#!/usr/bin/env python3
"""Simulate a calibration cell, calibrate its TCP from the arrays, print the tool data.

The complete example of docs/python.md; ctest runs it (label python). Run it by hand with
    PYTHONPATH=build/python /usr/bin/python3 examples/python_calibrate.py
"""
import numpy as np

import tcpcal

# The paper's cell: an IRB 2400 moves the tool through 6 translations and 6 tilts in front of the
# paper-2015 stereo rig; the images are rendered with noise, the poses are what the controller
# reports (base_from_flange, mm).
cell = tcpcal.simulate(seed=42)
print(f"simulated {len(cell)} poses, rig {cell.rig.name}")

# Calibrate from the arrays: (N, 4, 4) poses and one (left, right) pair of uint8 images per pose.
result = tcpcal.calibrate(cell.rig, cell.poses, images=cell.images, kinds=cell.kinds)
print(result.brief_report())



def numbers(v, decimals=4):
    return "[" + ", ".join(f"{x:.{decimals}f}" for x in v) + "]"


# How far from the truth, in units of the calibration's own sigma.
error_mm = result.tcp_mm - cell.truth["tcp_mm"]
print("tcp_mm (flange frame):", numbers(result.tcp_mm))
print("tcp_sigma_mm:         ", numbers(result.tcp_sigma_mm))
print("error / sigma:        ", numbers(error_mm / result.tcp_sigma_mm, 2))
assert np.all(np.abs(error_mm) < 3 * result.tcp_sigma_mm), "the truth is not within 3 sigma"
for pose_id, reason in result.rejected_poses + result.skipped_poses:
    print(f"pose {pose_id}: {reason}")
for warning in result.warnings:
    print("warning:", warning)

# The tool data every controller reads (six decimals; ABB's load is a placeholder here).
for vendor in ["abb", "kuka", "fanuc", "yaskawa", "ur"]:
    print(f"{vendor:8s}", tcpcal.tool_data(result.tcp_mm, vendor=vendor))
