"""Fixtures of the Python tests: the built CLI (TCPCAL_CLI, set by ctest) and one simulated
dataset folder written by the CLI, so that the module and the CLI read the same input."""
import json
import os
import pathlib
import shutil
import subprocess

import pytest

import tcpcal


def cli_path():
    path = os.environ.get("TCPCAL_CLI")
    if not path:
        pytest.fail("TCPCAL_CLI is not set: run the tests through ctest (ctest -L python)")
    return path


def run_cli(*args, check=True):
    """Runs the CLI; returns (exit code, stdout, stderr)."""
    proc = subprocess.run([cli_path(), *map(str, args)], capture_output=True, text=True)
    if check and proc.returncode != 0:
        raise AssertionError(f"tcpcal {' '.join(map(str, args))}: exit {proc.returncode}\n"
                             f"{proc.stderr}")
    return proc.returncode, proc.stdout, proc.stderr


def cli_error(*args):
    """The message the CLI prints for bad input (after 'tcpcal: error: ')."""
    code, _, err = run_cli(*args, check=False)
    assert code == 2, err
    prefix = "tcpcal: error: "
    line = [l for l in err.splitlines() if l.startswith("tcpcal: ")][-1]
    return line[len(prefix):] if line.startswith(prefix) else line[len("tcpcal: "):]


@pytest.fixture(scope="session")
def work_dir(tmp_path_factory):
    base = os.environ.get("TCPCAL_TEST_TMP")
    if base:
        path = pathlib.Path(base)
        shutil.rmtree(path, ignore_errors=True)
        path.mkdir(parents=True)
        return path
    return tmp_path_factory.mktemp("tcpcal")


@pytest.fixture(scope="session")
def dataset_dir(work_dir):
    """The CLI's default simulated cell: 6 translations, 6 tilts, seed 7."""
    out = work_dir / "sim7"
    run_cli("simulate", "--out", out, "--seed", 7)
    return out


@pytest.fixture(scope="session")
def cli_dataset_result(dataset_dir):
    _, out, _ = run_cli("calibrate", dataset_dir, "--json")
    return json.loads(out)


@pytest.fixture(scope="session")
def dataset_images(dataset_dir):
    """The folder's poses (ids in poses.csv order) and their images as arrays."""
    ids = [line.split(",")[0] for line in (dataset_dir / "poses.csv").read_text().splitlines()[1:]
           if line and not line.startswith("#")]
    images = [(tcpcal.read_image(dataset_dir / "left" / f"{i}.png"),
               tcpcal.read_image(dataset_dir / "right" / f"{i}.png")) for i in ids]
    return ids, images
