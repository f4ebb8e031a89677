"""What every peer of :mod:`marl_ik_cpp.peers` shares: the target as the peers see it
(position, pose or direction: :class:`_Goal`, the solver's residual), the measurement rule
under sensor noise (:class:`Sensing`, :func:`_confirm`), the counted objective of the
optimisers (:class:`_Objective`) and their result (:class:`PeerResult`)."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ._core import LostMeasurement, angle_between, rotation_error

__all__ = ["ORIENTATION_SCALE", "ORIENTATION_TOLERANCE", "PeerResult", "Sensing"]


@dataclass
class PeerResult:
    """What a peer returns: the best pose found and what it cost."""

    reached: bool
    error: float  #: [m] best distance found
    q: np.ndarray  #: [rad or m] the best pose, shape (n_joints,)
    fk_evaluations: int
    joint_travel: float  #: [rad or m]
    seconds: float
    angle_error: float = 0.0  #: [rad] pose and direction targets: the orientation error at q
    error_sd: float = 0.0  #: [m] sensor noise: the standard error of `error` (0 if exact)
    observations_of_final: int = 1  #: sensor noise: observations behind `error`


#: The solver's defaults (SolverConfig.orientation_tolerance and orientation_scale).
ORIENTATION_TOLERANCE = np.radians(0.5)  #: [rad]
ORIENTATION_SCALE = 0.3  #: [m/rad]


class Sensing:
    """The solver's confirmation rule (cpp/include/marl_ik/sensing.hpp), for the peers.

    ``sigma`` [m] per coordinate (0: exact, nothing is confirmed), ``confidence`` in
    (0.5, 1), ``max_confirmations`` >= 2 observations of one pose at most. The test after n
    observations at look i: n D^2 / sigma^2 below the alpha_i quantile of the noncentral
    chi-square law at d = radius (the projection bound above noncentrality EXACT_BELOW); the
    alpha_i split 1 - confidence equally over the looks; the j-th confirmation of a solve
    spends min(1, (FULL_ATTEMPTS / j)^2) of it (``attempt`` counts them)."""

    FIRST_LOOK, TRIGGER_SIGMAS, OUTLIER_SIGMAS, LOST_RETRIES = 3, 2.0, 5.0, 20
    FULL_ATTEMPTS, EXACT_BELOW = 1.5, 2000.0

    def __init__(self, sigma: float = 0.0, confidence: float = 0.95, max_confirmations: int = 64, dims: int = 3):
        self.sigma, self.max_n, self.dims = float(sigma), int(max_confirmations), int(dims)
        if not (np.isfinite(self.sigma) and self.sigma >= 0.0):
            raise ValueError(f"sensor_noise must be a finite number >= 0, got {sigma}")
        if not 0.5 < confidence < 1.0:
            raise ValueError(f"confidence must be in (0.5, 1), got {confidence}")
        if self.max_n < 2:
            raise ValueError(f"max_confirmations must be >= 2, got {max_confirmations}")
        looks, n = 0, 0
        while n < self.max_n:
            n, looks = self.next_look(n), looks + 1
        looks = max(looks, 1)
        spend = 1.0 - confidence
        self.alpha = [spend / looks] * looks
        p = 1.0 - spend / looks
        from scipy.stats import norm

        z = float(norm.ppf(p))
        h = 2.0 / (9.0 * self.dims)
        self.c = float(np.sqrt(self.dims * (1.0 - h + z * np.sqrt(h)) ** 3))  # Wilson-Hilferty, as the core
        self.trigger = self.TRIGGER_SIGMAS * self.sigma
        self.attempt = 1
        self._quantiles: dict = {}

    @property
    def noisy(self) -> bool:
        return self.sigma > 0.0

    def next_look(self, n: int) -> int:
        return min(self.max_n, self.FIRST_LOOK if n < self.FIRST_LOOK else 2 * n)

    def accept_below(self, look: int, n: int, radius: float, attempt: int | None = None) -> float:
        """[m] the largest D = |mean - target| that confirms `radius` after n observations at look `look`."""
        if n <= 0:
            return -1.0
        j = self.attempt if attempt is None else attempt
        a = min(1.0, (self.FULL_ATTEMPTS / max(j, 1)) ** 2) * self.alpha[min(max(look, 0), len(self.alpha) - 1)]
        sd = self.sigma / np.sqrt(n)
        lam = n * radius * radius / (self.sigma * self.sigma)
        if lam > self.EXACT_BELOW:
            from scipy.stats import norm

            return radius - float(norm.ppf(1.0 - a)) * sd
        key = (lam, a)
        if key not in self._quantiles:
            from scipy.stats import ncx2

            self._quantiles[key] = float(ncx2.ppf(a, self.dims, lam))
        return sd * np.sqrt(self._quantiles[key])

    def looks_to_confirm(self, d: float, radius: float, attempt: int | None = None) -> int:
        """The look size at which a pose at true distance d is expected to be confirmed (2 max_n: none)."""
        n, look = self.next_look(0), 0
        while True:
            below = self.accept_below(look, n, radius, attempt)
            if below > 0.0 and d * d + self.dims * self.sigma ** 2 / n <= below * below:
                return n
            if n >= self.max_n:
                return 2 * self.max_n
            n, look = self.next_look(n), look + 1

    def can_confirm(self, radius: float) -> bool:
        return self.looks_to_confirm(0.0, radius, attempt=1) <= self.max_n

    def step_on(self, distance: float, n: int, radius: float) -> bool:
        """Whether a step from the mean and its own confirmation are expected to cost fewer observations."""
        stay = self.looks_to_confirm(distance, radius) - n
        lands = self.sigma * np.sqrt(self.dims / max(n, 1))
        return stay > 1 + self.looks_to_confirm(lands, radius)

    def confirms(self, raw: float, n: int, look: int, radius: float) -> bool:
        return n > 0 and self.can_confirm(radius) and raw <= self.accept_below(look, n, radius)

    def estimate(self, tips, target):
        """(mean, n, distance, sd, raw, lower) of observations `tips` of one pose."""
        t = np.asarray(tips, dtype=float)
        if len(t) >= 3:
            keep = np.all(np.abs(t - np.median(t, axis=0)) <= self.OUTLIER_SIGMAS * self.sigma, axis=1)
            if keep.any():
                t = t[keep]
        mean = t.mean(axis=0)
        n = len(t)
        raw = float(np.linalg.norm(mean[: self.dims] - target[: self.dims]))
        sd = self.sigma / np.sqrt(n)
        dist = float(np.sqrt(max(0.0, raw * raw - self.dims * self.sigma ** 2 / n)))
        return mean, n, dist, sd, raw, raw - self.c * sd


def _sensing(sensor_noise, confidence, max_confirmations, robot) -> Sensing:
    return Sensing(sensor_noise, confidence, max_confirmations, 2 if robot.dims == 2 else 3)


class _Goal:
    """A target as the peers see it (the solver's Task): observe q, the residual point y
    whose goal is `self.y` (so goal - y is the solver's error), the score |goal - y| the
    peers minimise, and the goal test."""

    def __init__(self, robot, target, radius, direction=None, orientation_tolerance=ORIENTATION_TOLERANCE,
                 orientation_scale=ORIENTATION_SCALE):
        t = np.asarray(target, dtype=float)
        self.robot, self.radius = robot, float(radius)
        self.dims = 2 if robot.dims == 2 else 3
        self.rotation = self.direction = None
        if t.shape == (4, 4):
            if direction is not None:
                raise ValueError("target is a pose (4, 4): it takes no direction")
            self.rotation, t = t[:3, :3], t[:3, 3]
        elif direction is not None:
            d = np.asarray(direction, dtype=float)
            if d.shape != (3,) or not np.all(np.isfinite(d)) or not np.linalg.norm(d) > 0.0:
                raise ValueError(f"direction must be a finite vector of shape (3,), not of length 0, got {d!r}")
            self.direction = d / np.linalg.norm(d)
        self.oriented = self.rotation is not None or self.direction is not None
        if self.oriented and not robot.has_orientation:
            raise ValueError(f"'{robot.name}' gives no tip frame: it takes position targets only")
        self.position = t[: self.dims]
        self.tolerance, self.scale = float(orientation_tolerance), float(orientation_scale)
        self.axis = np.asarray(robot.tool_axis, dtype=float) if self.oriented else None
        self.y = np.concatenate([self.position, self.direction * self.scale]) if self.direction is not None else (
            np.concatenate([self.position, np.zeros(3)]) if self.rotation is not None else self.position)

    def observe(self, q):
        """(y, distance [m], angle [rad]) at q: one FK evaluation."""
        if getattr(self, "lost_ok", False):
            for _ in range(Sensing.LOST_RETRIES):
                try:
                    return self._observe(q)
                except LostMeasurement:
                    self.lost += 1
        return self._observe(q)

    def _observe(self, q):
        if not self.oriented:
            p = np.asarray(self.robot.fk(q), dtype=float)[: self.dims]
            return p, float(np.linalg.norm(p - self.position)), 0.0
        frame = np.asarray(self.robot.fk_pose(q), dtype=float)
        p, rot = frame[:3, 3], frame[:3, :3]
        if self.rotation is not None:
            w = rotation_error(rot, self.rotation)
            y, angle = np.concatenate([p, -self.scale * w]), float(np.linalg.norm(w))
        else:
            a = rot @ self.axis
            y, angle = np.concatenate([p, self.scale * a]), float(angle_between(a, self.direction))
        return y, float(np.linalg.norm(p - self.position)), angle

    def score(self, y, distance) -> float:
        return float(np.linalg.norm(self.y - y)) if self.oriented else distance

    def reached(self, distance, angle) -> bool:
        return distance <= self.radius and angle <= self.tolerance

    def key(self, y, distance, angle) -> tuple:
        """Orders observations: reached ones first, then by score."""
        return (not self.reached(distance, angle), self.score(y, distance))


class _Reached(Exception):
    pass


def _confirm(goal: _Goal, sensing: Sensing, q, first, budget_left):
    """Repeated observations of q after its first (y, d, angle) `first`, by the solver's rule.

    Returns (y, distance estimate, angle, n, confirmed, extra evaluations)."""
    y0, _, angle = first
    dims = goal.dims
    tips = []  # fresh observations only: the first one chose q, so it is no evidence about it
    extra, look, i = 0, sensing.next_look(0), 0
    while True:
        while len(tips) < look and extra < budget_left:
            lost = goal.lost
            y, _, _ = goal.observe(q)
            extra += 1 + goal.lost - lost
            tips.append(np.asarray(y[:dims], dtype=float))
        if not tips:  # no budget left for a fresh observation
            return np.array(y0, dtype=float), first[1], angle, 1, False, extra
        mean, n, dist, sd, raw, lower = sensing.estimate(tips, goal.position)
        angle_ok = angle <= goal.tolerance if goal.oriented else True
        confirmed = sensing.confirms(raw, n, i, goal.radius) and angle_ok
        if confirmed or lower > goal.radius:
            break
        if sensing.step_on(dist, n, goal.radius) or not sensing.can_confirm(goal.radius):
            break
        if len(tips) >= sensing.max_n or len(tips) < look:
            break
        look, i = sensing.next_look(look), i + 1
    sensing.attempt += 1
    y = np.array(y0, dtype=float)
    y[:dims] = mean
    return y, dist, angle, n, confirmed, extra


def _look(goal: _Goal, sensing: Sensing, q, budget_left):
    """One look at q by the peers' rule: an observation (lost measurements retried and
    counted) and, under noise, its confirmation when it looks within the radius.

    Returns (y, distance, angle, key, n, evaluations): key orders looks (reached, or under
    noise confirmed, first; then by score); n the observations behind the estimate."""
    lost = goal.lost
    y, d, angle = goal.observe(q)
    used = 1 + goal.lost - lost
    if not sensing.noisy:
        return y, d, angle, goal.key(y, d, angle), 1, used
    n, confirmed = 1, False
    if d <= goal.radius + sensing.trigger:
        y, d, angle, n, confirmed, extra = _confirm(goal, sensing, q, (y, d, angle), budget_left - used)
        used += extra
    return y, d, angle, (not confirmed, goal.score(y, d)), n, used


class _Objective:
    """Counts evaluations and travel; raises _Reached at the first one within the radius (if
    stop_within_radius) or when max_evaluations (None: no budget) are spent."""

    def __init__(self, robot, goal: _Goal, start, max_evaluations, stop_within_radius: bool = True,
                 sensing: Sensing | None = None):
        self.robot, self.goal = robot, goal
        self.stop_within_radius = stop_within_radius
        self.active = np.asarray(robot.active_joints, dtype=int)
        self.q = np.array(start, dtype=float)
        self.prev = self.q[self.active].copy()
        self.evaluations, self.travel = 0, 0.0
        self.best_key, self.best_d, self.best_angle, self.best_q = (True, np.inf), np.inf, np.inf, self.q.copy()
        self.best_n = 1
        self.max_evaluations = max_evaluations
        self.sensing = sensing if sensing is not None else Sensing()
        goal.lost_ok, goal.lost = self.sensing.noisy, 0

    def __call__(self, x) -> float:
        if self.max_evaluations is not None and self.evaluations >= self.max_evaluations:
            raise _Reached  # out of budget: stop the optimiser the same way
        x = np.clip(np.asarray(x, dtype=float), self.robot.lower[self.active], self.robot.upper[self.active])
        self.q[self.active] = x
        left = np.inf if self.max_evaluations is None else self.max_evaluations - self.evaluations
        y, d, angle, key, n, used = _look(self.goal, self.sensing, self.q, left)
        self.evaluations += used
        self.travel += float(np.abs(x - self.prev).sum())
        self.prev = x
        if key < self.best_key:
            self.best_key, self.best_d, self.best_angle, self.best_q, self.best_n = key, d, angle, self.q.copy(), n
        if self.stop_within_radius and not key[0]:
            raise _Reached
        return self.goal.score(y, d)

    def result(self, t0: float) -> PeerResult:
        return PeerResult(not self.best_key[0], self.best_d, self.best_q, self.evaluations, self.travel,
                          time.perf_counter() - t0, self.best_angle,
                          self.sensing.sigma / np.sqrt(self.best_n) if self.sensing.noisy else 0.0, self.best_n)


def _start(robot, start):
    return np.array(robot.rest if start is None else start, dtype=float)
