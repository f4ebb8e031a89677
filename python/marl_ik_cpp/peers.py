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

Every peer also takes pose and direction targets, like ``Solver.solve``: a (4, 4) target
(position and orientation) or a position with ``direction=`` (the tool axis must point
along it). Their residual is then the solver's: the position difference, then
``orientation_scale`` [m/rad] times the rotation vector to the target's orientation (or
times ``direction - tool axis``); they observe ``robot.fk_pose`` and stop when the
position is within the radius and the angle within ``orientation_tolerance`` [rad].

Under sensor noise (``sensor_noise`` [m] > 0, with ``confidence`` and ``max_confirmations``,
the solver's fields) every peer stops by the solver's rule (docs/sensing.md): an
observation within the radius + 2 sigma is observed again (looks at n = 3, 6, 12, ...)
until the exact noncentral chi-square test on ``n |mean - target|^2 / sigma^2`` confirms it
within the radius (reached), the mean is clearly outside, a step from the mean is expected
to be cheaper, or ``max_confirmations`` observations; glitches beyond 5 sigma of the median
are dropped, and a NaN from fk (``LostMeasurement``) is retried and counted.

This module is the one home of the peers: the experiments and the benchmarks (bench/)
import them from here. They need the optional extra ``pip install 'marl_ik_cpp[peers]'``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .peer_goal import (ORIENTATION_SCALE, ORIENTATION_TOLERANCE, PeerResult, Sensing, _Goal,  # noqa: F401
                        _look, _Objective, _Reached, _sensing, _start)

__all__ = ["NEEDS", "PeerResult", "cmaes_solve", "missing_extra", "nelder_mead_solve", "PEERS"]


def cmaes_solve(robot, target, radius: float, *, seed: int = 0, sigma: float = 0.3, start=None,
                max_evaluations: int = 20000, sensor_noise: float = 0.0, confidence: float = 0.95,
                max_confirmations: int = 64, **orientation) -> PeerResult:
    """CMA-ES (PyPI ``cmaes``) from the rest pose (or `start`) with step size `sigma`
    [rad or m], bounded by the joint limits; stops within `radius` [m] (under
    `sensor_noise`: confirmed, see the module's doc) or after `max_evaluations`."""
    from cmaes import CMA

    t0 = time.perf_counter()
    q0 = _start(robot, start)
    f = _Objective(robot, _Goal(robot, target, radius, **orientation), q0, max_evaluations,
                   sensing=_sensing(sensor_noise, confidence, max_confirmations, robot))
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
                      max_iterations: int | None = None, **orientation) -> PeerResult:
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
    f = _Objective(robot, _Goal(robot, target, radius, **orientation), q0, max_evaluations, stop_within_radius)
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


# --------------------------------------------------------------------------- model-less controllers

class _Arm:
    """An arm driven by a peer: every evaluation is counted, every motion adds |dq|_1 to
    the travel (returns to a pose whose tip is known too), the best pose is kept, and the
    run ends at the first evaluation that reaches the goal or when the budget is spent.
    Observations are residual points y (the tip position, for positions): the goal is
    `target`, the error target - y."""

    def __init__(self, robot, goal: _Goal, start, max_evaluations, sensing: Sensing | None = None):
        self.robot, self.goal = robot, goal
        self.sensing = sensing if sensing is not None else Sensing()
        goal.lost_ok, goal.lost = self.sensing.noisy, 0
        self.best_n = 1
        self.active = np.asarray(robot.active_joints, dtype=int)
        self.lo, self.hi = robot.lower[self.active], robot.upper[self.active]
        self.dims = len(goal.y)
        self.target = goal.y
        self.radius = goal.radius
        self.q = np.array(start, dtype=float)
        self.x = self.q[self.active].copy()
        self.evaluations, self.travel, self.max_evaluations = 0, 0.0, int(max_evaluations)
        self.best_key, self.best_d, self.best_angle = (True, np.inf), np.inf, np.inf
        self.best_q, self.best_p = self.q.copy(), None

    def done(self) -> bool:
        return not self.best_key[0] or self.evaluations >= self.max_evaluations

    def score(self, y) -> float:
        """|target - y|: what the descent lowers."""
        return float(np.linalg.norm(self.target - y))

    def move(self, x) -> None:
        x = np.clip(np.asarray(x, dtype=float), self.lo, self.hi)
        self.travel += float(np.abs(x - self.x).sum())
        self.x = x

    def observe(self, x) -> np.ndarray:
        self.move(x)
        self.q[self.active] = self.x
        y, d, angle, key, n, used = _look(self.goal, self.sensing, self.q, self.max_evaluations - self.evaluations)
        self.evaluations += used
        if key < self.best_key:
            self.best_key, self.best_d, self.best_angle, self.best_q, self.best_p = key, d, angle, self.q.copy(), y
            self.best_n = n
        return y

    def random_pose(self, rng) -> np.ndarray:
        return rng.uniform(self.lo, self.hi)

    def result(self, t0: float) -> PeerResult:
        return PeerResult(not self.best_key[0], self.best_d, self.best_q, self.evaluations, self.travel,
                          time.perf_counter() - t0, self.best_angle,
                          self.sensing.sigma / np.sqrt(self.best_n) if self.sensing.noisy else 0.0, self.best_n)


def _units(arm: _Arm) -> np.ndarray:
    """Per joint: 1 [rad or m], or the range where it is shorter."""
    return np.minimum(1.0, arm.hi - arm.lo)


def _forward_difference(arm: _Arm, x, p, h) -> np.ndarray:
    """The Jacobian at x (tip p) from one probe per joint: x + h_j e_j (towards the inside
    of the limits), n evaluations; the arm ends back at x."""
    jac = np.zeros((len(p), len(x)))
    for j in range(len(x)):
        if arm.done():
            break
        step = h[j] if x[j] + h[j] <= arm.hi[j] else -h[j]
        xp = x.copy()
        xp[j] += step
        jac[:, j] = (arm.observe(xp) - p) / step
    arm.move(x)
    return jac


def _damped_step(jac, e, mu, x, lo, hi) -> np.ndarray:
    """dq = J^T (J J^T + lambda^2 I)^-1 e with lambda^2 = mu * mean eigenvalue of J J^T,
    over the joints not pushed against a limit in the direction of their step."""
    free = np.ones(len(x), dtype=bool)
    for _ in range(2):
        jf = jac * free
        jjt = jf @ jf.T
        lam2 = mu * max(np.trace(jjt) / len(e), 1e-12)
        dq = jf.T @ np.linalg.solve(jjt + lam2 * np.eye(len(e)), e)
        blocked = ((dq > 0) & (x >= hi)) | ((dq < 0) & (x <= lo))
        if not blocked.any():
            break
        free &= ~blocked
    return dq * free


def _broyden_descent(arm: _Arm, x, p, jac, *, max_step, patience, min_gain, mu0=1e-4):
    """Damped least-squares steps with Broyden updates from x (tip p) until the target is
    reached, the budget is spent or `patience` steps in a row gain less than `min_gain` of
    the error. Returns the best pose, its tip and the final Jacobian."""
    mu = mu0
    best_x, best_p = x, p
    best_d = arm.score(p)
    stall = 0
    while not arm.done() and stall < patience:
        dq = _damped_step(jac, arm.target - best_p, mu, best_x, arm.lo, arm.hi)
        scale = np.max(np.abs(dq) / max_step)
        if scale > 1.0:
            dq = dq / scale
        xn = np.clip(best_x + dq, arm.lo, arm.hi)
        dq = xn - best_x
        moved = float(dq @ dq)
        if not moved > 0.0:
            break
        pn = arm.observe(xn)
        jac = jac + np.outer(pn - best_p - jac @ dq, dq) / moved
        dn = arm.score(pn)
        if dn < best_d:
            stall = 0 if dn < best_d * (1.0 - min_gain) else stall + 1
            best_x, best_p, best_d = xn, pn, dn
            mu = max(mu * 0.5, 1e-12)
        else:
            stall += 1
            mu = min(mu * 4.0, 1e6)
            arm.move(best_x)  # back to the best pose
    return best_x, best_p, jac


def broyden_solve(robot, target, radius: float, *, seed: int = 0, start=None, max_evaluations: int = 3000,
                  probe: float = 1e-3, max_step: float = 0.1, patience: int = 8, min_gain: float = 1e-3,
                  sensor_noise: float = 0.0, confidence: float = 0.95, max_confirmations: int = 64,
                  **orientation) -> PeerResult:
    """The model-less Broyden controller with restarts, as a roboticist writes it in 60 lines.

    From the rest pose (or `start`): a forward-difference Jacobian (one probe of `probe`
    [rad, or that fraction of a range shorter than 1] per joint), then damped least-squares
    steps ``dq = J^T (J J^T + lambda^2 I)^-1 e`` with adaptive damping (halved on progress;
    x4 and back to the best pose on failure), each joint's step capped at `max_step` [rad]
    (or that fraction of a range shorter than 1), Broyden's rank-one update after every
    step, joints pushed against a limit left out of the step; after `patience` steps
    without an error drop of `min_gain` (0.1 %), a restart from a uniform random in-limit
    pose (seeded by `seed`) with a new forward-difference Jacobian. Stops at the first
    evaluation within `radius` [m] (under `sensor_noise` [m]: confirmed by repeated observations,
    see the module's doc; the probe is then the one the solver uses, enough to move a tip at the
    reach by 40 sigma) or after `max_evaluations`.
    """
    t0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    sensing = _sensing(sensor_noise, confidence, max_confirmations, robot)
    arm = _Arm(robot, _Goal(robot, target, radius, **orientation), _start(robot, start), max_evaluations, sensing)
    unit = _units(arm)
    if sensing.noisy:
        probe = min(max(probe, 40.0 * sensing.sigma / max(robot.reach, 1e-9)), 0.1)
    x = arm.x.copy()
    while not arm.done():
        p = arm.observe(x)
        if arm.done():
            break
        jac = _forward_difference(arm, x, p, probe * unit)
        _broyden_descent(arm, x, p, jac, max_step=max_step * unit, patience=patience, min_gain=min_gain)
        x = arm.random_pose(rng)
    return arm.result(t0)


def least_squares_solve(robot, target, radius: float, *, seed: int = 0, start=None,
                        max_evaluations: int = 3000, **orientation) -> PeerResult:
    """scipy's ``least_squares`` (trust-region reflective, bounded by the limits, a
    2-point finite-difference Jacobian) on the tip residual, from the rest pose (or
    `start`), restarted from a uniform random in-limit pose (seeded by `seed`) whenever it
    ends without reaching `radius` [m]. Every residual evaluation, finite differences
    included, is a sample; stops at the first one within the radius or after
    `max_evaluations`."""
    from scipy.optimize import least_squares

    t0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    arm = _Arm(robot, _Goal(robot, target, radius, **orientation), _start(robot, start), max_evaluations)
    span = arm.hi - arm.lo
    x0 = np.clip(arm.x, arm.lo + 1e-9 * span, arm.hi - 1e-9 * span)
    fixed = span <= 0.0

    def residual(x):
        if arm.done():
            raise _Reached
        return arm.observe(np.where(fixed, arm.lo, x)) - arm.target

    lo = np.where(fixed, arm.lo - 1e-12, arm.lo)
    hi = np.where(fixed, arm.hi + 1e-12, arm.hi)
    try:
        while not arm.done():
            least_squares(residual, x0, jac="2-point", bounds=(lo, hi), method="trf",
                          max_nfev=max(1, arm.max_evaluations - arm.evaluations), xtol=1e-12, ftol=1e-12, gtol=1e-12)
            x0 = arm.random_pose(rng)
    except _Reached:
        pass
    return arm.result(t0)


@dataclass
class _Solved:
    tip: np.ndarray
    x: np.ndarray
    jac: np.ndarray


def broyden_sequence(robot, targets, radius: float, *, seed: int = 0, max_evaluations: int = 3000,
                     probe: float = 1e-3, max_step: float = 0.1, patience: int = 8, min_gain: float = 1e-3
                     ) -> list[PeerResult]:
    """The memory variant of :func:`broyden_solve` for targets in a row, as one arm moves.

    The arm starts each target where the last one left it (the first at rest, with a
    forward-difference Jacobian). If a solved target's tip is nearer the new target than
    the arm's tip, the arm moves to that solved pose (observing its tip: one sample) and
    takes the Jacobian estimate kept there; then the same Broyden steps and random
    restarts as :func:`broyden_solve`. Target i's restarts are seeded by seed + i; each
    result counts that target's samples and travel."""
    out, solved = [], []
    x = p = jac = None
    for i, t in enumerate(np.asarray(targets, dtype=float)):
        t0 = time.perf_counter()
        rng = np.random.default_rng(seed + i)
        q0 = robot.rest.copy() if x is None else out[-1].q
        arm = _Arm(robot, _Goal(robot, t, radius), q0, max_evaluations)
        unit = _units(arm)
        if x is None:
            x = arm.x.copy()
            p = arm.observe(x)
            jac = _forward_difference(arm, x, p, probe * unit) if not arm.done() else None
        else:
            arm.x = x.copy()
            if np.linalg.norm(p - arm.target) <= radius:
                p = arm.observe(x)  # confirm where the arm is
        if solved and not arm.done():
            k = int(np.argmin([np.linalg.norm(s.tip - arm.target) for s in solved]))
            if np.linalg.norm(solved[k].tip - arm.target) < np.linalg.norm(p - arm.target):
                x, jac = solved[k].x.copy(), solved[k].jac.copy()
                p = arm.observe(x)
        while not arm.done():
            if jac is None:
                jac = _forward_difference(arm, x, p, probe * unit)
            x, p, jac = _broyden_descent(arm, x, p, jac, max_step=max_step * unit, patience=patience,
                                         min_gain=min_gain)
            if arm.done():
                break
            x = arm.random_pose(rng)
            p = arm.observe(x)
            jac = None
        x, p = arm.best_q[arm.active].copy(), arm.best_p
        arm.move(x)  # the arm ends at the pose it returns
        res = arm.result(t0)
        if res.reached:
            solved.append(_Solved(p.copy(), x.copy(), (jac if jac is not None else np.zeros((arm.dims, len(x)))).copy()))
        out.append(res)
    return out


PEERS.update({"broyden": broyden_solve, "least_squares": least_squares_solve})

#: The modules each peer needs beyond numpy (the ``peers`` extra).
NEEDS = {"broyden": (), "broyden_sequence": (), "least_squares": ("scipy",), "nelder_mead": ("scipy",),
         "cmaes": ("cmaes",)}


def missing_extra(names, *, noisy: bool = False) -> list[str]:
    """The peers among `names` whose modules are not installed (a name not in NEEDS, ours,
    needs none); with ``noisy=True`` every peer needs scipy too (``peers.Sensing``'s quantiles)."""
    import importlib.util

    def needs(name: str) -> tuple[str, ...]:
        return NEEDS[name] + (("scipy",) if noisy else ()) if name in NEEDS else ()

    return [n for n in names if any(importlib.util.find_spec(m) is None for m in needs(n))]
