"""Every size the user controls is checked against a documented cap before anything is
allocated, with an error naming the argument (issue 21, item 4). The solver file's cap is
in test_solver_file.py, memory_capacity's in test_config.py."""

from __future__ import annotations

import math

import pytest
from _cli import cli

import marl_ik_cpp as mik
from marl_ik_cpp import experiment as co


def _function_arm(n: int) -> mik.Robot:
    return mik.Robot.from_function(lambda q: [0.0, 0.0, 0.0], [-1.0] * n, [1.0] * n, origin=[0, 0, 0], reach=1.0)


def test_a_function_arm_of_more_than_1024_joints_is_refused_naming_n_joints():
    # 5,000 joints were a MemoryError (std::bad_alloc) naming nothing.
    with pytest.raises(ValueError, match=r"^n_joints \(the size of lower and upper\) must be <= 1024 \(FunctionModel::kMaxJoints\), got 5000$"):
        _function_arm(5000)


def test_learners_beyond_the_cap_are_refused_before_they_are_allocated_naming_the_joints():
    # 1,000 joints allocated 1.2 GB per solve.
    arm = _function_arm(1000)
    with pytest.raises(ValueError, match=r"the learners of robot '<lambda>' would take \d+ bytes per solve \(1000 "
                                         r"unlocked joints x \d+ features .* more than the 1073741824 allowed"):
        mik.Solver(arm, mik.SolverConfig.for_robot(arm))


@pytest.mark.parametrize("spacing, message", [
    (0.0, r"spacings must be finite and > 0 \[m\], got 0.0"),
    (math.nan, r"spacings must be finite and > 0 \[m\], got nan"),
    (-0.01, r"spacings must be finite and > 0 \[m\], got -0.01"),
    (1e-9, r"spacings: 1e-09 m gives 4.95e\+08 targets on a 0.495 m path, more than the 100000 allowed"),
])
def test_trajectory_refuses_a_spacing_without_a_finite_bounded_path_before_it_runs(spacing, message):
    # 1e-9 asked for 495 M targets (killed at 23.9 GB), 0 a ZeroDivisionError, nan named nothing.
    with pytest.raises(ValueError, match=message):
        co.trajectory("planar", shapes=("line",), spacings=(0.02, spacing))


@pytest.mark.parametrize("text", ["1e-9", "0", "nan"])
def test_experiment_trajectory_spacings_error_names_the_flag_and_exits_2(tmp_path, text):
    r = cli("experiment", "trajectory", "--robot", "planar", "--spacings", text, "--out", tmp_path, "--quiet")
    assert r.returncode == 2, r.stdout + r.stderr
    assert "error: spacings" in r.stderr and "Traceback" not in r.stderr, r.stderr
    assert list(tmp_path.iterdir()) == []


def test_solve_sequence_keeps_the_last_memory_capacity_solved_targets_only():
    # The solved-targets list grew by one entry per target reached, without bound.
    arm = mik.Robot.planar(n_joints=3)
    solver = mik.Solver(arm, mik.SolverConfig.for_robot(arm).replace(target_radius=0.001, memory_capacity=3))
    targets = [[0.5, 0.3], [0.4, 0.4], [0.3, 0.5], [0.2, 0.6], [0.5, -0.3], [0.6, 0.1]]
    rows = solver.solve_sequence(targets, seed=0)
    reached = [t for t, r in zip(targets, rows) if r.reached]
    assert len(reached) > 3
    assert solver.solved_targets[:, :2].tolist() == reached[-3:]
