"""NumPy inputs: a wrong dtype is a TypeError, a wrong shape a ValueError, each naming the
argument and what was expected; images are read in place."""
import numpy as np
import pytest

import tcpcal


@pytest.fixture(scope="module")
def small_cell():
    return tcpcal.simulate(seed=2, render_images=False)


def test_observations_of_the_wrong_shape_name_the_expected_shape(small_cell):
    with pytest.raises(ValueError, match=r"observations: expected shape \(N, 4\), got \(12, 3\)"):
        tcpcal.calibrate(small_cell.rig, small_cell.poses,
                         observations=small_cell.observations[:, :3])


def test_observations_and_poses_of_different_lengths(small_cell):
    with pytest.raises(ValueError, match="observations: 11 rows for 12 poses"):
        tcpcal.calibrate(small_cell.rig, small_cell.poses,
                         observations=small_cell.observations[:11])


def test_a_non_numeric_dtype_is_a_type_error(small_cell):
    with pytest.raises(TypeError, match="observations: expected an array of real numbers"):
        tcpcal.calibrate(small_cell.rig, small_cell.poses,
                         observations=small_cell.observations.astype(complex))
    with pytest.raises(TypeError, match="poses"):
        tcpcal.calibrate(small_cell.rig, np.full((12, 4, 4), "x"),
                         observations=small_cell.observations)


def test_poses_of_the_wrong_shape(small_cell):
    with pytest.raises(ValueError, match=r"poses: expected shape \(N, 4, 4\).*\(N, 7\)"):
        tcpcal.calibrate(small_cell.rig, np.zeros(5), observations=small_cell.observations)
    with pytest.raises(ValueError, match=r"poses: expected shape \(N, 4, 4\), got \(12, 3, 4\)"):
        tcpcal.calibrate(small_cell.rig, small_cell.poses[:, :3, :],
                         observations=small_cell.observations)


def test_a_pose_that_is_no_rigid_transform(small_cell):
    poses = small_cell.poses.copy()
    poses[2, :3, :3] *= 1.01
    with pytest.raises(ValueError, match=r"poses\[2\]"):
        tcpcal.calibrate(small_cell.rig, poses, observations=small_cell.observations)
    poses = small_cell.poses.copy()
    poses[0, 3, 0] = 1.0
    with pytest.raises(ValueError, match=r"poses\[0\]: the last row"):
        tcpcal.calibrate(small_cell.rig, poses, observations=small_cell.observations)


def test_non_finite_entries(small_cell):
    obs = small_cell.observations.copy()
    obs[1, 1] = np.nan
    with pytest.raises(ValueError, match="observations: every entry must be finite"):
        tcpcal.calibrate(small_cell.rig, small_cell.poses, observations=obs)


def test_integer_arrays_are_accepted(small_cell):
    result = tcpcal.calibrate(small_cell.rig, small_cell.poses,
                              observations=np.round(small_cell.observations).astype(np.int32))
    assert result.tcp_mm.shape == (3,)


def test_triangulate_checks_its_arrays():
    rig = tcpcal.StereoRig.preset("paper-2015")
    with pytest.raises(ValueError, match=r"uv_left: expected shape \(N, 2\), got \(3,\)"):
        rig.triangulate([1.0, 2.0, 3.0], [[1.0, 2.0]])
    with pytest.raises(ValueError, match="uv_left, uv_right: 1 and 2 rows"):
        rig.triangulate([[600.0, 500.0]], [[500.0, 500.0], [1.0, 1.0]])


def test_detect_refuses_other_dtypes_and_shapes():
    with pytest.raises(TypeError, match="image: expected dtype uint8 or uint16, got float64"):
        tcpcal.detect(np.zeros((20, 20)))
    with pytest.raises(ValueError, match=r"image: expected a 2-D grey image .* got shape \(4, 4, 3\)"):
        tcpcal.detect(np.zeros((4, 4, 3), np.uint8))
    with pytest.raises(TypeError, match="image: expected a 2-D NumPy array"):
        tcpcal.detect([[0, 1], [2, 3]])


def disk_image():
    v, u = np.mgrid[0:200, 0:240]
    return np.where((u - 120.3) ** 2 + (v - 90.7) ** 2 < 20 ** 2, 220, 30).astype(np.uint8)


def test_detect_finds_a_disk_in_any_layout():
    image = disk_image()
    found = tcpcal.detect(image)
    assert found["ok"] and len(found["targets"]) == 1
    np.testing.assert_allclose(found["targets"][0]["center_px"], [120.3, 90.7], atol=0.05)
    assert found["targets"][0]["center_covariance_px2"].shape == (2, 2)
    assert any(c["verdict"] == "accepted" for c in found["candidates"])
    # A view into a larger buffer (strided rows, read in place), a transposed view (copied) and
    # 16 bits (the high byte) measure the same.
    wide = np.zeros((200, 300), np.uint8)
    wide[:, :240] = image
    strided = tcpcal.detect(wide[:, :240])
    np.testing.assert_array_equal(strided["targets"][0]["center_px"],
                                  found["targets"][0]["center_px"])
    transposed = tcpcal.detect(np.ascontiguousarray(image.T).T)
    np.testing.assert_array_equal(transposed["targets"][0]["center_px"],
                                  found["targets"][0]["center_px"])
    sixteen = tcpcal.detect(image.astype(np.uint16) * 256)
    np.testing.assert_array_equal(sixteen["targets"][0]["center_px"],
                                  found["targets"][0]["center_px"])


def test_detect_without_a_target_says_why():
    found = tcpcal.detect(np.full((50, 50), 10, np.uint8))
    assert not found["ok"] and found["targets"] == [] and found["message"]


def test_detect_corrects_the_bias_with_a_camera(dataset_dir):
    rig = tcpcal.StereoRig.load(dataset_dir / "rig.yaml")
    image = tcpcal.read_image(dataset_dir / "left" / "o01.png")
    found = tcpcal.detect(image, rig.left, 6.0, normal_in_camera=[0, 0, -1])
    target = found["targets"][0]
    assert len(target["pose_candidates"]) == 2
    assert target["corrected_center_px"].shape == (2,)
    with pytest.raises(tcpcal.InputError, match="marker_diameter_mm: needs camera"):
        tcpcal.detect(image, None, 6.0)


def test_a_rig_of_the_wrong_type(small_cell):
    with pytest.raises(TypeError, match="rig: expected a tcpcal.StereoRig, got str"):
        tcpcal.calibrate("paper-2015", small_cell.poses, observations=small_cell.observations)


def test_images_must_be_one_pair_per_pose():
    cell = tcpcal.simulate(seed=2, translations=3, orientations=3)
    with pytest.raises(tcpcal.InputError, match="5 image pairs for 6 poses"):
        tcpcal.calibrate(cell.rig, cell.poses, images=cell.images[:5])
    with pytest.raises(TypeError, match=r"images\[1\]: expected a \(left, right\) pair"):
        tcpcal.calibrate(cell.rig, cell.poses, images=[cell.images[0], cell.images[1][0]])
    with pytest.raises(TypeError, match=r"images\[0\]\[1\]: expected dtype uint8 or uint16"):
        tcpcal.calibrate(cell.rig, cell.poses,
                         images=[(l, r.astype(float)) for l, r in cell.images])
