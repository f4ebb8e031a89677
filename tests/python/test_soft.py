"""A real soft-body simulator behind Robot.from_function: a small PyElastica rod.

Skipped without the soft extra (pip install 'marl_ik_cpp[soft]'). The first run on a
machine also compiles PyElastica's numba kernels (about 45 s); later runs take ~10 s.
"""

from __future__ import annotations

import numpy as np
import pytest

import marl_ik_cpp as mik

pytest.importorskip("elastica", reason="needs the soft extra: pip install 'marl_ik_cpp[soft]'")

from marl_ik_cpp.soft import ElasticaArm, SoftRodParams  # noqa: E402


def test_rod_bends_towards_the_moment_and_settles_where_it_was_told() -> None:
    sim = ElasticaArm(segments=2)
    assert np.allclose(sim.fk(np.zeros(4)), [0, 0, 0.2], atol=1e-6)
    m = sim.moment_max
    bent = sim.fk([m, 0.0, 0.0, 0.0])  # segment 1 about d1 = x: the rod leans towards -y
    assert bent[1] < -0.05 and abs(bent[0]) < 1e-3 and np.linalg.norm(bent) < 0.2
    again = sim.fk([m, 0.0, 0.0, 0.0])  # already settled: a few checks, the same tip
    # within twice settle_tol (1e-5 m); measured 1.91e-5 m (was < 1e-4)
    assert np.linalg.norm(again - bent) <= 2 * sim.params.settle_tol


def test_solver_reaches_a_target_of_the_simulated_rod_within_8_mm() -> None:
    sim = ElasticaArm(segments=2)
    robot = sim.robot()
    assert (robot.model_kind, robot.n_joints, robot.concurrent) == ("function", 4, False)
    target = robot.fk(0.5 * robot.upper * np.array([1.0, -0.6, 0.8, 0.3]))
    cfg = mik.SolverConfig.for_robot(robot).replace(episodes=10, max_seconds=60)
    res = mik.Solver(robot, cfg).solve(target, seed=0)
    assert res.reached, res
    again = robot.fk(res.q)  # the rod settles again, from where the solve left it
    # Measured: 6.6e-6 m from the tip the solve saw, 2.26 mm from the target (was <= 8 mm + 0.1 mm).
    assert np.linalg.norm(again - res.position) <= sim.params.settle_tol  # 0.01 mm
    assert np.linalg.norm(again - target) <= 0.008


def test_rod_parameters_are_validated_by_name() -> None:
    with pytest.raises(ValueError, match=r"n_elements must be > 3 and a multiple of segments \(2\), got 7"):
        SoftRodParams(n_elements=7).validate()
    with pytest.raises(ValueError, match=r"dt must be finite and > 0, got 0"):
        ElasticaArm(dt=0.0)
    with pytest.raises(ValueError, match=r"q must have shape \(4,\), got \(3,\)"):
        ElasticaArm().fk([0.0, 0.0, 0.0])
