"""A simulated cell calibrated from its arrays recovers the truth within 3 sigma, and the rig and
dataset files round-trip."""
import numpy as np
import pytest

import tcpcal


@pytest.fixture(scope="module")
def cell():
    return tcpcal.simulate(seed=11)


def test_simulate_gives_arrays(cell):
    n = len(cell)
    assert n == 12
    assert cell.poses.shape == (n, 4, 4) and cell.observations.shape == (n, 4)
    assert len(cell.images) == n
    left, right = cell.images[0]
    assert left.dtype == np.uint8 and left.shape == (1024, 1280) and right.shape == (1024, 1280)
    assert cell.kinds.count("translation") == 6
    assert cell.truth["base_from_flange"].shape == (n, 4, 4)


@pytest.mark.parametrize("method", ["ml", "linear", "paper"])
def test_calibrating_the_images_recovers_the_truth_within_three_sigma(cell, method):
    result = tcpcal.calibrate(cell.rig, cell.poses, images=cell.images, kinds=cell.kinds,
                              method=method)
    error = result.tcp_mm - cell.truth["tcp_mm"]
    assert np.all(np.abs(error) < 3 * result.tcp_sigma_mm), (error, result.tcp_sigma_mm)
    assert result.tcp_sigma_mm.max() < 0.1
    assert result.tcp_covariance_mm2.shape == (3, 3)
    np.testing.assert_allclose(np.sqrt(np.diag(result.tcp_covariance_mm2)), result.tcp_sigma_mm)
    s = result.sensor_from_base
    assert s.shape == (4, 4)
    assert np.abs(s[:3, 3] - cell.truth["sensor_from_base"][:3, 3]).max() < 5.0
    assert len(result.residuals) == 12


def test_exact_projections_give_the_true_tcp(cell):
    result = tcpcal.calibrate(cell.rig, cell.poses, observations=cell.observations)
    error = result.tcp_mm - cell.truth["tcp_mm"]
    assert np.all(np.abs(error) < 3 * result.tcp_sigma_mm + 1e-6)


def test_tool_data_from_the_result_parses_as_the_tcp(cell):
    result = tcpcal.calibrate(cell.rig, cell.poses, observations=cell.observations)
    abb = tcpcal.tool_data(result.tcp_mm, vendor="abb")
    assert abb.startswith("PERS tooldata tcpcal_tool")
    assert f"{result.tcp_mm[2]:.6f}" in abb
    everything = tcpcal.tool_data(result.tcp_mm, rotation=np.eye(3), vendor=None)
    assert set(everything) == {"abb", "kuka", "fanuc", "yaskawa", "ur"}


def test_three_targets_give_a_tool_frame():
    cell = tcpcal.simulate(seed=4, tool="three-disks")
    result = tcpcal.calibrate(cell.rig, cell.poses, images=cell.images, tool="three-disks")
    frame = result.tool_frame
    assert frame is not None and frame["flange_from_tool"].shape == (4, 4)
    error = frame["flange_from_tool"][:3, 3] - cell.truth["tcp_mm"]
    assert np.all(np.abs(error) < 3 * frame["tcp_sigma_mm"] + 1e-9)


def test_write_then_calibrate_dataset_equals_the_arrays(cell, work_dir):
    out = work_dir / "written"
    cell.write(out)
    from_folder = tcpcal.calibrate_dataset(out)
    from_arrays = tcpcal.calibrate(tcpcal.StereoRig.load(out / "rig.yaml"), out / "poses.csv",
                                   images=cell.images)
    np.testing.assert_allclose(from_arrays.tcp_mm, from_folder.tcp_mm, rtol=0, atol=1e-9)


def test_rig_save_and_load(work_dir):
    rig = tcpcal.StereoRig.preset("paper-2015")
    path = work_dir / "rig_copy.yaml"
    rig.save(path)
    again = tcpcal.StereoRig.load(path)
    np.testing.assert_allclose(again.left.K, rig.left.K)
    np.testing.assert_allclose(again.right_from_left, rig.right_from_left, atol=1e-12)
    assert (again.left.width, again.left.height) == (1280, 1024)


def test_simulate_refuses_bad_arguments():
    with pytest.raises(tcpcal.InputError, match=r"tilt_deg: must be in \(0, 90\) deg"):
        tcpcal.simulate(tilt_deg=95, render_images=False)
    with pytest.raises(tcpcal.InputError, match="tool: expected one of"):
        tcpcal.simulate(tool="hammer", render_images=False)
    with pytest.raises(ValueError, match=r"tcp_mm: expected shape \(3,\)"):
        tcpcal.simulate(tcp_mm=[1, 2], render_images=False)
