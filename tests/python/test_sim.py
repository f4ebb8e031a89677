"""A real rigid-body simulator behind Robot.from_function: a MuJoCo arm under gravity.

Each test is skipped without the sim extra (pip install 'marl_ik_cpp[sim]', PyPI mujoco).
The numbers pinned here are those of docs/arms.md (bench/sim_sag.py,
examples/06_mujoco_arm.py).
"""

from __future__ import annotations

import numpy as np
import pytest

import marl_ik_cpp as mik
from marl_ik_cpp.sim import MujocoArm, MujocoArmParams, mujoco_available
from marl_ik_cpp.targets import random_reachable

pytestmark = pytest.mark.skipif(not mujoco_available(), reason="needs the sim extra: pip install 'marl_ik_cpp[sim]'")


def _poses(arm: MujocoArm, n: int, seed: int) -> np.ndarray:
    """Uniform servo targets within the limits, wrist_3 at rest (bench/sim_sag.py's poses)."""
    rng = np.random.default_rng(seed)
    q = np.empty((n, 6))
    for i in range(n):
        q[i] = rng.uniform(arm.lower, arm.upper)
        q[i, -1] = arm.rest[-1]
    return q


def test_fk_is_a_function_of_the_targets_alone_and_returns_a_settled_arm() -> None:
    arm = MujocoArm()
    q, other = _poses(arm, 2, seed=1)
    tip = arm.fk(q)
    assert np.all(np.abs(arm.data.qvel) < arm.params.settle_tol)
    arm.fk(other)
    assert np.array_equal(arm.fk(q), tip)  # bit for bit, whatever came before
    assert np.array_equal(MujocoArm().fk(q), tip)  # and on a new arm
    import mujoco

    mujoco.mj_step(arm.model, arm.data, nstep=2000)  # 20 s more: the arm does not move on
    mujoco.mj_kinematics(arm.model, arm.data)
    assert np.linalg.norm(arm.tip() - tip) < 1e-6


def test_settled_tip_sags_below_the_kinematic_fk_by_the_measured_amount() -> None:
    arm = MujocoArm()
    settled, kinematic = [], []
    for q in _poses(arm, 200, seed=0):
        settled.append(arm.fk(q))
        kinematic.append(arm.kinematic_fk(q))
    settled, kinematic = np.array(settled), np.array(kinematic)
    sag = 1000 * np.linalg.norm(settled - kinematic, axis=1)  # [mm]
    # Measured by bench/sim_sag.py --n 200 --seed 0: median 6.82 mm, max 38.4 mm, min 0.64 mm.
    assert np.median(sag) == pytest.approx(6.82, abs=0.01)
    assert sag.max() == pytest.approx(38.45, abs=0.01)
    assert sag.min() > 0.5
    assert np.all(settled[:, 2] < kinematic[:, 2] - 3e-4)  # gravity pulls every tip down


def test_an_arm_that_keeps_its_state_settles_at_the_same_tip() -> None:
    reset, kept = MujocoArm(), MujocoArm(keep_state=True)
    for q in _poses(reset, 10, seed=2):  # kept moves there from the previous pose
        assert np.linalg.norm(kept.fk(q) - reset.fk(q)) < 1e-6
    assert kept.steps > reset.steps


def test_arm_as_a_robot_has_its_limits_rest_and_a_reach_bound_without_fk_calls() -> None:
    arm = MujocoArm()
    robot = arm.robot()
    assert arm.calls == 0
    assert (robot.model_kind, robot.n_joints, robot.n_active, robot.concurrent) == ("function", 6, 5, False)
    assert robot.locked_joints == ["wrist_3"] and not robot.reach_estimated
    assert np.array_equal(robot.lower, arm.lower) and np.array_equal(robot.rest, arm.rest)
    q = _poses(arm, 1, seed=3)[0]
    assert np.array_equal(robot.fk(q), arm.fk(q))
    assert np.array_equal(arm.kinematic_robot().fk(q), arm.kinematic_fk(q))
    tips = np.array([arm.kinematic_fk(q) for q in _poses(arm, 2000, seed=4)])
    distance = np.linalg.norm(tips - robot.origin, axis=1)
    assert distance.max() <= robot.reach and distance.max() > 0.95 * robot.reach  # proven, and tight


def test_solver_reaches_1_mm_on_the_simulated_arm_where_the_kinematic_answer_misses() -> None:
    arm = MujocoArm()
    robot = arm.robot()
    targets = random_reachable(robot, 20, seed=0)  # examples/06_mujoco_arm.py's targets
    solver = mik.Solver(robot, mik.SolverConfig.for_robot(robot).replace(target_radius=0.001))
    model = arm.kinematic_robot()
    reached, missed = 0, 0
    for i, target in enumerate(targets):
        res = solver.solve(target, seed=i)
        true_error = np.linalg.norm(arm.fk(res.q) - target)
        assert true_error == pytest.approx(res.error, abs=1e-9)  # the sim is deterministic: reported is true
        reached += res.reached and true_error <= 0.001
        missed += np.linalg.norm(arm.fk(mik.model_ik_solve(model, target).q) - target) > 0.001
    assert reached >= 19  # issue 18's acceptance level: >= 95 % of 20 targets within 1 mm
    assert reached == 20  # measured (examples/06_mujoco_arm.py, seed 0)
    assert missed == 20  # the kinematic model's answers all miss by more than 1 mm (median 10 mm)


def test_sim_parameters_and_inputs_are_validated_by_name() -> None:
    with pytest.raises(ValueError, match=r"kp_shoulder must be finite and > 0, got 0"):
        MujocoArmParams(kp_shoulder=0.0).validate()
    with pytest.raises(ValueError, match=r"payload must be finite and >= 0, got -1"):
        MujocoArm(payload=-1.0)
    with pytest.raises(ValueError, match=r"need 1 <= check_every <= max_steps, got 10 and 5"):
        MujocoArm(max_steps=5)
    with pytest.raises(ValueError, match=r"pass either params or keyword fields, not both"):
        MujocoArm(MujocoArmParams(), payload=2.0)
    with pytest.raises(ValueError, match=r"q must have shape \(6,\), got \(5,\)"):
        MujocoArm().fk(np.zeros(5))
    with pytest.raises(ValueError, match=r"q must be finite"):
        MujocoArm().kinematic_fk([0.0, np.nan, 0.0, 0.0, 0.0, 0.0])


def test_an_arm_that_does_not_settle_within_the_step_cap_raises() -> None:
    with pytest.raises(RuntimeError, match=r"the arm did not settle within max_steps = 20 at q = \[0.0, -1.5"):
        MujocoArm(max_steps=20).fk(MujocoArm().rest)
