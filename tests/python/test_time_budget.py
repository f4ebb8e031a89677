"""max_seconds holds to within one FK call on a slow arm (issue 21, item 3): the clock used
to be read every 128 FK calls, so a 50 ms fk with max_seconds = 0.2 ran 6.4 s.

The bound is counted in FK calls, not timed: each call sleeps `_CALL` seconds, so a solve
that stops within one call of its budget makes at most budget / _CALL + 2 calls (the +2:
the call that crosses the budget and the rest pose's observation)."""

from __future__ import annotations

import time

import pytest

import marl_ik_cpp as mik

_CALL = 0.01  # [s] per fk call
_BUDGET = 0.1  # [s]


def _slow_planar() -> mik.Robot:
    planar = mik.Robot.planar(n_joints=3)

    def slow_fk(q):
        time.sleep(_CALL)
        return planar.fk(q)

    return mik.Robot.from_function(slow_fk, planar.lower, planar.upper, dims=2, origin=[0, 0, 0], reach=1.0)


@pytest.mark.parametrize("mode", ["paper", "precise"])
def test_max_seconds_stops_a_slow_fk_within_one_call(mode):
    arm = _slow_planar()
    config = mik.SolverConfig.for_robot(arm).replace(max_seconds=_BUDGET, mode=mode, target_radius=1e-6)
    result = mik.Solver(arm, config).solve([0.31, -0.52], seed=0)
    assert result.status == mik.Status.time_limit
    assert result.fk_evaluations <= _BUDGET / _CALL + 2, result.fk_evaluations


def test_max_seconds_stops_a_slow_sequence_within_one_call():
    arm = _slow_planar()
    config = mik.SolverConfig.for_robot(arm).replace(max_seconds=_BUDGET, target_radius=1e-6)
    (result,) = mik.Solver(arm, config).solve_sequence([[0.31, -0.52]], seed=0)
    assert result.status == mik.Status.time_limit
    assert result.fk_evaluations <= _BUDGET / _CALL + 2, result.fk_evaluations
