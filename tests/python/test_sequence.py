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
    samples = [r.fk_evaluations for r in results[10:]]
    # Measured: 0 and 1 samples in turn for the last 20 targets (was a median <= 5).
    assert np.median(samples) <= 0.5 and max(samples) <= 1, samples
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
    # Measured: a median of 4 samples for the last 20 targets against 49 alone, a twelfth (was < a quarter).
    assert 12 * in_sequence <= each_alone, (in_sequence, each_alone)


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
    bad.write_text('{"format": "marl_ik_cpp.solver", "version": 1, "robot": {}}')
    with pytest.raises(ValueError, match=r"bad\.json: missing \"model_kind\""):
        mik.Solver.load(bad)
    with pytest.raises(FileNotFoundError, match="solver file not found"):
        mik.Solver.load(tmp_path / "missing.json")
    arm = mik.Robot.planar(n_joints=3)
    fn = mik.Robot.from_function(arm.fk, arm.lower, arm.upper, origin=arm.origin, reach=arm.reach)
    with pytest.raises(ValueError, match="cannot be saved"):
        mik.Solver(fn, mik.SolverConfig.for_robot(fn)).save(tmp_path / "fn.json")
