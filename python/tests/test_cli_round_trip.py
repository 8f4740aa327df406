"""The module and the CLI on the same inputs: the same TCP to 1e-9 mm, the same messages on bad
input."""
import json

import numpy as np
import pytest

import tcpcal
from conftest import cli_error, run_cli

TOL_MM = 1e-9


def assert_same_result(result, cli_json):
    np.testing.assert_allclose(result.tcp_mm, cli_json["tcp_mm"], rtol=0, atol=TOL_MM)
    np.testing.assert_allclose(result.tcp_sigma_mm, cli_json["tcp_sigma_mm"], rtol=0, atol=TOL_MM)
    np.testing.assert_allclose(result.sensor_from_base[:3, 3],
                               cli_json["sensor_from_base"]["translation_mm"], rtol=0, atol=TOL_MM)
    assert len(result.poses_used) == cli_json["poses_used"]
    assert [i for i, _ in result.rejected_poses] == cli_json["rejected_poses"]


def test_calibrate_dataset_matches_the_cli(dataset_dir, cli_dataset_result):
    result = tcpcal.calibrate_dataset(dataset_dir)
    assert_same_result(result, cli_dataset_result)
    assert result.method == "ml"
    assert result.misfit_factor == 0.0 and cli_dataset_result["misfit_factor"] == 0.0
    assert result.predicted_wander_mm is None and cli_dataset_result["predicted_wander_mm"] is None
    # The CLI lists one more warning: the ABB tooldata's placeholder load (tool data are a
    # separate call here).
    assert set(result.warnings) <= set(cli_dataset_result["warnings"])
    # The detection in a few ranges, as the CLI's detection_summary.
    summary = cli_dataset_result["detection_summary"]
    assert result.detection["pairs"] == summary["pairs"]
    assert result.detection["pairs_used"] == summary["pairs_used"]
    assert result.detection["evidence"] == summary["evidence"]
    for key in ["candidates_per_image", "contrast_dn", "edge_width_px", "saturated_fraction"]:
        assert result.detection[key] == pytest.approx(summary[key]), key


def test_the_misfit_and_the_predicted_wander_match_the_cli(work_dir):
    # A robot whose kinematic model is off (0.3 mm / 0.03 deg): the residuals exceed the noise
    # model, and both report the factor and the predicted tip wander.
    out = work_dir / "kinematic41"
    run_cli("simulate", "--out", out, "--seed", 41, "--kinematic-errors",
            "--kinematic-error-mm", 0.3, "--kinematic-error-deg", 0.03)
    _, text, _ = run_cli("calibrate", out, "--json")
    cli_json = json.loads(text)
    result = tcpcal.calibrate_dataset(out)
    assert_same_result(result, cli_json)
    assert cli_json["misfit_factor"] > 1.0
    assert result.misfit_factor == pytest.approx(cli_json["misfit_factor"], rel=1e-12)
    assert result.predicted_wander_mm == pytest.approx(cli_json["predicted_wander_mm"], rel=1e-12)
    # The misfit grows with the pose's rotation, as the kinematic error makes it.
    assert result.misfit_trend_share > 0.5
    assert result.misfit_trend_share == pytest.approx(
        cli_json["misfit"]["rotation_trend_share"], rel=1e-12)


def test_calibrate_from_image_arrays_matches_the_cli_on_the_folder(dataset_dir, dataset_images,
                                                                   cli_dataset_result):
    ids, images = dataset_images
    rig = tcpcal.StereoRig.load(dataset_dir / "rig.yaml")
    result = tcpcal.calibrate(rig, dataset_dir / "poses.csv", images=images)
    assert result.residual_ids == ids
    assert_same_result(result, cli_dataset_result)


def test_calibrate_from_observation_files_matches_the_cli(dataset_dir):
    _, out, _ = run_cli("calibrate", "--rig", dataset_dir / "rig.yaml", "--poses",
                        dataset_dir / "poses.csv", "--observations",
                        dataset_dir / "observations.csv", "--json")
    rig = tcpcal.StereoRig.load(dataset_dir / "rig.yaml")
    result = tcpcal.calibrate(rig, dataset_dir / "poses.csv",
                              observations=dataset_dir / "observations.csv")
    assert_same_result(result, json.loads(out))
    assert result.residual_unit == "px"


@pytest.mark.parametrize("method", ["linear", "paper"])
def test_other_methods_match_the_cli(dataset_dir, method):
    _, out, _ = run_cli("calibrate", "--rig", dataset_dir / "rig.yaml", "--poses",
                        dataset_dir / "poses.csv", "--observations",
                        dataset_dir / "observations.csv", "--method", method, "--json")
    rig = tcpcal.StereoRig.load(dataset_dir / "rig.yaml")
    result = tcpcal.calibrate(rig, str(dataset_dir / "poses.csv"),
                              observations=str(dataset_dir / "observations.csv"), method=method)
    assert result.method == method
    assert_same_result(result, json.loads(out))


def test_points_match_the_cli(dataset_dir, work_dir):
    # Triangulated points written as points.csv, then both calibrate on them.
    rig = tcpcal.StereoRig.load(dataset_dir / "rig.yaml")
    rows = [l.split(",") for l in (dataset_dir / "observations.csv").read_text().splitlines()[1:]]
    uv = np.array([[float(x) for x in r[1:5]] for r in rows])
    points, cov = rig.triangulate(uv[:, :2], uv[:, 2:])
    assert points.shape == (len(rows), 3) and cov.shape == (len(rows), 3, 3)
    path = work_dir / "points.csv"
    path.write_text("id,x_mm,y_mm,z_mm\n" + "".join(
        f"{r[0]},{p[0]:.12f},{p[1]:.12f},{p[2]:.12f}\n" for r, p in zip(rows, points)))
    _, out, _ = run_cli("calibrate", "--poses", dataset_dir / "poses.csv", "--points", path,
                        "--json")
    result = tcpcal.calibrate(None, dataset_dir / "poses.csv", points=path)
    assert result.residual_unit == "mm"
    assert_same_result(result, json.loads(out))


def test_array_poses_agree_with_the_pose_file(dataset_dir):
    # The same poses as 4x4 arrays and as ABB numbers give the file's result (the CSV holds 12
    # decimals, so the arrays differ from it only in the last printed digit).
    rig = tcpcal.StereoRig.load(dataset_dir / "rig.yaml")
    rows = [l.split(",") for l in (dataset_dir / "poses.csv").read_text().splitlines()[1:]]
    numbers = np.array([[float(x) for x in r[1:8]] for r in rows])
    obs_rows = [l.split(",") for l in (dataset_dir / "observations.csv").read_text().splitlines()[1:]]
    observations = np.array([[float(x) for x in r[1:5]] for r in obs_rows])
    from_file = tcpcal.calibrate(rig, dataset_dir / "poses.csv", observations=observations)
    from_numbers = tcpcal.calibrate(rig, numbers, observations=observations, pose_format="abb")
    np.testing.assert_allclose(from_numbers.tcp_mm, from_file.tcp_mm, rtol=0, atol=TOL_MM)
    w, x, y, z = numbers[:, 3:].T
    matrices = np.zeros((len(rows), 4, 4))
    matrices[:, 0, :3] = np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], 1)
    matrices[:, 1, :3] = np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], 1)
    matrices[:, 2, :3] = np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], 1)
    matrices[:, :3, 3] = numbers[:, :3]
    matrices[:, 3, 3] = 1
    from_matrices = tcpcal.calibrate(rig, matrices, observations=observations)
    np.testing.assert_allclose(from_matrices.tcp_mm, from_file.tcp_mm, rtol=0, atol=1e-6)


def test_a_bad_pose_file_gives_the_cli_message(dataset_dir, work_dir):
    bad = work_dir / "bad_poses.csv"
    lines = (dataset_dir / "poses.csv").read_text().splitlines()
    cells = lines[3].split(",")
    cells[4] = "abc"
    lines[3] = ",".join(cells)
    bad.write_text("\n".join(lines) + "\n")
    expected = cli_error("calibrate", "--rig", dataset_dir / "rig.yaml", "--poses", bad,
                         "--observations", dataset_dir / "observations.csv")
    assert "bad_poses.csv:4" in expected
    rig = tcpcal.StereoRig.load(dataset_dir / "rig.yaml")
    with pytest.raises(tcpcal.InputError) as e:
        tcpcal.calibrate(rig, bad, observations=dataset_dir / "observations.csv")
    assert str(e.value) == expected


def test_a_missing_dataset_folder_gives_the_cli_message(work_dir):
    missing = work_dir / "no_such_dataset"
    expected = cli_error("calibrate", missing)
    with pytest.raises(tcpcal.InputError) as e:
        tcpcal.calibrate_dataset(missing)
    assert str(e.value) == expected


def test_a_degenerate_design_gives_the_cli_message(dataset_dir, work_dir):
    # Three pure translations cannot determine the TCP.
    poses, observations = work_dir / "three_poses.csv", work_dir / "three_observations.csv"
    for name, path in [("poses.csv", poses), ("observations.csv", observations)]:
        path.write_text("\n".join((dataset_dir / name).read_text().splitlines()[:4]) + "\n")
    code, _, err = run_cli("calibrate", "--rig", dataset_dir / "rig.yaml", "--poses", poses,
                           "--observations", observations, check=False)
    assert code == 2
    prefix = "tcpcal: calibration refused: "
    line = [l for l in err.splitlines() if l.startswith(prefix)][0]
    rig = tcpcal.StereoRig.load(dataset_dir / "rig.yaml")
    with pytest.raises(tcpcal.DegenerateDesignError) as e:
        tcpcal.calibrate(rig, poses, observations=observations)
    assert str(e.value) == line[len(prefix):]


def test_an_unknown_preset_gives_the_library_message():
    code, _, err = run_cli("triangulate", "--preset", "nope", "--left", "1,2", "--right", "3,4",
                           check=False)
    assert code == 2
    with pytest.raises(tcpcal.InputError) as e:
        tcpcal.StereoRig.preset("nope")
    assert "tcpcal: error: --preset: " + str(e.value) in err


def test_contact_matches_the_cli(work_dir):
    rng = np.random.default_rng(3)
    tcp = np.array([1.5, -2.0, 180.0])
    fixed = np.array([900.0, 100.0, 400.0])
    rows = []
    for i in range(8):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = np.deg2rad(rng.uniform(10, 40))
        q = np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * axis])
        w, x, y, z = q
        r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                      [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                      [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
        t = fixed - r @ tcp + rng.normal(scale=0.01, size=3)
        rows.append(f"c{i + 1},{t[0]:.6f},{t[1]:.6f},{t[2]:.6f},{w:.9f},{x:.9f},{y:.9f},{z:.9f}")
    path = work_dir / "touch_ups.csv"
    path.write_text("id,x_mm,y_mm,z_mm,q1,q2,q3,q4\n" + "\n".join(rows) + "\n")
    _, out, _ = run_cli("contact", "--poses", path, "--json")
    expected = json.loads(out)
    result = tcpcal.contact(path)
    np.testing.assert_allclose(result["tcp_mm"], expected["tcp_mm"], rtol=0, atol=TOL_MM)
    np.testing.assert_allclose(result["tcp_mm"], tcp, atol=0.1)
    assert result["rejected_poses"] == expected["rejected_poses"]


def test_tool_data_matches_the_cli():
    tcp = [0.1245, 0.2543, 165.5307]
    _, out, _ = run_cli("tooldata", "--tcp-mm", ",".join(map(str, tcp)), "--json")
    expected = json.loads(out)
    assert tcpcal.tool_data(tcp, vendor="abb") == expected["abb"]
    assert tcpcal.tool_data(tcp, vendor="kuka") == expected["kuka"]
    assert tcpcal.tool_data(tcp, vendor="ur") == expected["ur"]
    assert tcpcal.tool_data(tcp, vendor="fanuc") == expected["fanuc"]["text"]
    with pytest.raises(tcpcal.InputError, match="vendor"):
        tcpcal.tool_data(tcp, vendor="stäubli")


def test_plan_matches_the_cli(work_dir):
    start = "[[1037.526042,0,1384.185389],[0.382683,0,0.923880,0]]"
    _, out, _ = run_cli("plan", "--preset", "paper-2015", "--start", start, "--tcp-mm", "0,0,165",
                        "--robot", "irb2400", "--json")
    expected = json.loads(out)
    plan = tcpcal.plan(tcpcal.StereoRig.preset("paper-2015"), start, tcp_mm=[0, 0, 165],
                       robot="irb2400")
    assert plan["reachability_checked"]
    assert plan["poses"].shape == (len(expected["poses"]), 4, 4)
    np.testing.assert_allclose(plan["tcp_sigma_mm"], expected["tcp_sigma_mm"], rtol=0, atol=1e-12)
    assert set(plan["programs"]) == {"poses.csv", "tcpcal_calib.mod", "tcpcal_calib.src",
                                     "tcpcal_calib.script"}


@pytest.mark.parametrize("name, cli_args, kwargs", [
    ("plain", [], {}),
    ("bumped", ["--bump-mm", "0.5,0,0.2", "--bump-deg", "0.3", "--tool-rotation-deg", "10,0,30",
                "--marker", "sphere"],
     {"bump_mm": [0.5, 0, 0.2], "bump_deg": 0.3, "tool_rotation_deg": [10, 0, 30],
      "marker": "sphere"}),
])
def test_simulate_writes_the_folder_the_cli_writes(work_dir, name, cli_args, kwargs):
    cli_dir, py_dir = work_dir / f"sim_cli_{name}", work_dir / f"sim_py_{name}"
    run_cli("simulate", "--out", cli_dir, "--seed", 5, "--translations", 3, "--orientations", 4,
            *cli_args)
    tcpcal.simulate(seed=5, translations=3, orientations=4, **kwargs).write(py_dir)
    cli_files = sorted(p.relative_to(cli_dir) for p in cli_dir.rglob("*") if p.is_file())
    py_files = sorted(p.relative_to(py_dir) for p in py_dir.rglob("*") if p.is_file())
    assert cli_files == py_files and len(cli_files) == 5 + 2 * 7
    for f in cli_files:
        assert (cli_dir / f).read_bytes() == (py_dir / f).read_bytes(), f


def test_check_matches_the_cli(dataset_dir, work_dir):
    cell = work_dir / "check_cell" / "cell.json"
    cell.parent.mkdir()
    run_cli("calibrate", dataset_dir, "--cell", cell)
    poses, observations = work_dir / "check_poses.csv", work_dir / "check_observations.csv"
    for name, path in [("poses.csv", poses), ("observations.csv", observations)]:
        lines = (dataset_dir / name).read_text().splitlines()
        path.write_text("\n".join([lines[0]] + [l for l in lines if l.startswith("o0")][:3]) + "\n")
    _, out, _ = run_cli("check", "--cell", cell, "--poses", poses, "--observations", observations,
                        "--json")
    expected = json.loads(out)
    result = tcpcal.check(cell, poses, observations)
    assert result["passed"] == (expected["status"] == "pass")
    assert result["verdict"] == expected["verdict"]
    np.testing.assert_allclose(result["deviation_mm"], expected["deviation_mm"], rtol=0,
                               atol=TOL_MM)
    assert [p["id"] for p in result["poses"]] == [p["id"] for p in expected["poses"]]
    with pytest.raises(tcpcal.InputError) as e:
        tcpcal.check(work_dir / "no_cell.json", poses, observations)
    assert str(e.value) == cli_error("check", "--cell", work_dir / "no_cell.json", "--poses",
                                     poses, "--observations", observations)


@pytest.mark.parametrize("flag, value, kwarg", [("--tilt-deg", "95", "tilt_deg"),
                                                ("--image-noise", "-1", "image_noise_dn"),
                                                ("--marker", "cube", "marker")])
def test_simulate_refuses_what_the_cli_refuses_in_the_same_words(work_dir, flag, value, kwarg):
    expected = cli_error("simulate", "--out", work_dir / "never", flag, value)
    argument = value if kwarg == "marker" else float(value)
    with pytest.raises(tcpcal.InputError) as e:
        tcpcal.simulate(**{kwarg: argument}, render_images=False)
    assert str(e.value) == expected.replace(flag, kwarg)


@pytest.mark.parametrize("flag, value, kwarg", [("--orientations", "2", "orientations"),
                                                ("--speed-mm-s", "0", "speed_mm_s"),
                                                ("--name", "1abc", "name"),
                                                ("--server", "10.0.0.1:80", "server")])
def test_plan_refuses_what_the_cli_refuses_in_the_same_words(flag, value, kwarg):
    start = "[[1037.526042,0,1384.185389],[0.382683,0,0.923880,0]]"
    expected = cli_error("plan", "--preset", "paper-2015", "--start", start, "--tcp-mm", "0,0,165",
                         flag, value)
    argument = value if kwarg in ("name", "server") else float(value)
    if kwarg == "orientations":
        argument = int(value)
    with pytest.raises(tcpcal.InputError) as e:
        tcpcal.plan(tcpcal.StereoRig.preset("paper-2015"), start, tcp_mm=[0, 0, 165],
                    **{kwarg: argument})
    assert str(e.value) == expected.replace("--capture", "capture").replace(flag, kwarg)


def test_the_tool_frame_of_three_targets_matches_the_cli(work_dir):
    folder = work_dir / "three_disks"
    run_cli("simulate", "--out", folder, "--seed", 9, "--tool", "three-disks",
            "--tool-rotation-deg", "0,0,30")
    _, out, _ = run_cli("calibrate", folder, "--json")
    expected = json.loads(out)
    result = tcpcal.calibrate_dataset(folder)
    frame = result.tool_frame
    assert frame is not None and frame["observability"] == expected["tool_frame"]["frame"]
    declared = expected["tool_frame"]["declared_flange_from_tool"]
    np.testing.assert_allclose(frame["flange_from_tool"][:3, 3], declared["translation_mm"],
                               rtol=0, atol=TOL_MM)
    w, x, y, z = declared["rotation_wxyz"]
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                  [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                  [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    np.testing.assert_allclose(frame["flange_from_tool"][:3, :3], r, rtol=0, atol=1e-12)
    np.testing.assert_allclose(result.tcp_mm, expected["tcp_mm"], rtol=0, atol=TOL_MM)


@pytest.mark.parametrize("flag, value, kwarg", [("--kuka-tool", "17", "kuka_tool"),
                                                ("--yaskawa-tool", "-1", "yaskawa_tool"),
                                                ("--mass-kg", "0", "mass_kg")])
def test_tool_data_refuses_what_the_cli_refuses_in_the_same_words(flag, value, kwarg):
    expected = cli_error("tooldata", "--tcp-mm", "0,0,100", flag, value)
    argument = float(value) if kwarg == "mass_kg" else int(value)
    with pytest.raises(tcpcal.InputError) as e:
        tcpcal.tool_data([0, 0, 100], **{kwarg: argument})
    assert str(e.value) == expected.replace(flag, kwarg)
