"""Ctrl-C and time budgets: long solves stop promptly and leave no thread behind."""

from __future__ import annotations

import textwrap

import pytest
from conftest import interrupt_child

import marl_ik_cpp as mik

# A solve that would run for many seconds: a huge budget and a goal radius (1e-12 m) that
# the paper's learner never hits (refine_below = 0: not the precise pipeline, whose finish
# would), for a reachable target (an unreachable one is refused before learning).
_CHILD = textwrap.dedent(
    """
    import signal, sys, threading, time
    import numpy as np
    import marl_ik_cpp as mik
    signal.signal(signal.SIGINT, signal.default_int_handler)  # also when started in the background
    solver = mik.Solver(mik.Robot.baxter_left_arm(),
                        mik.SolverConfig.paper_baxter().replace(episodes=1_000_000, target_radius=1e-12, refine_below=0.0))
    print("solving", flush=True)
    try:
        if sys.argv[1] == "many":
            solver.solve_many(np.tile([0.6, 0.5, 0.2], (8, 1)), seed=0, threads=2)
        else:
            solver.solve([0.6, 0.5, 0.2], seed=0)
    except KeyboardInterrupt:
        print(f"interrupted {time.perf_counter():.6f} threads {threading.active_count()}", flush=True)
        sys.exit(0)
    print("finished without interrupt", flush=True)
    sys.exit(1)
    """
)


@pytest.mark.parametrize("call", ["one", "many"])
def test_ctrl_c_stops_a_long_solve_within_half_a_second(call: str) -> None:
    # 0.5 s: well inside the solve, which would take minutes
    assert interrupt_child(_CHILD, call, after=0.5) < 0.5


def test_max_seconds_ends_the_solve_with_time_limit_status() -> None:
    config = mik.SolverConfig.paper_baxter().replace(episodes=1_000_000, target_radius=1e-12, refine_below=0.0,
                                                        max_seconds=0.05)
    result = mik.Solver(mik.Robot.baxter_left_arm(), config).solve([0.6, 0.5, 0.2], seed=0)
    assert result.status == mik.Status.time_limit
    assert result.episodes < 1_000_000
    assert result.seconds >= 0.05


def test_target_beyond_reach_reports_out_of_reach_with_distance() -> None:
    arm = mik.Robot.planar(n_joints=6, length=1.0)
    result = mik.Solver(arm, mik.SolverConfig.paper_planar().replace(episodes=5)).solve([1.5, 0.0], seed=0)
    assert result.status == mik.Status.out_of_reach
    assert result.target_distance == pytest.approx(1.5)
    assert result.reach == pytest.approx(1.0)
    assert result.error >= 0.5 - 1e-9
