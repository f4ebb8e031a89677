"""Model-free peers of the solver, on the same forward kinematics: CMA-ES and Nelder-Mead.

Both minimise the tip distance |fk(q) - target| over the unlocked joints, within the
joint limits, from the rest pose (or a given start), and stop at the first evaluation
within the target radius. Like the solver, they only observe tip positions, so their
numbers can stand beside ours: FK evaluations (samples; on a real arm each is a
motion and a measurement), joint travel (sum of |dq|_1 between consecutive evaluated
poses, from the start), wall time.

- :func:`cmaes_solve`: PyPI ``cmaes`` (``CMA``, sigma 0.3 rad by default, bounded by
  the limits, seeded).
- :func:`nelder_mead_solve`: ``scipy.optimize.minimize(method="Nelder-Mead")`` with
  bounds (xatol = fatol = 1e-7). With ``stop_within_radius=False`` it runs to scipy's
  own convergence instead, the rule of the benchmark ``bench/compare.py``
  (xatol = fatol = 1e-6, maxiter = 200 x active joints, no budget).

This module is the one home of the peers: the experiments and the benchmarks (bench/)
import them from here. They need the optional extra ``pip install 'marl_ik_cpp[peers]'``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

__all__ = ["PeerResult", "cmaes_solve", "nelder_mead_solve", "PEERS"]


@dataclass
class PeerResult:
    """What a peer returns: the best pose found and what it cost."""

    reached: bool
    error: float  #: [m] best distance found
    q: np.ndarray  #: [rad or m] the best pose, shape (n_joints,)
    fk_evaluations: int
    joint_travel: float  #: [rad or m]
    seconds: float


class _Reached(Exception):
    pass


class _Objective:
    """Counts evaluations and travel; raises _Reached at the first one within the radius (if
    stop_within_radius) or when max_evaluations (None: no budget) are spent."""

    def __init__(self, robot, target, radius, start, max_evaluations, stop_within_radius: bool = True):
        self.robot, self.target, self.radius = robot, np.asarray(target, dtype=float), float(radius)
        self.stop_within_radius = stop_within_radius
        self.active = np.asarray(robot.active_joints, dtype=int)
        self.q = np.array(start, dtype=float)
        self.prev = self.q[self.active].copy()
        self.evaluations, self.travel = 0, 0.0
        self.best_d, self.best_q = np.inf, self.q.copy()
        self.max_evaluations = max_evaluations

    def __call__(self, x) -> float:
        if self.max_evaluations is not None and self.evaluations >= self.max_evaluations:
            raise _Reached  # out of budget: stop the optimiser the same way
        x = np.clip(np.asarray(x, dtype=float), self.robot.lower[self.active], self.robot.upper[self.active])
        self.q[self.active] = x
        d = float(np.linalg.norm(self.robot.fk(self.q) - self.target))
        self.evaluations += 1
        self.travel += float(np.abs(x - self.prev).sum())
        self.prev = x
        if d < self.best_d:
            self.best_d, self.best_q = d, self.q.copy()
        if d <= self.radius and self.stop_within_radius:
            raise _Reached
        return d

    def result(self, t0: float) -> PeerResult:
        return PeerResult(bool(self.best_d <= self.radius), self.best_d, self.best_q, self.evaluations, self.travel,
                          time.perf_counter() - t0)


def _start(robot, start):
    return np.array(robot.rest if start is None else start, dtype=float)


def cmaes_solve(robot, target, radius: float, *, seed: int = 0, sigma: float = 0.3, start=None,
                max_evaluations: int = 20000) -> PeerResult:
    """CMA-ES (PyPI ``cmaes``) from the rest pose (or `start`) with step size `sigma`
    [rad or m], bounded by the joint limits; stops within `radius` [m] or after
    `max_evaluations`."""
    from cmaes import CMA

    t0 = time.perf_counter()
    q0 = _start(robot, start)
    f = _Objective(robot, target, radius, q0, max_evaluations)
    lo, hi = robot.lower[f.active], robot.upper[f.active]
    span = hi - lo
    mean = np.clip(q0[f.active], lo + 1e-9 * span, hi - 1e-9 * span)
    bounds = np.stack([lo, hi], axis=1)
    fixed = span <= 0.0  # a joint without range: cmaes needs a strictly positive width
    bounds[fixed, 1] = bounds[fixed, 0] + 1e-12
    opt = CMA(mean=mean, sigma=sigma, bounds=bounds, seed=seed)
    try:
        while True:
            solutions = [(x, f(x)) for x in (opt.ask() for _ in range(opt.population_size))]
            opt.tell(solutions)
    except _Reached:
        pass
    return f.result(t0)


def nelder_mead_solve(robot, target, radius: float, *, start=None, max_evaluations: int | None = 20000,
                      seed: int = 0, stop_within_radius: bool = True, tolerance: float = 1e-7,
                      max_iterations: int | None = None) -> PeerResult:
    """scipy's Nelder-Mead on the tip distance from the rest pose (or `start`), bounded
    by the joint limits; stops within `radius` [m] (unless stop_within_radius=False), at
    convergence (xatol = fatol = `tolerance`), after `max_evaluations` (None: no budget) or
    after `max_iterations` simplex iterations (None: max_evaluations). The result is the
    best pose evaluated (with stop_within_radius=False that is scipy's answer). `seed` is
    unused (it is deterministic).

    The benchmark's rule (bench/compare.py): ``stop_within_radius=False, tolerance=1e-6,
    max_evaluations=None, max_iterations=200 * robot.n_active``."""
    from scipy.optimize import minimize

    del seed
    t0 = time.perf_counter()
    q0 = _start(robot, start)
    f = _Objective(robot, target, radius, q0, max_evaluations, stop_within_radius)
    lo, hi = robot.lower[f.active], robot.upper[f.active]
    options = {"xatol": tolerance, "fatol": tolerance,
               "maxiter": max_evaluations if max_iterations is None else max_iterations}
    if max_evaluations is not None:
        options["maxfev"] = max_evaluations
    try:
        minimize(f, q0[f.active], method="Nelder-Mead", bounds=list(zip(lo, hi)), options=options)
    except _Reached:
        pass
    return f.result(t0)


#: The peers by name, as the benchmarks and experiments label them.
PEERS = {"cmaes": cmaes_solve, "nelder_mead": nelder_mead_solve}
