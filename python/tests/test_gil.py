"""The long calls release the GIL: a Python thread keeps running while they work."""
import threading
import time

import tcpcal


def python_progress_during(call):
    """Runs call() in a thread while this thread counts; returns the counts seen in the middle
    80 % of the call. Holding the GIL through the C++ work would leave that window empty, so no
    timing ratio is needed and a loaded machine only slows the count."""
    stamps = []
    window = {}

    def work():
        window["start"] = time.perf_counter()
        call()
        window["end"] = time.perf_counter()

    worker = threading.Thread(target=work)
    worker.start()
    while worker.is_alive():
        stamps.append(time.perf_counter())
        for _ in range(200):
            pass
    worker.join()
    length = window["end"] - window["start"]
    lo, hi = window["start"] + 0.1 * length, window["end"] - 0.1 * length
    return sum(lo <= s <= hi for s in stamps), length


def test_calibrate_dataset_releases_the_gil(dataset_dir):
    count, seconds = python_progress_during(lambda: tcpcal.calibrate_dataset(dataset_dir,
                                                                             threads=1))
    assert seconds > 0.05
    assert count > 20, f"the Python thread ran {count} times during a {seconds:.2f} s call"


def test_simulate_releases_the_gil():
    count, seconds = python_progress_during(lambda: tcpcal.simulate(seed=3))
    assert count > 20, f"the Python thread ran {count} times during a {seconds:.2f} s call"


def test_two_calibrations_run_at_once(dataset_dir):
    results = []
    threads = [threading.Thread(target=lambda: results.append(
        tcpcal.calibrate_dataset(dataset_dir, threads=1))) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(results) == 2
    assert (results[0].tcp_mm == results[1].tcp_mm).all()
