"""The model-free peers (CMA-ES, Nelder-Mead) count samples and travel like the solver."""

import numpy as np
import pytest

import marl_ik_cpp as mik

peers = pytest.importorskip("marl_ik_cpp.peers")
pytest.importorskip("cmaes")
pytest.importorskip("scipy")


@pytest.mark.parametrize("name", ["cmaes", "nelder_mead"])
def test_a_peer_stops_at_the_first_sample_within_the_radius(name):
    arm = mik.Robot.planar(n_joints=3, length=1.0)
    target = arm.fk([0.4, -0.3, 0.5])
    r = peers.PEERS[name](arm, target, 1e-3, seed=1, max_evaluations=5000)
    assert r.reached and r.error <= 1e-3
    assert np.linalg.norm(arm.fk(r.q) - target) == pytest.approx(r.error, abs=1e-15)
    assert r.fk_evaluations >= 1 and r.joint_travel > 0.0


def test_a_peer_out_of_budget_reports_its_best_and_keeps_locked_joints_at_rest():
    baxter = mik.Robot.baxter_left_arm()
    target = baxter.fk([0.3, -0.4, 0.2, 1.0, 0.1, 0.5, 0.0])
    r = peers.cmaes_solve(baxter, target, 1e-9, seed=0, max_evaluations=30)
    assert not r.reached and r.fk_evaluations == 30
    assert r.q[6] == baxter.rest[6]


def test_nelder_mead_without_the_radius_stop_runs_to_scipys_convergence_and_returns_its_answer():
    from scipy.optimize import minimize

    arm = mik.Robot.planar(n_joints=3, length=1.0)
    target = arm.fk([0.4, -0.3, 0.5])
    stopped = peers.nelder_mead_solve(arm, target, 0.05)
    full = peers.nelder_mead_solve(arm, target, 0.05, stop_within_radius=False, tolerance=1e-6, max_evaluations=None,
                                   max_iterations=200 * arm.n_active)
    assert stopped.error <= 0.05 and full.error < stopped.error and full.fk_evaluations > stopped.fk_evaluations
    # the benchmark's rule (bench/compare.py): scipy's own run, every evaluation counted
    calls = [0]

    def distance(x):
        calls[0] += 1
        return float(np.linalg.norm(arm.fk(x) - target))

    res = minimize(distance, arm.rest, method="Nelder-Mead", bounds=list(zip(arm.lower, arm.upper)),
                   options=dict(xatol=1e-6, fatol=1e-6, maxiter=200 * arm.n_active))
    assert full.fk_evaluations == calls[0] and full.error == float(np.linalg.norm(arm.fk(res.x) - target))
