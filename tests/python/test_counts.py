"""Every FK call the solver makes for itself is counted (issue 17, item 2): per solve in
SolveResult.fk_evaluations, for set-up in Solver.setup_evaluations and
Robot.setup_evaluations. A KDL arm and a continuum arm are wrapped in a counting
Robot.from_function, and every count is checked against the calls the wrapper saw."""

from __future__ import annotations

import numpy as np
import pytest

import marl_ik_cpp as mik


class Counter:
    """An fk that counts its calls: the arm's own FK, as a camera would see it."""

    def __init__(self, robot: mik.Robot) -> None:
        self.robot, self.calls = robot, 0

    def __call__(self, q):
        self.calls += 1
        return self.robot.fk(q)


def counting(robot: mik.Robot, *, bounds: bool = True) -> tuple[mik.Robot, Counter]:
    """The robot behind a counting function, with its origin and reach given (bounds) or
    left for the robot to estimate."""
    counter = Counter(robot)
    extra = dict(origin=robot.origin, reach=robot.reach) if bounds else {}
    wrapped = mik.Robot.from_function(counter, robot.lower, robot.upper, rest=robot.rest, names=robot.joint_names,
                                      **extra)
    locked = [name for name, lock in zip(robot.joint_names, robot.locked) if lock]
    return (wrapped.with_locked(locked) if locked else wrapped), counter


ARMS = {"baxter": mik.Robot.baxter_left_arm, "continuum_3x40": lambda: mik.Robot.continuum_preset("3x40")}


@pytest.fixture(params=sorted(ARMS))
def arm(request) -> mik.Robot:
    return ARMS[request.param]()


def test_a_robot_counts_the_calls_that_estimated_its_reach(arm: mik.Robot) -> None:
    wrapped, counter = counting(arm, bounds=False)
    assert wrapped.reach_estimated
    assert wrapped.setup_evaluations == counter.calls == 1025  # the rest pose and 1024 samples
    given, counter = counting(arm)
    assert given.setup_evaluations == counter.calls == 0


def test_a_solver_counts_the_calls_of_its_estimated_ranges(arm: mik.Robot) -> None:
    wrapped, counter = counting(arm)
    paper = mik.SolverConfig.for_robot(arm).replace(ranges="estimate")  # 8 mm: the learners run
    solver = mik.Solver(wrapped, paper)
    assert solver.setup_evaluations == counter.calls == 4097
    # At 1 mm no learner runs, so no ranges are estimated and set-up observes nothing.
    counter.calls = 0
    precise = mik.Solver(wrapped, paper.replace(target_radius=0.001))
    assert precise.setup_evaluations == counter.calls == 0
    # Nor with mode = "precise" at the paper's 8 mm: that mode runs no learner either.
    named = mik.Solver(wrapped, paper.replace(mode="precise"))
    assert named.setup_evaluations == counter.calls == 0


@pytest.mark.parametrize("fields", [dict(target_radius=0.008, episodes=30), dict(target_radius=0.001),
                                    dict(target_radius=0.0001), dict(target_radius=0.001, precise_learners=True)],
                         ids=["paper", "1mm", "0.1mm", "1mm-learners"])
def test_every_solve_counts_each_call_it_makes(arm: mik.Robot, fields: dict) -> None:
    wrapped, counter = counting(arm)
    solver = mik.Solver(wrapped, mik.SolverConfig.for_robot(arm).replace(**fields))
    for i, target in enumerate(mik.targets.random_reachable(arm, 4, seed=8)):
        before = counter.calls
        res = solver.solve(target, seed=i)
        assert res.fk_evaluations == counter.calls - before > 0
    before = counter.calls
    many = solver.solve_many(mik.targets.random_reachable(arm, 4, seed=9), seed=0)
    assert sum(r.fk_evaluations for r in many) == counter.calls - before


@pytest.mark.parametrize("surrogate", [True, False], ids=["surrogate", "memory"])
def test_a_sequence_counts_each_call_to_the_target_it_served(arm: mik.Robot, surrogate: bool) -> None:
    wrapped, counter = counting(arm)
    solver = mik.Solver(wrapped, mik.SolverConfig.for_robot(arm).replace(target_radius=0.001, surrogate=surrogate))
    targets = mik.targets.random_reachable(arm, 12, seed=10)
    for i, target in enumerate(targets):
        before = counter.calls
        res = solver.solve_sequence(target[None, :], seed=i)[0]
        assert res.fk_evaluations == counter.calls - before >= 1  # never reached without an observation
    before = counter.calls
    rows = solver.solve_sequence(targets, seed=0)  # the same targets again, from experience
    assert sum(r.fk_evaluations for r in rows) == counter.calls - before
    assert all(r.fk_evaluations >= 1 for r in rows)


def test_the_wrapped_arm_solves_as_the_arm_itself(arm: mik.Robot) -> None:
    wrapped, _ = counting(arm)
    cfg = mik.SolverConfig.for_robot(arm).replace(target_radius=0.001)
    targets = mik.targets.random_reachable(arm, 3, seed=11)
    for a, b in zip(mik.Solver(wrapped, cfg).solve_many(targets, seed=1), mik.Solver(arm, cfg).solve_many(targets, seed=1)):
        assert (a.fk_evaluations, a.error, a.joint_travel) == (b.fk_evaluations, b.error, b.joint_travel)
        assert np.array_equal(a.q, b.q)
