#!/usr/bin/env python3
"""The Python call's overhead against the C++ call, for calibrate on 12 poses (BENCHMARKS.md,
"Python overhead").

Both sides solve the same samples (a simulated dataset's poses.csv and observations.csv, read as
ABB numbers and pixels) with the same call, CalibrateSamples with ml and the CLI's default noise:
the C++ side is build/bench/calibrate_call, the Python side tcpcal.calibrate(rig, poses,
observations=...) with NumPy arrays, converting them and building its result object. Rounds
alternate the two, each the median of REPS calls, so that a busy machine loads both alike; the
figures are the medians over the rounds.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py --build build
"""
import argparse
import pathlib
import statistics
import subprocess
import tempfile
import time

import numpy as np

import tcpcal


def read_csv(path, columns):
    rows = [line.split(",") for line in path.read_text().splitlines()[1:] if line]
    numbers = np.array([[float(x) for x in r[1:1 + columns]] for r in rows])
    return [r[0] for r in rows], numbers, [r[1 + columns] if len(r) > 1 + columns else None
                                           for r in rows]


def python_median(rig, ids, kinds, poses, observations, reps):
    seconds = []
    for _ in range(reps):
        start = time.perf_counter()
        result = tcpcal.calibrate(rig, poses, observations=observations, ids=ids, kinds=kinds)
        seconds.append(time.perf_counter() - start)
    return statistics.median(seconds), result.tcp_mm


def cpp_median(program, folder, reps):
    out = subprocess.run([program, folder, str(reps)], capture_output=True, text=True,
                         check=True).stdout.split("\n")
    return float(out[0].split()[1]), np.array([float(x) for x in out[1].split()[1:]])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", default="build")
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--reps", type=int, default=200)
    args = parser.parse_args()
    program = str(pathlib.Path(args.build) / "bench" / "calibrate_call")
    with tempfile.TemporaryDirectory() as tmp:
        folder = pathlib.Path(tmp) / "sim"
        tcpcal.simulate(seed=1).write(folder)
        rig = tcpcal.StereoRig.load(folder / "rig.yaml")
        ids, poses, kinds = read_csv(folder / "poses.csv", 7)
        _, observations, _ = read_csv(folder / "observations.csv", 4)
        assert len(ids) == 12
        python_median(rig, ids, kinds, poses, observations, 20)  # warm-up
        cpp_rounds, py_rounds = [], []
        for _ in range(args.rounds):
            cpp_s, cpp_tcp = cpp_median(program, folder, args.reps)
            py_s, py_tcp = python_median(rig, ids, kinds, poses, observations, args.reps)
            cpp_rounds.append(cpp_s)
            py_rounds.append(py_s)
        same = np.abs(cpp_tcp - py_tcp).max()
    cpp, py = statistics.median(cpp_rounds), statistics.median(py_rounds)
    ratios = [p / c for p, c in zip(py_rounds, cpp_rounds)]
    print(f"rounds {args.rounds} x {args.reps} calls, 12 poses, ml; |tcp_py - tcp_cpp| = {same:.1e} mm")
    print("| call | median per call | |")
    print("|---|---|---|")
    print(f"| C++ `CalibrateSamples` | {cpp * 1e3:.3f} ms | |")
    print(f"| Python `tcpcal.calibrate` | {py * 1e3:.3f} ms | |")
    print(f"| overhead | {(py - cpp) * 1e6:.0f} µs | ratio {py / cpp:.3f} (per-round ratios: median "
          f"{statistics.median(ratios):.3f}, range {min(ratios):.3f}-{max(ratios):.3f}) |")


if __name__ == "__main__":
    main()
