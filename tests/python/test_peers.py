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
