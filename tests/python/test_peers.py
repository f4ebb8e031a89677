"""The model-free peers (CMA-ES, Nelder-Mead) count samples and travel like the solver."""

import numpy as np
import pytest

import marl_ik_cpp as mik
from marl_ik_cpp import peers

#: The module of the peers extra each peer needs.
NEEDS = {"cmaes": "cmaes", "nelder_mead": "scipy"}


def needs(name: str) -> None:
    """Skips the test when the peer's module, part of the peers extra, is missing."""
    extra = "the peers extra: pip install 'marl_ik_cpp[peers]'"
    pytest.importorskip(NEEDS[name], reason=f"{name} needs {NEEDS[name]}, {extra}")


@pytest.mark.parametrize("name", ["cmaes", "nelder_mead"])
def test_a_peer_stops_at_the_first_sample_within_the_radius(name):
    needs(name)
    planar = mik.Robot.planar(n_joints=3, length=1.0)
    seen = []  # every pose the peer asks about, in order

    def fk(q):
        seen.append(np.array(q))
        return planar.fk(q)

    arm = mik.Robot.from_function(fk, planar.lower, planar.upper, rest=planar.rest, dims=2, origin=planar.origin,
                                  reach=planar.reach)
    target = planar.fk([0.4, -0.3, 0.5])
    r = peers.PEERS[name](arm, target, 1e-3, seed=1, max_evaluations=5000)
    assert r.reached and r.error <= 1e-3
    assert np.linalg.norm(arm.fk(r.q) - target) == pytest.approx(r.error, abs=1e-15)
    seen.pop()  # the check above
    # It stops at the first sample within the radius: that is the last one, and only that one is within.
    distances = [float(np.linalg.norm(planar.fk(q) - target)) for q in seen]
    assert r.fk_evaluations == len(seen) > 1
    assert distances[-1] <= 1e-3 < min(distances[:-1])
    assert np.array_equal(r.q, seen[-1])
    # Its travel is the sum of |dq|_1 between consecutive samples, from the rest pose.
    travel = np.abs(np.diff(np.vstack([planar.rest, *seen]), axis=0)).sum()
    assert r.joint_travel == pytest.approx(travel, rel=1e-12)


def test_a_peer_out_of_budget_reports_its_best_and_keeps_locked_joints_at_rest():
    needs("cmaes")
    baxter = mik.Robot.baxter_left_arm()
    target = baxter.fk([0.3, -0.4, 0.2, 1.0, 0.1, 0.5, 0.0])
    r = peers.cmaes_solve(baxter, target, 1e-9, seed=0, max_evaluations=30)
    assert not r.reached and r.fk_evaluations == 30
    assert r.q[6] == baxter.rest[6]


def test_nelder_mead_without_the_radius_stop_runs_to_scipys_convergence_and_returns_its_answer():
    needs("nelder_mead")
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
