"""Tests of marl_ik_cpp.Solver: reaching planar and Baxter targets, determinism,
solve_many against sequential solves, the episode history, safety, the GIL and
every input check. Mirrors tests/cpp/test_solver.cpp."""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import marl_ik_cpp as mik
from marl_ik_cpp.targets import random_reachable

HISTORY_FIELDS = ("accumulated_reward", "best_reward", "steps", "epsilon", "reached_goal", "attempt")
SIXTEEN_MB = 16 * 1024 * 1024

# Joint vectors inside the limits whose tips are test targets.
PLANAR_Q = (
    [0.3, -0.4, 0.5, 0.2, -0.3, 0.4],
    [0.8, 0.3, 0.2, -0.4, 0.6, 0.1],
    [-0.5, 0.4, 0.4, 0.3, 0.2, 0.1],
)
BAXTER_Q = [0.3, -0.3, 0.2, 1.0, -0.2, 0.9, 0.0]


def assert_same_history(a: np.ndarray, b: np.ndarray) -> None:
    assert a.dtype == b.dtype
    assert a.shape == b.shape
    for field in HISTORY_FIELDS:
        assert np.array_equal(a[field], b[field]), field


def assert_identical(a: mik.SolveResult, b: mik.SolveResult) -> None:
    """Bit-identical results: every field and the whole history."""
    assert a.status == b.status
    assert np.array_equal(a.q, b.q)
    assert np.array_equal(a.position, b.position)
    assert np.array_equal(a.target, b.target)
    assert a.error == b.error
    assert a.reached == b.reached
    assert a.episodes == b.episodes
    assert a.actions == b.actions
    assert a.fk_evaluations == b.fk_evaluations
    assert a.goal_hits == b.goal_hits
    assert_same_history(a.history, b.history)


def assert_within_limits(robot: mik.Robot, q: np.ndarray) -> None:
    assert q.shape == (robot.n_joints,)
    assert np.all(np.isfinite(q))
    assert np.all(q >= robot.lower)
    assert np.all(q <= robot.upper)


@pytest.fixture(scope="module")
def baxter_targets(baxter_robot: mik.Robot) -> np.ndarray:
    return random_reachable(baxter_robot, 3, seed=0)


@pytest.fixture(scope="module")
def baxter_results(baxter_solver: mik.Solver, baxter_targets: np.ndarray) -> list[mik.SolveResult]:
    return baxter_solver.solve_many(baxter_targets, seed=0, threads=2)


# --- construction -------------------------------------------------------------------------


def test_solver_keeps_robot_and_a_copy_of_the_config(planar_robot: mik.Robot) -> None:
    config = mik.SolverConfig(episodes=50)
    solver = mik.Solver(planar_robot, config)
    config.episodes = 7  # the solver took a copy
    assert solver.config.episodes == 50
    assert solver.robot.name == "planar-6"
    assert solver.robot.n_joints == 6


def test_solver_config_defaults_to_paper_planar(planar_robot: mik.Robot) -> None:
    assert mik.Solver(planar_robot).config.to_dict() == mik.SolverConfig.paper_planar().to_dict()


def test_modifying_solver_config_does_not_change_the_solver(planar_robot: mik.Robot) -> None:
    solver = mik.Solver(planar_robot, mik.SolverConfig.paper_planar())
    view = solver.config
    view.episodes = 1
    assert solver.config.episodes == 300


def test_solver_repr_names_robot_agents_and_features(planar_solver: mik.Solver, baxter_solver: mik.Solver) -> None:
    assert repr(planar_solver) == "Solver(robot='planar-6', n_agents=6, features=3936)"
    assert repr(baxter_solver) == f"Solver(robot='baxter_left_arm', n_agents=6, features={4 * 31 * 6 * 21})"


def test_baxter_learner_fits_in_sixteen_megabytes(baxter_solver: mik.Solver) -> None:
    weights = baxter_solver.tile_coder.n_features * len(baxter_solver.config.actions) * baxter_solver.robot.n_active
    assert baxter_solver.learner_bytes >= weights * 8
    assert baxter_solver.learner_bytes <= SIXTEEN_MB


def test_status_enum_names() -> None:
    assert list(mik.Status.__members__) == [
        "converged", "reached", "not_reached", "diverged", "out_of_reach", "time_limit", "interrupted"]
    for name, status in mik.Status.__members__.items():
        assert status.name == name
        assert mik._core.status_name(status) == name
    assert mik.Status.converged != mik.Status.diverged


def test_solver_config_must_be_a_solver_config(planar_robot: mik.Robot) -> None:
    with pytest.raises(TypeError):
        mik.Solver(planar_robot, {"alpha": 0.1})  # type: ignore[arg-type]


# --- reaching -----------------------------------------------------------------------------------


def test_planar_target_is_reached_with_the_paper_preset(planar_solver: mik.Solver) -> None:
    robot = planar_solver.robot
    target = robot.fk(PLANAR_Q[0])
    res = planar_solver.solve(target, seed=1)
    assert res.status == mik.Status.converged
    assert res.reached
    assert res.error <= 0.008
    assert_within_limits(robot, res.q)
    np.testing.assert_allclose(res.position, robot.fk(res.q), rtol=0, atol=1e-12)
    assert np.array_equal(res.target, target)
    assert res.error == pytest.approx(float(np.linalg.norm(res.position - target)), rel=1e-15, abs=1e-18)
    assert res.goal_hits >= planar_solver.config.greedy_after + 1
    assert res.fk_evaluations > res.actions
    for array in (res.q, res.position, res.target):
        assert array.dtype == np.float64
    assert res.position.shape == (3,)
    assert "converged" in repr(res)


def test_planar_target_as_xy_and_xyz_gives_identical_results(planar_solver: mik.Solver) -> None:
    target = planar_solver.robot.fk(PLANAR_Q[1])
    assert target[2] == 0.0
    assert_identical(planar_solver.solve(target[:2], seed=3), planar_solver.solve(target, seed=3))
    assert_identical(planar_solver.solve([target[0], target[1]], seed=3), planar_solver.solve(target, seed=3))


def test_rest_pose_inside_the_goal_converges_without_episodes(planar_solver: mik.Solver) -> None:
    robot = planar_solver.robot
    target = robot.fk(robot.rest) + np.array([0.003, 0.002, 0.0])
    res = planar_solver.solve(target, seed=0)
    assert res.status == mik.Status.converged
    assert res.episodes == 0
    assert res.actions == 0
    assert res.history.shape == (0,)
    assert res.history.dtype.names == HISTORY_FIELDS
    assert res.reached
    assert np.array_equal(res.q, robot.rest)
    assert res.error == pytest.approx(math.hypot(0.003, 0.002), abs=1e-12)


def test_tiny_budget_reports_not_reached(planar_robot: mik.Robot) -> None:
    solver = mik.Solver(planar_robot, mik.SolverConfig(episodes=1, steps=1))
    # 0.5 m from the rest tip: out of reach in one action of at most 0.087 rad.
    res = solver.solve([0.5, 0.0], seed=0)
    assert res.status == mik.Status.not_reached
    assert not res.reached
    assert res.episodes == 1
    assert res.actions == 1
    assert res.error > 0.008


def test_runs_every_episode_when_not_stopping_on_convergence(planar_robot: mik.Robot) -> None:
    solver = mik.Solver(planar_robot, mik.SolverConfig(stop_on_convergence=False, episodes=60))
    res = solver.solve(planar_robot.fk(PLANAR_Q[0]), seed=1)
    assert res.episodes == 60
    assert res.history.shape == (60,)
    assert res.status == mik.Status.converged


def test_baxter_random_targets_give_finite_results_with_the_locked_joint_at_rest(
    baxter_solver: mik.Solver, baxter_targets: np.ndarray, baxter_results: list[mik.SolveResult]
) -> None:
    robot = baxter_solver.robot
    assert baxter_targets.shape == (3, 3)
    for target, res in zip(baxter_targets, baxter_results):
        assert res.status != mik.Status.diverged
        assert math.isfinite(res.error)
        assert_within_limits(robot, res.q)
        assert res.q[6] == robot.rest[6]  # left_w2 is locked
        np.testing.assert_allclose(res.position, robot.fk(res.q), rtol=0, atol=1e-12)
        assert np.array_equal(res.target, target)
        assert res.history.shape == (res.episodes,)
        assert res.episodes <= baxter_solver.config.episodes
        # Any progress at all: the best pose is no farther than the rest pose.
        assert res.error <= float(np.linalg.norm(robot.fk(robot.rest) - target))


def test_baxter_reaches_all_three_random_targets(baxter_results: list[mik.SolveResult]) -> None:
    # Measured: 3 of 3, at 7.86, 3.36 and 6.37 mm (>= 2 before; 75 % of 3, the acceptance
    # level of the next test, is 3 too).
    reached = [res.reached for res in baxter_results]
    assert sum(reached) == 3, [repr(res) for res in baxter_results]
    for res in baxter_results:
        assert res.reached == (res.error <= 0.008)


def test_baxter_reaches_at_least_75_percent_of_20_random_targets(
    baxter_robot: mik.Robot, baxter_solver: mik.Solver
) -> None:
    """The documented acceptance (issue 2): >= 75 % of 20 reachable targets within 8 mm."""
    targets = random_reachable(baxter_robot, 20, seed=0)
    results = baxter_solver.solve_many(targets, seed=0, threads=2)
    reached = sum(res.reached for res in results)
    print(f"measured: {reached} of 20 reached")
    assert reached >= 15, [res.status.name for res in results]
    # The regression guard: measured 20 of 20 (pytest tests/python/test_solver.py -k 75_percent -rP).
    assert reached == 20, [res.status.name for res in results]


def test_locked_joint_stays_at_a_custom_rest(baxter_robot: mik.Robot) -> None:
    rest = baxter_robot.rest.copy()
    rest[6] = 1.0
    robot = baxter_robot.with_rest(rest)
    solver = mik.Solver(robot, mik.SolverConfig.paper_baxter().replace(episodes=20))
    res = solver.solve(robot.fk(BAXTER_Q), seed=2)
    assert res.q[6] == 1.0


# --- determinism and threads ---------------------------------------------------------------------


def test_same_seed_gives_bit_identical_results(planar_solver: mik.Solver, baxter_solver: mik.Solver) -> None:
    target = planar_solver.robot.fk(PLANAR_Q[2])
    a, b = planar_solver.solve(target, seed=7), planar_solver.solve(target, seed=7)
    assert np.array_equal(a.q, b.q)
    assert_same_history(a.history, b.history)
    assert_identical(a, b)
    baxter_target = baxter_solver.robot.fk(BAXTER_Q)
    assert_identical(baxter_solver.solve(baxter_target, seed=5), baxter_solver.solve(baxter_target, seed=5))


def test_different_seeds_usually_differ(planar_solver: mik.Solver) -> None:
    target = planar_solver.robot.fk(PLANAR_Q[0])
    base = planar_solver.solve(target, seed=0)
    differ = 0
    for seed in range(1, 6):
        other = planar_solver.solve(target, seed=seed)
        differ += (not np.array_equal(other.q, base.q)) or other.actions != base.actions
    assert differ == 5  # measured: each of the five other seeds gives another solve


def test_solve_many_on_two_threads_equals_sequential_solves_planar(planar_solver: mik.Solver) -> None:
    targets = random_reachable(planar_solver.robot, 6, seed=3)
    seed = 10
    parallel = planar_solver.solve_many(targets, seed=seed, threads=2)
    assert len(parallel) == 6
    for i, res in enumerate(parallel):
        one = planar_solver.solve(targets[i], seed=seed + i)
        assert np.array_equal(res.q, one.q), i
        assert res.error == one.error, i
        assert res.episodes == one.episodes, i
        assert res.actions == one.actions, i
        assert_identical(res, one)
    for a, b in zip(parallel, planar_solver.solve_many(targets, seed=seed, threads=1)):
        assert_identical(a, b)


def test_solve_many_on_two_threads_equals_sequential_solves_baxter(
    baxter_solver: mik.Solver, baxter_targets: np.ndarray, baxter_results: list[mik.SolveResult]
) -> None:
    assert len(baxter_results) == 3
    for i, res in enumerate(baxter_results):
        one = baxter_solver.solve(baxter_targets[i], seed=0 + i)
        assert np.array_equal(res.q, one.q), i
        assert res.error == one.error, i
        assert res.episodes == one.episodes, i
        assert res.actions == one.actions, i
        assert_identical(res, one)


def test_solve_many_accepts_two_columns_for_a_planar_arm(planar_solver: mik.Solver) -> None:
    targets = random_reachable(planar_solver.robot, 2, seed=1)[:, :2]
    results = planar_solver.solve_many(targets, seed=4, threads=0)
    assert len(results) == 2
    for i, res in enumerate(results):
        assert_identical(res, planar_solver.solve(targets[i], seed=4 + i))


def test_solve_many_of_no_targets_is_empty(planar_solver: mik.Solver) -> None:
    assert planar_solver.solve_many(np.empty((0, 3)), seed=0, threads=2) == []


def test_solve_releases_the_gil(baxter_robot: mik.Robot) -> None:
    """A Python thread keeps running while a long solve is in C++."""
    solver = mik.Solver(baxter_robot, mik.SolverConfig.paper_baxter().replace(stop_on_convergence=False))
    target = baxter_robot.fk(BAXTER_Q)
    ticks: list[float] = []
    stop = threading.Event()

    def tick() -> None:
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.0005)

    ticker = threading.Thread(target=tick)
    ticker.start()
    try:
        t0 = time.perf_counter()
        res = solver.solve(target, seed=1)
        t1 = time.perf_counter()
    finally:
        stop.set()
        ticker.join()
    assert res.episodes == 300
    assert t1 - t0 > 0.02, "the solve is too short to tell"
    # While the GIL is held no Python thread can run; ticks in the middle half of the solve prove it was released.
    middle = [t for t in ticks if t0 + 0.25 * (t1 - t0) < t < t0 + 0.75 * (t1 - t0)]
    assert middle, f"no Python tick during a {t1 - t0:.3f} s solve"


def test_two_python_threads_solving_concurrently_match_sequential_solves(
    baxter_solver: mik.Solver, baxter_targets: np.ndarray
) -> None:
    results: list[mik.SolveResult | None] = [None, None]

    def work(i: int) -> None:
        results[i] = baxter_solver.solve(baxter_targets[i], seed=100 + i)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=60)
        assert not t.is_alive()
    for i, res in enumerate(results):
        assert res is not None
        assert_identical(res, baxter_solver.solve(baxter_targets[i], seed=100 + i))


# --- history -------------------------------------------------------------------------------------


def test_history_is_a_structured_array_with_one_record_per_episode(planar_solver: mik.Solver) -> None:
    config = planar_solver.config
    res = planar_solver.solve(planar_solver.robot.fk(PLANAR_Q[1]), seed=2)
    h = res.history
    assert isinstance(h, np.ndarray)
    assert h.dtype.names == HISTORY_FIELDS
    assert h.dtype["accumulated_reward"] == np.float64
    assert h.dtype["best_reward"] == np.float64
    assert h.dtype["epsilon"] == np.float64
    assert np.issubdtype(h.dtype["steps"], np.integer)
    assert h.dtype["reached_goal"] == np.bool_
    assert h.shape == (res.episodes,)
    assert res.episodes > 0
    assert h["epsilon"][0] == config.epsilon
    assert np.all(np.diff(h["best_reward"]) >= 0), "best_reward must be non-decreasing"
    assert np.all(np.diff(h["epsilon"]) <= 0), "epsilon must be non-increasing with reward guidance"
    assert np.all(h["steps"] >= 1)
    assert np.all(h["steps"] <= config.steps)
    assert np.all(h["accumulated_reward"] <= 0)
    assert np.all(h["best_reward"] <= 0)
    assert int(h["steps"].sum()) == res.actions
    assert int(h["reached_goal"].sum()) == res.goal_hits
    # Converged: the last episode was greedy and reached the goal.
    assert res.status == mik.Status.converged
    assert h["epsilon"][-1] == 0.0
    assert bool(h["reached_goal"][-1])


def test_history_is_a_fresh_array_each_time(planar_solver: mik.Solver) -> None:
    res = planar_solver.solve(planar_solver.robot.fk(PLANAR_Q[0]), seed=1)
    h = res.history
    h["steps"][:] = -1
    assert np.all(res.history["steps"] >= 1)


def test_without_reward_guidance_epsilon_stays_constant_until_greedy(planar_robot: mik.Robot) -> None:
    config = mik.SolverConfig(reward_guided=False, episodes=100)
    solver = mik.Solver(planar_robot, config)
    target = planar_robot.fk(PLANAR_Q[0])
    res = solver.solve(target, seed=3)
    assert res.status != mik.Status.diverged
    assert math.isfinite(res.error)
    assert_within_limits(planar_robot, res.q)
    np.testing.assert_allclose(res.position, planar_robot.fk(res.q), rtol=0, atol=1e-12)
    eps = res.history["epsilon"]
    assert eps.shape == (res.episodes,)
    assert set(np.unique(eps).tolist()) <= {config.epsilon, 0.0}
    greedy = np.flatnonzero(eps == 0.0)
    if greedy.size:  # once greedy, greedy to the end; before that, the initial epsilon
        assert np.all(eps[greedy[0]:] == 0.0)
        assert np.all(eps[:greedy[0]] == config.epsilon)
        # greedy starts after greedy_after goal hits
        assert int(res.history["reached_goal"][:greedy[0]].sum()) == config.greedy_after
    assert_identical(res, solver.solve(target, seed=3))


@pytest.mark.parametrize("guided", [True, False], ids=["reward_guided", "unguided"])
def test_history_best_reward_is_the_best_reward_seen_so_far(planar_robot: mik.Robot, guided: bool) -> None:
    solver = mik.Solver(planar_robot, mik.SolverConfig(reward_guided=guided, episodes=100))
    h = solver.solve(planar_robot.fk(PLANAR_Q[0]), seed=3).history
    assert h.size > 0
    assert np.all(np.diff(h["best_reward"]) >= 0), "best_reward must be non-decreasing"
    assert np.all(h["best_reward"] >= h["accumulated_reward"] / h["steps"])
    goal_seen = np.cumsum(h["reached_goal"]) > 0
    assert np.all(h["best_reward"][goal_seen] == 0.0)


# --- safety --------------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1])
def test_accumulating_traces_with_huge_step_size_never_give_nan(baxter_robot: mik.Robot, seed: int) -> None:
    config = mik.SolverConfig.paper_baxter().replace(
        alpha=1.0, lambda_=1.0, trace_mode=mik.TraceMode.accumulating, episodes=50
    )
    solver = mik.Solver(baxter_robot, config)
    res = solver.solve(baxter_robot.fk(BAXTER_Q), seed=seed)
    assert res.status in (mik.Status.diverged, mik.Status.not_reached, mik.Status.reached, mik.Status.converged)
    assert math.isfinite(res.error)
    assert_within_limits(baxter_robot, res.q)
    assert np.all(np.isfinite(res.position))
    assert res.history.shape == (res.episodes,)
    assert np.all(np.isfinite(res.history["accumulated_reward"]))
    assert np.all(np.isfinite(res.history["best_reward"]))
    assert res.error == pytest.approx(float(np.linalg.norm(res.position - res.target)), rel=1e-15, abs=1e-18)


# --- input checks --------------------------------------------------------------------------------


def test_nan_target_names_the_index(planar_solver: mik.Solver, baxter_solver: mik.Solver) -> None:
    with pytest.raises(ValueError, match=r"^target\[1\] must be finite, got nan"):
        baxter_solver.solve([0.5, math.nan, 0.2])
    with pytest.raises(ValueError, match=r"^target\[0\] must be finite, got inf"):
        planar_solver.solve([math.inf, 0.0])


def test_target_of_wrong_size_names_target(planar_solver: mik.Solver, baxter_solver: mik.Solver) -> None:
    with pytest.raises(ValueError, match=r"^target must have size 3, got 2$"):
        baxter_solver.solve([0.5, 0.5])
    with pytest.raises(ValueError, match=r"^target must have size 2 or 3 for a planar arm, got 4$"):
        planar_solver.solve([0.5, 0.5, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"^target must be 1-D"):
        planar_solver.solve(np.zeros((1, 2)))


def test_planar_target_out_of_the_plane_is_rejected(planar_solver: mik.Solver) -> None:
    with pytest.raises(ValueError, match=r"^target\[2\] must be 0 for a planar arm"):
        planar_solver.solve([0.5, 0.2, 0.1])


def test_solve_many_names_the_bad_row(planar_solver: mik.Solver, baxter_solver: mik.Solver) -> None:
    targets = np.array([[0.5, 0.2, 0.0], [0.4, math.nan, 0.0], [0.3, 0.3, 0.0]])
    with pytest.raises(ValueError, match=r"^targets\[1\]\[1\] must be finite"):
        planar_solver.solve_many(targets, seed=0, threads=2)
    targets[1, 1] = 0.1
    targets[2, 2] = 0.4  # out of the plane
    with pytest.raises(ValueError, match=r"^targets\[2\]\[2\] must be 0 for a planar arm"):
        planar_solver.solve_many(targets, seed=0, threads=2)
    with pytest.raises(ValueError, match=r"^targets\[0\] must have size 3, got 4"):
        baxter_solver.solve_many(np.zeros((2, 4)), seed=0, threads=1)


def test_solve_many_needs_a_2d_array(planar_solver: mik.Solver) -> None:
    with pytest.raises(ValueError, match=r"^targets must be 2-D with one target per row, got 1 dimensions"):
        planar_solver.solve_many([0.5, 0.2])


def test_solve_many_rejects_a_negative_thread_count(planar_solver: mik.Solver) -> None:
    with pytest.raises(ValueError, match=r"^threads must be >= 0, got -1"):
        planar_solver.solve_many(np.zeros((1, 2)), seed=0, threads=-1)


def test_seed_and_threads_are_keyword_only(planar_solver: mik.Solver) -> None:
    with pytest.raises(TypeError):
        planar_solver.solve([0.5, 0.2], 1)  # type: ignore[call-arg]
    with pytest.raises(TypeError):
        planar_solver.solve_many(np.zeros((1, 2)), 0, 2)  # type: ignore[call-arg]


def test_solve_many_on_eight_threads_sharing_one_robot_equals_sequential_solves(baxter_robot: mik.Robot) -> None:
    solver = mik.Solver(baxter_robot, mik.SolverConfig.paper_baxter().replace(episodes=30))
    targets = mik.targets.random_reachable(baxter_robot, 16, seed=5)
    parallel = solver.solve_many(targets, seed=100, threads=8)
    for i, result in enumerate(parallel):
        alone = solver.solve(targets[i], seed=100 + i)
        assert np.array_equal(alone.q, result.q), i
        assert alone.error == result.error and alone.actions == result.actions, i
        assert np.array_equal(alone.history, result.history), i


def test_attempts_reach_baxter_targets_the_first_learner_misses(baxter_robot: mik.Robot) -> None:
    # Beyond the paper: on 20 random reachable targets, every target the first
    # learner misses gets up to two more fresh learners; none reached is lost.
    targets = mik.targets.random_reachable(baxter_robot, 20, seed=1)
    once = mik.Solver(baxter_robot, mik.SolverConfig.paper_baxter()).solve_many(targets, seed=0, threads=2)
    thrice = mik.Solver(baxter_robot, mik.SolverConfig.paper_baxter().replace(attempts=3)).solve_many(
        targets, seed=0, threads=2)
    for a, b in zip(once, thrice):
        if a.reached:
            assert b.attempts == 1 and np.array_equal(a.q, b.q)
        else:
            assert b.attempts > 1 and b.error <= a.error
    assert sum(r.reached for r in thrice) >= sum(r.reached for r in once)
    assert set(thrice[0].history.dtype.names) >= {"attempt"}


# --- far targets, big and parallel runs (issue 9) --------------------------------------


def test_target_at_1e300_is_out_of_reach_before_learning_with_finite_fields(planar_solver: mik.Solver) -> None:
    # It used to learn until the TD error overflowed: diverged with error = inf.
    result = planar_solver.solve([1e300, 0.0], seed=0)
    assert result.status == mik.Status.out_of_reach
    assert (result.episodes, result.attempts, result.actions, len(result.history)) == (0, 0, 0, 0)
    assert result.error == result.target_distance == 1e300
    assert result.reach == pytest.approx(1.0)
    np.testing.assert_array_equal(result.q, planar_solver.robot.rest)


def test_solve_many_threads_are_capped_at_the_cores_and_the_targets(planar_solver: mik.Solver) -> None:
    cores = mik.Solver.cores
    assert cores >= 1
    assert planar_solver.workers(1000, 500) == min(cores, 500)
    assert planar_solver.workers(0, 1000) == cores
    assert planar_solver.workers(3, 1) == 1
    assert planar_solver.workers(4, 0) == 1
    with pytest.raises(ValueError, match="threads must be >= 0, got -2"):
        planar_solver.workers(-2, 5)


def test_solve_many_on_500_threads_keeps_at_most_cores_idle_learners(planar_robot: mik.Robot) -> None:
    # 500 threads on 500 Baxter targets used to keep 500 learners (3.6 GB) after the call.
    solver = mik.Solver(planar_robot, mik.SolverConfig.paper_planar().replace(episodes=1))
    targets = np.tile(planar_robot.fk([0.3, -0.4, 0.5, 0.2, -0.3, 0.4])[:2], (500, 1))
    assert len(solver.solve_many(targets, seed=0, threads=500)) == 500
    assert 1 <= solver.idle_learners <= mik.Solver.cores


_NO_THREAD = textwrap.dedent(
    """
    import os, resource, sys, threading
    import numpy as np
    import marl_ik_cpp as mik
    arm = mik.Robot.planar()
    solver = mik.Solver(arm, mik.SolverConfig.paper_planar().replace(episodes=20))
    targets = np.tile(arm.fk([0.3, -0.4, 0.5, 0.2, -0.3, 0.4])[:2], (64, 1))
    stack = threading.stack_size() or resource.getrlimit(resource.RLIMIT_STACK)[0]
    used = int(open("/proc/self/statm").read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    # Room for two thread stacks (the binding's waiting thread and one worker), not three.
    limit = used + 2 * stack + stack // 2
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    try:
        solver.solve_many(targets, seed=0, threads=1000)
    except RuntimeError as e:
        print(e, flush=True)
        sys.exit(0)
    sys.exit(1)
    """
)


@pytest.mark.skipif(mik.Solver.cores < 2 or not sys.platform.startswith("linux"),
                    reason="needs two worker threads and /proc")
def test_a_worker_thread_that_cannot_start_raises_runtime_error_naming_the_counts() -> None:
    # Under a memory limit, threads=1000 used to abort the process (exit 134).
    out = subprocess.run([sys.executable, "-c", _NO_THREAD], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "solve_many could not start worker thread 2 of 2 (threads = 1000)" in out.stdout
