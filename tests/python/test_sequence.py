"""Learning carried over: Solver.solve_sequence solves targets in order as one arm would."""

import numpy as np
import pytest

import marl_ik_cpp as mik


def _circle(robot, n, spacing):
    centre = robot.fk([0.0, -0.3, 0.0, 1.2, 0.0, 0.8, 0.0])
    t = 2 * np.pi * np.arange(n) / n
    radius = n * spacing / (2 * np.pi)
    return np.stack([np.full(n, centre[0]), centre[1] + radius * np.cos(t), centre[2] + radius * np.sin(t)], 1)


def test_a_path_five_millimetres_apart_costs_a_few_samples_per_target():
    baxter = mik.Robot.baxter_left_arm()
    solver = mik.Solver(baxter, mik.SolverConfig.for_robot(baxter))
    results = solver.solve_sequence(_circle(baxter, 30, 0.005), seed=0)
    assert len(results) == 30 and all(r.reached for r in results)
    assert np.median([r.fk_evaluations for r in results[10:]]) <= 5  # measured: 0 or 1
    assert solver.solved_targets.shape == (30, 3)


def test_random_targets_get_cheaper_as_the_memory_fills():
    arm = mik.Robot.planar(n_joints=6, length=1.0)
    targets = mik.targets.random_reachable(arm, 60, seed=4)
    results = mik.Solver(arm, mik.SolverConfig.for_robot(arm)).solve_sequence(targets, seed=0)
    first, last = [r.fk_evaluations for r in results[:10]], [r.fk_evaluations for r in results[-20:]]
    assert sum(r.reached for r in results) == 60
    assert np.median(last) < np.median(first) / 4


def test_forget_and_a_fresh_solver_give_the_same_sequence():
    arm = mik.Robot.planar(n_joints=6, length=1.0)
    targets = mik.targets.random_reachable(arm, 5, seed=9)
    solver = mik.Solver(arm, mik.SolverConfig.for_robot(arm))
    first = solver.solve_sequence(targets, seed=3)
    solver.forget()
    assert solver.solved_targets.shape == (0, 3)
    again = solver.solve_sequence(targets, seed=3)
    fresh = mik.Solver(arm, mik.SolverConfig.for_robot(arm)).solve_sequence(targets, seed=3)
    for a, b, c in zip(first, again, fresh):
        assert np.array_equal(a.q, b.q) and np.array_equal(a.q, c.q)


def test_bad_rows_are_named():
    arm = mik.Robot.planar()
    with pytest.raises(ValueError, match=r"targets\[1\]\[0\] must be finite"):
        mik.Solver(arm).solve_sequence([[0.5, 0.1], [np.nan, 0.0]])
