"""Pose and direction targets through Solver.solve, solve_many and solve_sequence, the
peers on the same targets, and what bad pose input raises (issue 19)."""

from __future__ import annotations

import numpy as np
import pytest

import marl_ik_cpp as mik
from marl_ik_cpp import peers


@pytest.fixture(scope="module")
def baxter7() -> mik.Robot:
    return mik.Robot.baxter_left_arm().with_locked([])


def random_frames(arm: mik.Robot, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.array([arm.fk_pose(rng.uniform(arm.lower, arm.upper)) for _ in range(n)])


def config_at(arm: mik.Robot, radius: float = 1e-3) -> mik.SolverConfig:
    c = mik.SolverConfig.for_robot(arm)
    c.target_radius = radius
    return c


def test_pose_solves_end_within_both_tolerances_on_the_arms_own_frame(baxter7: mik.Robot) -> None:
    solver = mik.Solver(baxter7, config_at(baxter7))
    for i, frame in enumerate(random_frames(baxter7, 6, seed=1)):
        r = solver.solve(frame, seed=i)
        assert r.reached and r.oriented
        end = baxter7.fk_pose(r.q)
        assert np.linalg.norm(end[:3, 3] - frame[:3, 3]) <= 1e-3
        assert np.linalg.norm(mik.rotation_error(end[:3, :3], frame[:3, :3])) <= solver.config.orientation_tolerance
        assert r.angle_error == pytest.approx(np.linalg.norm(mik.rotation_error(end[:3, :3], frame[:3, :3])), abs=1e-12)
        np.testing.assert_array_equal(r.rotation, end[:3, :3])


def test_solve_many_of_poses_equals_solving_them_one_by_one(baxter7: mik.Robot) -> None:
    solver = mik.Solver(baxter7, config_at(baxter7))
    frames = random_frames(baxter7, 4, seed=2)
    many = solver.solve_many(frames, seed=5, threads=2)
    for i, (frame, r) in enumerate(zip(frames, many)):
        one = solver.solve(frame, seed=5 + i)
        np.testing.assert_array_equal(one.q, r.q)
        assert one.fk_evaluations == r.fk_evaluations


def test_direction_targets_point_the_continuum_tool_within_a_degree() -> None:
    arm = mik.Robot.continuum_preset("3x40")
    config = config_at(arm)
    config.orientation_tolerance = np.radians(1.0)
    solver = mik.Solver(arm, config)
    frames = random_frames(arm, 5, seed=3)
    positions = frames[:, :3, 3]
    directions = np.einsum("nij,j->ni", frames[:, :3, :3], arm.tool_axis)
    for r, p, d in zip(solver.solve_many(positions, directions=directions, seed=1), positions, directions):
        assert r.reached and r.oriented
        end = arm.fk_pose(r.q)
        assert np.linalg.norm(end[:3, 3] - p) <= 1e-3
        assert mik.angle_between(end[:3, :3] @ arm.tool_axis, d) <= np.radians(1.0)


def test_a_direction_target_may_spin_about_the_tool_axis(baxter7: mik.Robot) -> None:
    solver = mik.Solver(baxter7, config_at(baxter7))
    frame = random_frames(baxter7, 1, seed=4)[0]
    r = solver.solve(frame[:3, 3], direction=frame[:3, :3] @ baxter7.tool_axis, seed=0)
    assert r.reached
    # Five constraints on seven joints: the answer need not be the frame's own rotation.
    assert r.angle_error <= solver.config.orientation_tolerance


def test_solve_sequence_of_poses_reaches_each(baxter7: mik.Robot) -> None:
    solver = mik.Solver(baxter7, config_at(baxter7))
    frames = random_frames(baxter7, 5, seed=6)
    results = solver.solve_sequence(frames, seed=2)
    assert [r.reached for r in results] == [True] * 5
    assert all(r.oriented for r in results)


def test_function_arm_returning_frames_solves_poses_like_the_kdl_arm_bit_for_bit(baxter7: mik.Robot) -> None:
    wrapped = mik.Robot.from_function(baxter7.fk_pose, baxter7.lower, baxter7.upper, rest=baxter7.rest,
                                      origin=baxter7.origin, reach=baxter7.reach, returns="pose")
    config = config_at(baxter7)  # the same config for both: for_robot differs between arm kinds
    a, b = mik.Solver(baxter7, config), mik.Solver(wrapped, config)
    for i, frame in enumerate(random_frames(baxter7, 3, seed=7)):
        ra, rb = a.solve(frame, seed=i), b.solve(frame, seed=i)
        np.testing.assert_array_equal(ra.q, rb.q)
        assert ra.fk_evaluations == rb.fk_evaluations
        assert ra.angle_error == rb.angle_error and ra.error == rb.error


def test_position_targets_are_not_oriented_and_have_no_angle_error(baxter_robot: mik.Robot) -> None:
    solver = mik.Solver(baxter_robot, config_at(baxter_robot))
    r = solver.solve(baxter_robot.fk(baxter_robot.rest + 0.1), seed=0)
    assert not r.oriented and r.angle_error == 0.0
    np.testing.assert_array_equal(r.rotation, np.eye(3))


def not_a_rotation() -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] *= 2.0
    return m


def with_nan() -> np.ndarray:
    m = np.eye(4)
    m[0, 3] = np.nan
    return m


@pytest.mark.parametrize(("target", "kwargs", "named"), [
    (not_a_rotation(), {}, "target"),
    (with_nan(), {}, "target"),
    (np.eye(4)[:3], {}, "target"),
    (np.array([0.5, 0.2, 0.3]), {"direction": np.zeros(3)}, "direction"),
    (np.array([0.5, 0.2, 0.3]), {"direction": [0.0, np.nan, 1.0]}, "direction"),
    (np.array([0.5, 0.2, 0.3]), {"direction": [0.0, 1.0]}, "direction"),
    (np.eye(4), {"direction": [0.0, 0.0, 1.0]}, "direction"),
])
def test_bad_pose_input_raises_value_error_naming_the_argument(baxter7, target, kwargs, named) -> None:
    solver = mik.Solver(baxter7, config_at(baxter7))
    with pytest.raises(ValueError, match=named):
        solver.solve(target, **kwargs)


def test_bad_rows_of_pose_arrays_are_named(baxter7: mik.Robot) -> None:
    solver = mik.Solver(baxter7, config_at(baxter7))
    frames = random_frames(baxter7, 3, seed=8)
    frames[2, :3, :3] *= -1.0  # det -1: a reflection
    with pytest.raises(ValueError, match=r"targets\[2\]"):
        solver.solve_many(frames)
    with pytest.raises(ValueError, match="directions"):
        solver.solve_many(frames[:, :3, 3], directions=np.ones((2, 3)))


def test_arms_without_frames_refuse_oriented_targets_by_name(planar_robot: mik.Robot) -> None:
    solver = mik.Solver(planar_robot, mik.SolverConfig.for_robot(planar_robot))
    with pytest.raises(ValueError, match="planar"):
        solver.solve([0.5, 0.2, 0.0], direction=[0.0, 0.0, 1.0])
    arm = mik.Robot.from_function(lambda q: np.array([q[0], q[1], 0.3]), [-1, -1], [1, 1], origin=[0, 0, 0], reach=2.0)
    with pytest.raises(ValueError, match="no tip frame"):
        mik.Solver(arm, mik.SolverConfig.for_robot(arm)).solve(np.eye(4))


@pytest.mark.parametrize("name", ["broyden", "least_squares", "cmaes"])
def test_peers_reach_a_pose_and_report_its_angle(baxter7: mik.Robot, name: str) -> None:
    pytest.importorskip("scipy" if name == "least_squares" else ("cmaes" if name == "cmaes" else "numpy"))
    frame = baxter7.fk_pose(baxter7.rest + 0.05)  # near the start: every peer gets there
    r = peers.PEERS[name](baxter7, frame, 1e-3, seed=0, max_evaluations=5000)
    assert r.reached
    end = baxter7.fk_pose(r.q)
    assert np.linalg.norm(end[:3, 3] - frame[:3, 3]) <= 1e-3
    assert r.angle_error == pytest.approx(np.linalg.norm(mik.rotation_error(end[:3, :3], frame[:3, :3])), abs=1e-12)
    assert r.angle_error <= peers.ORIENTATION_TOLERANCE


def test_peers_refuse_a_pose_with_a_direction(baxter7: mik.Robot) -> None:
    with pytest.raises(ValueError, match="direction"):
        peers.broyden_solve(baxter7, np.eye(4), 1e-3, direction=[0, 0, 1])


def test_random_reachable_poses_are_the_frames_of_random_reachables_draws(baxter7: mik.Robot) -> None:
    frames = mik.targets.random_reachable_poses(baxter7, 5, seed=3)
    assert frames.shape == (5, 4, 4)
    np.testing.assert_array_equal(frames[:, :3, 3], mik.targets.random_reachable(baxter7, 5, seed=3))
    for f in frames:
        mik.check_pose(f)  # a proper rigid transform
    assert mik.targets.random_reachable_poses(baxter7, 0).shape == (0, 4, 4)
