"""The core's shared I/O from Python: the target-file reader behind load_targets,
robot specs, the result formats, quiet URDF loading, and pickle / deepcopy of
Robot, Solver and SolveResult (also through a process pool)."""

from __future__ import annotations

import concurrent.futures
import copy
import json
import logging
import multiprocessing
import pickle

import numpy as np
import pytest

import marl_ik_cpp as mik
from marl_ik_cpp.rows import result_fields
from marl_ik_cpp.specs import robot_from_spec, robot_spec
from marl_ik_cpp.targets import (
    load_targets,
    poses_from_rows,
    random_reachable,
    random_reachable_poses,
    rows_from_poses,
    save_targets,
)

from conftest import DATA_DIR

ROOT_INERTIA_URDF = DATA_DIR / "root_inertia.urdf"


def _write(tmp_path, name: str, content: str | bytes):
    path = tmp_path / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")
    return path


# --------------------------------------------------------------------------- load_targets: the bugs of the old loader


def test_an_empty_cell_is_refused_not_filled_by_the_next_value(tmp_path):
    path = _write(tmp_path, "t.csv", "x,y,z\n0.1,,0.3\n")
    with pytest.raises(ValueError, match=r"t\.csv:2: column 'y' is empty"):
        load_targets(path)


def test_a_row_without_z_among_rows_with_z_is_refused_not_set_to_zero(tmp_path):
    path = _write(tmp_path, "t.csv", "0.1,0.2,0.3\n0.4,0.5\n")
    with pytest.raises(ValueError, match=r"t\.csv:2: expected 3 values like line 1, got 2"):
        load_targets(path)


def test_a_byte_order_mark_without_header_keeps_the_first_target(tmp_path):
    path = _write(tmp_path, "t.csv", "\ufeff0.1,0.2\n0.3,0.4\n")
    assert load_targets(path).tolist() == [[0.1, 0.2, 0.0], [0.3, 0.4, 0.0]]


def test_a_semicolon_separated_line_is_refused_not_taken_for_a_header(tmp_path):
    path = _write(tmp_path, "t.csv", "0.1;0.2\n0.3,0.4\n")
    with pytest.raises(ValueError, match=r"t\.csv:1: ';' does not separate values here"):
        load_targets(path)


def test_text_files_take_commas_or_whitespace_an_optional_header_and_comments(tmp_path):
    assert load_targets(_write(tmp_path, "a.txt", "# two targets\n0.1 0.2 0.3\n0.4\t0.5 0.6  # last\n")).shape == (2, 3)
    t = load_targets(_write(tmp_path, "b.csv", "id,x,y\nfirst,0.1,0.2\nsecond,0.3,0.4\n"))
    assert t.tolist() == [[0.1, 0.2, 0.0], [0.3, 0.4, 0.0]]
    with pytest.raises(ValueError, match=r"c\.csv: no targets after the header"):
        load_targets(_write(tmp_path, "c.csv", "x,y\n"))
    with pytest.raises(ValueError, match=r"d\.csv:2: value 2: 'nan' is not a finite number"):
        load_targets(_write(tmp_path, "d.csv", "0.1,0.2\n0.3,nan\n"))
    with pytest.raises(FileNotFoundError, match="target file not found"):
        load_targets(tmp_path / "missing.csv")


def test_json_and_npy_files(tmp_path):
    assert load_targets(_write(tmp_path, "a.json", "[[0.1, 0.2], [0.3, 0.4]]")).shape == (2, 3)
    assert load_targets(_write(tmp_path, "b.json", json.dumps({"targets": [[1, 2, 3]]}))).tolist() == [[1, 2, 3]]
    with pytest.raises(ValueError, match=r"c\.json:2: targets\[1\] has 2 values, targets\[0\] has 3"):
        load_targets(_write(tmp_path, "c.json", "[[1, 2, 3],\n [4, 5]]"))
    for dtype in (np.float64, np.float32):
        np.save(tmp_path / "t.npy", np.array([[0.5, 0.25, 0.125]], dtype=dtype))
        assert load_targets(tmp_path / "t.npy").tolist() == [[0.5, 0.25, 0.125]]
    np.save(tmp_path / "f.npy", np.asfortranarray(np.ones((3, 2))))
    with pytest.raises(ValueError, match="Fortran order"):
        load_targets(tmp_path / "f.npy")
    np.save(tmp_path / "i.npy", np.ones((3, 2), dtype=np.int64))
    with pytest.raises(ValueError, match="dtype '<i8' is not float64 or float32"):
        load_targets(tmp_path / "i.npy")
    np.save(tmp_path / "w.npy", np.ones((3, 4)))
    with pytest.raises(ValueError, match=r"shape \(N, 2\), \(N, 3\) or \(N, 7\), got \(3, 4\)"):
        load_targets(tmp_path / "w.npy")


def test_load_targets_is_the_cores_reader(tmp_path):
    path = _write(tmp_path, "t.csv", "x,y,z\n0.1,0.2,0.3\n")
    assert np.array_equal(load_targets(path), mik._core.read_targets(str(path)))
    assert mik._core.parse_targets("1 2\n", format="text").tolist() == [[1.0, 2.0]]


# --------------------------------------------------------------------------- pose files


_NORM = r"quaternion \(w, x, y, z\) must be a unit quaternion: its norm is "


def test_pose_files_in_every_format_give_seven_columns(tmp_path):
    rows = [[0.1, 0.2, 0.3, 1.0, 0.0, 0.0, 0.0], [0.4, 0.5, 0.6, 0.7071, 0.0, 0.7071, 0.0]]
    text = "x,y,z,qw,qx,qy,qz\n" + "".join(",".join(map(str, r)) + "\n" for r in rows)
    assert load_targets(_write(tmp_path, "a.csv", text)).tolist() == rows
    assert load_targets(_write(tmp_path, "b.txt", "id x y z qw qx qy qz\nA 0.1 0.2 0.3 1 0 0 0\n")).tolist() == [rows[0]]
    assert load_targets(_write(tmp_path, "c.txt", "0.1 0.2 0.3 1 0 0 0\n")).tolist() == [rows[0]]
    assert load_targets(_write(tmp_path, "d.json", json.dumps({"targets": rows}))).tolist() == rows
    np.save(tmp_path / "e.npy", np.array(rows))
    assert load_targets(tmp_path / "e.npy").tolist() == rows
    assert mik._core.parse_targets(text, format="csv").shape == (2, 7)


def test_a_pose_file_with_a_quaternion_that_is_not_unit_is_refused_naming_file_and_row(tmp_path):
    with pytest.raises(ValueError, match=r"a\.csv:3: " + _NORM + "2,"):
        load_targets(_write(tmp_path, "a.csv", "x,y,z,qw,qx,qy,qz\n0,0,0,1,0,0,0\n0,0,0,0,2,0,0\n"))
    with pytest.raises(ValueError, match=r"b\.json:2: targets\[1\]: " + _NORM + "0,"):
        load_targets(_write(tmp_path, "b.json", "[[0, 0, 0, 1, 0, 0, 0],\n [0, 0, 0, 0, 0, 0, 0]]"))
    np.save(tmp_path / "c.npy", np.array([[0, 0, 0, 1, 0, 0, 0], [0, 0, 0, 0.5, 0.5, 0.5, 0.4]], dtype=np.float32))
    with pytest.raises(ValueError, match=r"c\.npy: row 1: " + _NORM):
        load_targets(tmp_path / "c.npy")
    with pytest.raises(ValueError, match=r"d\.csv:2: expected 7 values like line 1, got 6"):
        load_targets(_write(tmp_path, "d.csv", "1,2,3,1,0,0,0\n1,2,3,1,0,0\n"))
    with pytest.raises(ValueError, match=r"e\.csv:2: column 'qw': 'inf' is not a finite number"):
        load_targets(_write(tmp_path, "e.csv", "x,y,z,qw,qx,qy,qz\n1,2,3,inf,0,0,0\n"))


def test_pose_rows_and_frames_convert_both_ways():
    arm = mik.Robot.baxter_left_arm().with_locked([])
    frames = random_reachable_poses(arm, 5, seed=3)
    assert frames.shape == (5, 4, 4)
    assert np.array_equal(frames[:, :3, 3], random_reachable(arm, 5, seed=3))
    rows = rows_from_poses(frames)
    assert rows.shape == (5, 7) and np.all(rows[:, 3] >= 0.0)
    assert np.allclose(poses_from_rows(rows), frames, atol=1e-14)
    # a quaternion rounded to 4 decimals passes and is normalised
    half_turn = poses_from_rows([[0.0, 0.0, 1.0, 0.7071, 0.0, 0.0, 0.7071]])[0]
    assert np.allclose(half_turn[:3, :3], [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)
    with pytest.raises(ValueError, match=r"rows\[1\]: " + _NORM):
        poses_from_rows([[0, 0, 0, 1, 0, 0, 0], [0, 0, 0, 1, 1, 0, 0]])
    with pytest.raises(ValueError, match=r"rows must have shape \(N, 7\)"):
        poses_from_rows(np.zeros((2, 3)))
    bad = frames.copy()
    bad[2, :3, :3] *= 2.0
    with pytest.raises(ValueError, match=r"poses\[2\]\[:3, :3\] is not a rotation"):
        rows_from_poses(bad)
    with pytest.raises(ValueError, match=r"poses must have shape \(N, 4, 4\), got \(3, 4\)"):
        rows_from_poses(np.zeros((3, 4)))


def test_saved_poses_load_back_as_their_rows(tmp_path):
    arm = mik.Robot.baxter_left_arm().with_locked([])
    frames = random_reachable_poses(arm, 4, seed=1)
    save_targets(tmp_path / "p.csv", frames)
    assert (tmp_path / "p.csv").read_text().startswith("x,y,z,qw,qx,qy,qz\n")
    rows = load_targets(tmp_path / "p.csv")
    assert np.array_equal(rows, rows_from_poses(frames))
    assert np.allclose(poses_from_rows(rows), frames, atol=1e-14)
    save_targets(tmp_path / "q.csv", rows)
    assert np.array_equal(load_targets(tmp_path / "q.csv"), rows)
    with pytest.raises(ValueError, match=r"rows\[0\]: " + _NORM):
        save_targets(tmp_path / "r.csv", [[0, 0, 0, 2, 0, 0, 0]])


# --------------------------------------------------------------------------- robot specs


def test_robot_specs_are_the_cores_canonical_json():
    assert robot_spec("planar:6:2.0") == {"kind": "planar", "n_joints": 6, "length": 2.0}
    assert robot_spec("planar", n_joints=4, length=0.5) == {"kind": "planar", "n_joints": 4, "length": 0.5}
    assert robot_spec("baxter", locked=["left_e0"]) == {"kind": "baxter_left_arm", "locked": ["left_e0"]}
    assert robot_from_spec(robot_spec("baxter", locked=["left_e0"])).n_active == 5
    assert mik.RobotSpec.parse("planar:3") == mik.RobotSpec.from_json('{"kind":"planar","n_joints":3}')
    with pytest.raises(ValueError, match="is given twice"):
        robot_spec("planar:3", n_joints=4)
    with pytest.raises(ValueError, match="kind 'planar' has no field 'joints'"):
        robot_from_spec({"kind": "planar", "joints": 3})


def test_a_urdf_spec_records_the_fingerprint_and_refuses_a_changed_file(tmp_path):
    path = _write(tmp_path, "arm.urdf", (DATA_DIR / "spin_slide.urdf").read_text())
    spec = robot_spec(path, base_link="base", tip_link="tip")
    assert spec["path"] == str(path) and spec["fingerprint"] == mik.Robot.from_urdf(str(path), base_link="base",
                                                                                     tip_link="tip").fingerprint
    assert robot_from_spec(spec).n_joints == 2
    path.write_text(path.read_text().replace('xyz="0.2 0 0"', 'xyz="0.3 0 0"'))
    with pytest.raises(ValueError, match="has changed since this robot spec was made"):
        robot_from_spec(spec)


# --------------------------------------------------------------------------- result formats


def test_result_fields_come_from_the_cores_json(planar_solver):
    res = planar_solver.solve([0.5, 0.3], seed=1)
    core = json.loads(res.to_json(history=True))
    fields = result_fields(res)
    assert fields["status"] == res.status.name == core["status"]
    assert fields["error"] == res.error and fields["q"] == res.q.tolist()
    assert fields["history"]["best_reward"] == res.history["best_reward"].tolist()
    assert fields["accumulated_abs_reward"] == float(np.abs(res.history["accumulated_reward"]).sum())
    assert "history" not in result_fields(res, history=False)
    assert "history" not in json.loads(res.to_json())


def test_repr_and_to_string_are_the_cores_text(planar_solver):
    res = planar_solver.solve([0.5, 0.3], seed=1)
    assert repr(res).startswith(f"SolveResult(status={res.status.name}, reached=true, error=")
    assert res.to_string().startswith(f"status:          {res.status.name}\n")


# --------------------------------------------------------------------------- quiet loading


def test_urdf_warnings_go_to_python_logging_not_stderr(caplog, capfd):
    with caplog.at_level(logging.WARNING, logger="marl_ik_cpp"):
        robot = mik.Robot.from_urdf(str(ROOT_INERTIA_URDF), base_link="base", tip_link="tip")
    assert robot.n_joints == 2
    messages = [r.getMessage() for r in caplog.records if r.name == "marl_ik_cpp"]
    assert any("The root link base has an inertia specified in the URDF" in m for m in messages), messages
    assert capfd.readouterr().err == ""


def test_unconfigured_logging_prints_nothing(capfd):
    mik.Robot.from_urdf(str(ROOT_INERTIA_URDF), base_link="base", tip_link="tip")
    assert capfd.readouterr().err == ""


# --------------------------------------------------------------------------- pickle, deepcopy, process pools


def _robots(tmp_path):
    path = _write(tmp_path, "arm.urdf", (DATA_DIR / "spin_slide.urdf").read_text())
    from_file = mik.Robot.from_urdf(str(path), base_link="base", tip_link="tip")
    path.unlink()  # a robot pickles by its content, not by its path
    return [mik.Robot.planar(n_joints=4, length=2.0).with_locked(["joint2"]), mik.Robot.baxter_left_arm(),
            from_file, from_file.with_limits([-1.0, 0.1], [1.0, 0.3])]


def test_robots_pickle_and_copy_by_their_content(tmp_path):
    for robot in _robots(tmp_path):
        for back in (pickle.loads(pickle.dumps(robot)), copy.deepcopy(robot), copy.copy(robot)):
            assert back.fingerprint == robot.fingerprint
            assert (back.name, back.locked_joints) == (robot.name, robot.locked_joints)
            assert np.array_equal(back.rest, robot.rest) and np.array_equal(back.lower, robot.lower)


def test_solvers_and_results_pickle_and_give_equal_results(baxter_robot):
    cfg = mik.SolverConfig.paper_baxter().replace(episodes=30)
    solver = mik.Solver(baxter_robot, cfg)
    again = pickle.loads(pickle.dumps(solver))
    assert again.config == cfg and again.robot.fingerprint == baxter_robot.fingerprint
    res = solver.solve([0.6, 0.5, 0.2], seed=4)
    assert result_fields(again.solve([0.6, 0.5, 0.2], seed=4)) == result_fields(res)
    assert result_fields(copy.deepcopy(solver).solve([0.6, 0.5, 0.2], seed=4)) == result_fields(res)
    back = pickle.loads(pickle.dumps(res))
    assert back.to_json(history=True) == res.to_json(history=True)
    assert copy.deepcopy(res).to_json(history=True) == res.to_json(history=True)


def _solve_remote(solver: mik.Solver, target, seed: int) -> mik.SolveResult:
    return solver.solve(target, seed=seed)


def test_robot_solver_and_result_go_through_a_process_pool(tmp_path):
    robot = _robots(tmp_path)[2]  # from a URDF file that no longer exists
    solver = mik.Solver(robot, mik.SolverConfig.for_robot(robot).replace(episodes=20))
    target = robot.fk([0.4, 0.2])
    here = [solver.solve(target, seed=s) for s in (1, 2)]
    with concurrent.futures.ProcessPoolExecutor(max_workers=2, mp_context=multiprocessing.get_context("spawn")) as pool:
        there = list(pool.map(_solve_remote, [solver, solver], [target, target], [1, 2]))
        robot_back = pool.submit(copy.copy, robot).result()
    assert [result_fields(r) for r in there] == [result_fields(r) for r in here]
    assert robot_back.fingerprint == robot.fingerprint
