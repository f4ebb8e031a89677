"""Precision positioning: target radii below the paper's 8 mm run the precise pipeline
(the model-free controller; the learners only with precise_learners). Only FK is used."""

import numpy as np
import pytest

import marl_ik_cpp as mik

ARMS = {"planar": lambda: mik.Robot.planar(n_joints=6, length=1.0), "baxter": mik.Robot.baxter_left_arm,
        "continuum": lambda: mik.Robot.continuum_preset("3x40")}
#: The acceptance level of issue 11: >= 95 % of the targets within 1 mm and within 0.1 mm,
#: 19 of these 20.
ACCEPTANCE = 19
#: Reached of the 20 targets below, measured at both radii (a regression guard; the test
#: prints it: pytest tests/python/test_precision.py -k gets_there -rP): every target of
#: each arm (the learners' pipeline missed the continuum arm's target 6).
MEASURED = {"planar": 20, "baxter": 20, "continuum": 20}

@pytest.mark.parametrize("radius", [1e-3, 1e-4])
@pytest.mark.parametrize("arm", ARMS)
def test_for_robot_with_a_small_target_radius_gets_there(arm, radius):
    robot = ARMS[arm]()
    cfg = mik.SolverConfig.for_robot(robot)
    cfg.target_radius = radius
    targets = mik.targets.random_reachable(robot, 20, seed=3)
    results = mik.Solver(robot, cfg).solve_many(targets, seed=0, threads=2)
    reached = [r for r in results if r.reached]
    print(f"measured: {arm} reached {len(reached)} of 20 within {radius * 1000:g} mm")
    assert len(reached) >= ACCEPTANCE
    assert len(reached) == MEASURED[arm]
    for r, t in zip(results, targets):
        assert r.reached == (r.error <= radius)
        assert r.status == (mik.Status.reached if r.reached else mik.Status.not_reached)
        assert np.linalg.norm(robot.fk(r.q) - t) == pytest.approx(r.error, abs=1e-15)
        assert r.stages == 0 and r.episodes == 0 and r.joint_travel > 0.0  # no learning stage by default
        assert np.all(r.q >= robot.lower) and np.all(r.q <= robot.upper)


def test_a_precise_baxter_solve_needs_tens_of_samples_not_thousands():
    robot = mik.Robot.baxter_left_arm()
    cfg = mik.SolverConfig.for_robot(robot).replace(target_radius=1e-3)
    targets = mik.targets.random_reachable(robot, 20, seed=3)
    results = mik.Solver(robot, cfg).solve_many(targets, seed=0, threads=2)
    samples = [r.fk_evaluations for r in results if r.reached]
    print(f"measured: {len(samples)} of 20 reached, median {np.median(samples)} samples")
    # Measured (pytest tests/python/test_precision.py -k tens_of_samples -rP): all 20 reached,
    # a median of 17 samples (the learners' pipeline needed 58); the paper's learner needs
    # thousands for 8 mm.
    assert len(samples) == 20 and np.median(samples) <= 17


def test_the_papers_mode_is_kept_at_its_radius_and_when_refinement_is_off():
    robot = mik.Robot.planar(n_joints=6, length=1.0)
    target = robot.fk([0.3, -0.4, 0.5, 0.2, -0.3, 0.4])
    paper = mik.Solver(robot, mik.SolverConfig.paper_planar()).solve(target, seed=2)
    assert paper.stages == 1 and paper.status == mik.Status.converged
    off = mik.SolverConfig.paper_planar().replace(target_radius=1e-3, refine_below=0.0, episodes=3)
    assert mik.Solver(robot, off).solve(target, seed=2).stages == 1


def _numbers(results):
    return [(r.status, r.error, r.fk_evaluations, r.joint_travel, r.episodes, r.stages, r.q.tolist())
            for r in results]


def test_mode_precise_is_the_precise_pipeline_at_the_papers_radius():
    robot = mik.Robot.baxter_left_arm()
    targets = mik.targets.random_reachable(robot, 6, seed=4)
    cfg = mik.SolverConfig.for_robot(robot)  # 8 mm
    precise = mik.Solver(robot, cfg.replace(mode="precise")).solve_many(targets, seed=1)
    assert all(r.status in (mik.Status.reached, mik.Status.not_reached) for r in precise)  # no convergence
    # the same results as the older spelling, refine_below just above the radius
    older = mik.Solver(robot, cfg.replace(refine_below=cfg.target_radius * 1.0001)).solve_many(targets, seed=1)
    assert _numbers(precise) == _numbers(older)


def test_mode_paper_is_the_papers_single_stage_at_any_radius():
    robot = mik.Robot.planar(n_joints=6, length=1.0)
    targets = mik.targets.random_reachable(robot, 4, seed=4)
    cfg = mik.SolverConfig.paper_planar().replace(target_radius=1e-3, episodes=20)
    paper = mik.Solver(robot, cfg.replace(mode="paper")).solve_many(targets, seed=1)
    assert all(r.stages == 1 for r in paper)
    assert _numbers(paper) == _numbers(mik.Solver(robot, cfg.replace(refine_below=0.0)).solve_many(targets, seed=1))


def test_precision_fields_are_validated_by_name():
    with pytest.raises(ValueError, match=r"^handover_radius must be > 0, got 0"):
        mik.SolverConfig(handover_radius=0.0)
    with pytest.raises(ValueError, match=r"^controller_probe must be in \(0, 1\], got 2"):
        mik.SolverConfig(controller_probe=2.0)
    with pytest.raises(ValueError, match=r"^trust_radius must be > 0, got 0"):
        mik.SolverConfig(trust_radius=0.0)
    with pytest.raises(ValueError, match=r"^max_evaluations must be >= 0, got -1"):
        mik.SolverConfig(max_evaluations=-1)
    with pytest.raises(ValueError, match=r"^memory_capacity must be >= 1, got 0"):
        mik.SolverConfig(memory_capacity=0)
    with pytest.raises(ValueError, match=r"^refine_below must be >= 0 \(0 = never\), got -1"):
        mik.SolverConfig(refine_below=-1.0)
    with pytest.raises(ValueError, match=r"^controller_patience must be >= 1, got 0"):
        mik.SolverConfig(controller_patience=0)
