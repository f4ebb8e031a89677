"""Property tests: random configs and targets either raise a documented error or
give a finite result. They never crash, hang or return NaN."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import marl_ik_cpp as mik

PLANAR = mik.Robot.planar(n_joints=3, length=1.0)
BAXTER = mik.Robot.baxter_left_arm()

floats = st.floats(allow_nan=True, allow_infinity=True, width=64)
small_budget = dict(episodes=st.integers(-2, 4), steps=st.integers(-2, 30))

hostile_fields = {
    "tilings": st.integers(-1, 6),
    "tiles": st.tuples(st.integers(-1, 12), st.integers(-1, 12), st.integers(-1, 12)),
    "alpha": floats,
    "epsilon": floats,
    "lambda_": floats,
    "gamma": floats,
    "trace_mode": st.sampled_from(list(mik.TraceMode.__members__.values())),
    "offsets": st.sampled_from(list(mik.OffsetMode.__members__.values())),
    "actions": st.lists(floats, min_size=0, max_size=6),
    "target_radius": floats,
    **small_budget,
}

targets = st.lists(floats, min_size=0, max_size=4)

unit = st.floats(0.0, 1.0)


def valid_fields(*, tilings: int, tiles: tuple[int, int, int], actions: int, episodes: int, steps: int) -> dict:
    """Strategies of valid config fields, up to the given tilings, tiles, actions and budget."""
    return {
        "tilings": st.integers(1, tilings),
        "tiles": st.tuples(*(st.integers(1, n) for n in tiles)),
        "alpha": st.floats(1e-6, 1.0),
        "epsilon": unit,
        "lambda_": unit,
        "gamma": unit,
        "trace_mode": st.sampled_from(list(mik.TraceMode.__members__.values())),
        "offsets": st.sampled_from(list(mik.OffsetMode.__members__.values())),
        "actions": st.lists(st.floats(-1.0, 1.0), min_size=1, max_size=actions, unique=True),
        "target_radius": st.floats(1e-4, 0.5),
        "episodes": st.integers(1, episodes),
        "steps": st.integers(1, steps),
    }


valid_configs = st.fixed_dictionaries(
    {
        **valid_fields(tilings=8, tiles=(40, 24, 20), actions=7, episodes=6, steps=40),
        "greedy_after": st.integers(1, 4),
        "reward_guided": st.booleans(),
    }
)


def _check_finite(result: mik.SolveResult) -> None:
    assert isinstance(result.status, mik.Status)
    assert math.isfinite(result.error) and result.error >= 0.0
    assert np.all(np.isfinite(result.q)) and np.all(np.isfinite(result.position))
    assert result.episodes >= 0 and result.actions >= 0
    history = result.history
    assert len(history) == result.episodes
    for field in ("accumulated_reward", "best_reward", "epsilon"):
        assert np.all(np.isfinite(history[field])), field


# The fields of a valid config within the hostile strategy's small budget: a case draws
# one of these, then spoils a set of its fields (empty in about half the cases) with
# hostile values, so that both outcomes occur.
small_valid = st.fixed_dictionaries(valid_fields(tilings=6, tiles=(12, 12, 12), actions=6, episodes=4, steps=30))


@st.composite
def hostile_or_valid_cases(draw: st.DrawFn) -> tuple[dict, list[float], mik.Robot]:
    """A robot, config fields and a target: valid, or with some fields or the target hostile."""
    robot = draw(st.sampled_from([PLANAR, BAXTER]))
    fields = draw(small_valid)
    spoiled = draw(st.one_of(st.just(0), st.integers(1, 2 ** len(hostile_fields) - 1)))  # a bit a field
    for bit, name in enumerate(sorted(hostile_fields)):
        if spoiled >> bit & 1:
            fields[name] = draw(hostile_fields[name])
    xyz = st.floats(-2.0, 2.0)
    valid_target = st.tuples(xyz, xyz).map(list) if robot is PLANAR else st.lists(xyz, min_size=3, max_size=3)
    target = draw(st.one_of(valid_target, targets))
    return fields, target, robot


def test_random_config_and_target_raise_value_error_or_give_finite_result() -> None:
    outcomes = {"value_error": 0, "finite_result": 0}

    @settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(case=hostile_or_valid_cases(), seed=st.integers(0, 2**64 - 1))
    def check(case: tuple[dict, list[float], mik.Robot], seed: int) -> None:
        fields, target, robot = case
        try:
            config = mik.SolverConfig(**fields)
            solver = mik.Solver(robot, config)
            result = solver.solve(target, seed=seed)
        except ValueError as e:
            assert str(e), "a ValueError must say what is wrong"
            event("ValueError")
            outcomes["value_error"] += 1
            return
        _check_finite(result)
        assert result.reached == (result.error <= config.target_radius)
        event("finite result")
        outcomes["finite_result"] += 1

    check()
    # Both halves of the name run. Measured over five runs of 150 examples (pytest -s -k
    # random_config_and_target, printing `outcomes`): 33 to 47 finite results, the rest
    # ValueErrors (hostile fields alone got none of 600 examples past the ValueError, issue 22).
    assert outcomes["value_error"] >= 1 and outcomes["finite_result"] >= 1, outcomes


@settings(max_examples=100, deadline=None)
@given(fields=valid_configs, robot=st.sampled_from([PLANAR, BAXTER]), seed=st.integers(0, 2**64 - 1),
       q_fraction=st.floats(0.0, 1.0))
def test_valid_random_config_on_a_reachable_target_gives_a_finite_result(
    fields: dict, robot: mik.Robot, seed: int, q_fraction: float
) -> None:
    config = mik.SolverConfig(**fields)
    target = robot.fk(robot.lower + q_fraction * (robot.upper - robot.lower))
    result = mik.Solver(robot, config).solve(target, seed=seed)
    _check_finite(result)
    assert result.status != mik.Status.out_of_reach
    assert result.reached == (result.error <= config.target_radius)


@settings(max_examples=60, deadline=None)
@given(
    rows=st.lists(st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3), min_size=0, max_size=5),
    seed=st.integers(0, 2**32),
    threads=st.integers(0, 3),
)
def test_solve_many_of_random_targets_gives_finite_results_equal_to_solve(
    rows: list[list[float]], seed: int, threads: int
) -> None:
    solver = mik.Solver(BAXTER, mik.SolverConfig.paper_baxter().replace(episodes=2, steps=20))
    results = solver.solve_many(np.array(rows, dtype=float).reshape(-1, 3), seed=seed, threads=threads)
    assert len(results) == len(rows)
    for i, result in enumerate(results):
        _check_finite(result)
        again = solver.solve(rows[i], seed=seed + i)
        assert np.array_equal(again.q, result.q)


@settings(max_examples=100, deadline=None)
@given(q=st.lists(floats, min_size=0, max_size=9))
def test_fk_of_any_vector_raises_value_error_or_is_finite(q: list[float]) -> None:
    try:
        p = BAXTER.fk(q)
    except ValueError as e:
        assert "q" in str(e)
        return
    assert p.shape == (3,) and np.all(np.isfinite(p))


@pytest.mark.parametrize("robot", [PLANAR, BAXTER], ids=["planar", "baxter"])
def test_extreme_step_size_with_accumulating_traces_never_returns_nan(robot: mik.Robot) -> None:
    config = mik.SolverConfig.paper_baxter() if robot is BAXTER else mik.SolverConfig.paper_planar()
    config = config.replace(alpha=1.0, lambda_=1.0, trace_mode=mik.TraceMode.accumulating, episodes=40,
                            divergence_limit=1e300)
    target = robot.fk(np.clip(robot.rest + 0.7, robot.lower, robot.upper))
    for seed in range(3):
        _check_finite(mik.Solver(robot, config).solve(target, seed=seed))
