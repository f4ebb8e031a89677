"""Learning carried over: Solver.solve_sequence solves targets in order as one arm would."""

import numpy as np
import pytest

import marl_ik_cpp as mik
from conftest import DATA_DIR


def _circle(robot, n, spacing):
    centre = robot.fk([0.0, -0.3, 0.0, 1.2, 0.0, 0.8, 0.0])
    t = 2 * np.pi * np.arange(n) / n
    radius = n * spacing / (2 * np.pi)
    return np.stack([np.full(n, centre[0]), centre[1] + radius * np.cos(t), centre[2] + radius * np.sin(t)], 1)


def test_a_path_five_millimetres_apart_costs_one_observation_per_target():
    baxter = mik.Robot.baxter_left_arm()
    solver = mik.Solver(baxter, mik.SolverConfig.for_robot(baxter))
    results = solver.solve_sequence(_circle(baxter, 30, 0.005), seed=0)
    assert len(results) == 30 and all(r.reached for r in results)
    samples = [r.fk_evaluations for r in results[1:]]
    # Measured: 11 samples for the first target, then exactly 1 for each of the 29 others:
    # the arm's tip is within 8 mm of the next target and is observed there to confirm it
    # (a target is never reached from memory alone).
    assert samples == [1] * 29, samples
    assert solver.solved_targets.shape == (30, 3)


def test_random_targets_in_sequence_cost_a_fraction_of_solving_each_alone():
    arm = mik.Robot.planar(n_joints=6, length=1.0)
    targets = mik.targets.random_reachable(arm, 60, seed=4)
    cfg = mik.SolverConfig.for_robot(arm)
    results = mik.Solver(arm, cfg).solve_sequence(targets, seed=0)
    alone = mik.Solver(arm, cfg.replace(refine_below=0.0081)).solve_many(targets, seed=0)  # the same pipeline
    assert sum(r.reached for r in results) == 60
    in_sequence = np.median([r.fk_evaluations for r in results[-20:]])
    each_alone = np.median([r.fk_evaluations for r in alone])
    # Measured: a median of 1 sample for the last 20 targets (the learnt forward model's
    # answer, confirmed) against 24.5 alone.
    assert in_sequence == 1 and 24 * in_sequence <= each_alone, (in_sequence, each_alone)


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


def _trained(robot, n=8, seed=1):
    solver = mik.Solver(robot, mik.SolverConfig.for_robot(robot))
    solver.solve_sequence(mik.targets.random_reachable(robot, n, seed=seed), seed=0)
    return solver


def _same(a, b):
    return all(np.array_equal(x.q, y.q) and x.fk_evaluations == y.fk_evaluations and x.joint_travel == y.joint_travel
               for x, y in zip(a, b))


def test_save_and_load_round_trip_a_trained_solver_to_identical_results(tmp_path):
    baxter = mik.Robot.baxter_left_arm()
    trained = _trained(baxter)
    path = tmp_path / "baxter_solver.json"  # any os.PathLike
    trained.save(path)
    loaded = mik.Solver.load(path)
    assert loaded.robot.fingerprint == baxter.fingerprint
    assert loaded.config == trained.config
    assert np.array_equal(loaded.solved_targets, trained.solved_targets)
    nxt = mik.targets.random_reachable(baxter, 4, seed=2)
    assert _same(trained.solve_sequence(nxt, seed=5), loaded.solve_sequence(nxt, seed=5))


def test_pickle_and_deepcopy_carry_the_experience():
    import copy
    import pickle

    arm = mik.Robot.planar(n_joints=6, length=1.0)
    trained = _trained(arm)
    nxt = mik.targets.random_reachable(arm, 4, seed=2)
    for clone in (pickle.loads(pickle.dumps(trained)), copy.deepcopy(trained)):
        assert np.array_equal(clone.solved_targets, trained.solved_targets)
    a, b = pickle.loads(pickle.dumps(trained)), copy.deepcopy(trained)
    assert _same(a.solve_sequence(nxt, seed=5), b.solve_sequence(nxt, seed=5))


def test_load_names_the_file_and_a_function_arm_cannot_be_saved(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "marl_ik_cpp.solver", "version": 2, "robot": {}}')
    with pytest.raises(ValueError, match=r"bad\.json: missing \"model_kind\""):
        mik.Solver.load(bad)
    with pytest.raises(FileNotFoundError, match="solver file not found"):
        mik.Solver.load(tmp_path / "missing.json")
    arm = mik.Robot.planar(n_joints=3)
    fn = mik.Robot.from_function(arm.fk, arm.lower, arm.upper, origin=arm.origin, reach=arm.reach)
    with pytest.raises(ValueError, match="cannot be saved"):
        mik.Solver(fn, mik.SolverConfig.for_robot(fn)).save(tmp_path / "fn.json")


def test_a_solver_saved_before_the_memory_of_observations_loads_and_carries_on():
    # tests/data/solver_v1_planar4.json: version 1 of the solver file (solved targets with
    # their Jacobian estimates, no memory of observations), written by marl_ik_cpp 0.1.0
    # of 2026-12-17 after a 3-target sequence on the 4-joint planar arm at 1 mm.
    old = mik.Solver.load(DATA_DIR / "solver_v1_planar4.json")
    assert old.solved_targets.shape == (3, 3)
    nxt = mik.targets.random_reachable(old.robot, 4, seed=2)
    rows = old.solve_sequence(nxt, seed=5)
    assert all(r.reached and r.fk_evaluations >= 1 for r in rows)
    assert old.solved_targets.shape == (7, 3)


def test_save_and_load_keep_a_surrogate_that_has_seen_more_than_the_memory_holds(tmp_path):
    # With a memory of 40 observations the planar arm's surrogate has seen more than the
    # memory holds, so the file keeps its fit instead of replaying the memory.
    arm = mik.Robot.planar(n_joints=6, length=1.0)
    trained = mik.Solver(arm, mik.SolverConfig.for_robot(arm).replace(target_radius=0.001, memory_capacity=40))
    trained.solve_sequence(mik.targets.random_reachable(arm, 10, seed=3), seed=0)
    trained.save(tmp_path / "small_memory.json")
    assert '"gram"' in (tmp_path / "small_memory.json").read_text()
    loaded = mik.Solver.load(tmp_path / "small_memory.json")
    nxt = mik.targets.random_reachable(arm, 6, seed=4)
    assert _same(trained.solve_sequence(nxt, seed=5), loaded.solve_sequence(nxt, seed=5))
