"""The noise experiment (issue 18): solves on arms whose tip is measured with noise.

An arm's real forward kinematics is wrapped in ``Robot.from_function`` with seeded
Gaussian noise of ``sigma`` [m] per coordinate (:class:`NoisyArm`), optionally glitches
(with probability ``glitch``: half of them +20 mm on one coordinate, half a NaN, the
tracker losing the marker) and a drift (a constant shift of the tip). The noise is the
arm's: the solvers only know ``sensor_noise = sigma``. "True" errors are the noise-free
fk of the returned pose.

:func:`noise_sweep` returns one row per (arm, sigma, glitch, solver, target) with the
columns arm / sigma / glitch / solver / reported_reached / true_error / fk_evaluations /
joint_travel (and the reported error, its standard error, the observations of the final
pose and the reason). bench/noise.py runs the issue's acceptance checks on it.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

import marl_ik_cpp as mik
from marl_ik_cpp.targets import random_reachable

__all__ = ["NoisyArm", "NOISE_ARMS", "noise_arm", "noise_sweep", "summarise"]

#: The arms of the experiment.
NOISE_ARMS = ("planar", "baxter", "continuum_3x40")
#: The size of a glitch [m] (one coordinate off by it).
GLITCH = 0.02


def noise_arm(name: str) -> mik.Robot:
    """The real arm behind `name`: the paper's planar 6-DOF arm, the Baxter left arm, the 3 x 40 mm continuum arm."""
    if name == "planar":
        return mik.Robot.planar(n_joints=6, length=1.0)
    if name == "baxter":
        return mik.Robot.baxter_left_arm()
    if name == "continuum_3x40":
        return mik.Robot.continuum_preset("3x40")
    raise ValueError(f"arm must be one of {', '.join(NOISE_ARMS)}, got {name!r}")


class NoisyArm:
    """A real arm's fk with seeded measurement noise, glitches and an optional drift.

    ``sigma`` [m] per coordinate; ``glitch`` in [0, 1): the probability that a measurement
    is a glitch (half +GLITCH on one coordinate, half NaN); ``shift`` [m], shape (3,): a
    drift added to every measurement (change it with :attr:`shift` between calls)."""

    def __init__(self, robot: mik.Robot, sigma: float, *, seed: int = 0, glitch: float = 0.0, shift=None):
        if not (np.isfinite(sigma) and sigma >= 0.0):
            raise ValueError(f"sigma must be a finite number >= 0, got {sigma}")
        if not 0.0 <= glitch < 1.0:
            raise ValueError(f"glitch must be in [0, 1), got {glitch}")
        self.true = robot
        self.sigma, self.glitch = float(sigma), float(glitch)
        self.rng = np.random.default_rng(seed)
        self.shift = np.zeros(3) if shift is None else np.asarray(shift, dtype=float)
        self.dims = 2 if robot.is_planar else 3
        self.calls = 0
        self.robot = mik.Robot.from_function(self._fk, robot.lower, robot.upper, rest=robot.rest,
                                             names=robot.joint_names, origin=robot.origin, reach=robot.reach,
                                             dims=self.dims, name=f"noisy {robot.name}")
        locked = [robot.joint_names[j] for j in range(robot.n_joints) if j not in set(robot.active_joints)]
        if locked:  # the real arm's locks (the Baxter's left_w2)
            self.robot = self.robot.with_locked(locked)

    def _fk(self, q: np.ndarray) -> np.ndarray:
        self.calls += 1
        p = np.asarray(self.true.fk(q), dtype=float) + self.shift
        p[: self.dims] += self.rng.normal(0.0, self.sigma, self.dims) if self.sigma > 0.0 else 0.0
        if self.glitch > 0.0 and self.rng.random() < self.glitch:
            if self.rng.random() < 0.5:
                p[0] = np.nan
            else:
                p[int(self.rng.integers(self.dims))] += GLITCH
        return p[: self.dims]

    def true_error(self, q, target) -> float:
        """[m] the noise-free distance of pose q's tip (with the drift) from target."""
        p = np.asarray(self.true.fk(q), dtype=float) + self.shift
        t = np.asarray(target, dtype=float)
        return float(np.linalg.norm(p[: self.dims] - t[: self.dims]))


@dataclass
class NoiseRow:
    arm: str
    sigma: float  #: [m]
    glitch: float  #: probability of a glitched measurement
    radius: float  #: [m]
    solver: str
    target: int
    reported_reached: bool
    true_error: float  #: [m]
    reported_error: float  #: [m]
    error_sd: float  #: [m]
    observations_of_final: int
    fk_evaluations: int
    joint_travel: float  #: [rad or m]
    reason: str = ""


def _ours(arm: NoisyArm, targets, sigma, radius, seed, **config):
    cfg = mik.SolverConfig.for_robot(arm.robot).replace(target_radius=radius, sensor_noise=sigma, **config)
    solver = mik.Solver(arm.robot, cfg)
    out = []
    for i, t in enumerate(targets):
        r = solver.solve(t, seed=seed + i)
        out.append((r.reached, r.q, r.error, r.error_sd, r.observations_of_final, r.fk_evaluations, r.joint_travel,
                    r.reason))
    return out


def _peer(fn, arm: NoisyArm, targets, sigma, radius, seed, **kw):
    out = []
    for i, t in enumerate(targets):
        r = fn(arm.robot, t, radius, seed=seed + i, sensor_noise=sigma, max_evaluations=3000, **kw)
        out.append((r.reached, r.q, r.error, r.error_sd, r.observations_of_final, r.fk_evaluations, r.joint_travel,
                    ""))
    return out


def _solvers():
    from marl_ik_cpp import peers

    return {"ours": _ours,
            "broyden": lambda *a: _peer(peers.broyden_solve, *a),
            "cmaes": lambda *a: _peer(peers.cmaes_solve, *a)}


def noise_sweep(arms: Sequence[str] = NOISE_ARMS, sigmas: Iterable[float] = (0.0, 1e-4, 5e-4, 1e-3), *,
                glitches: Iterable[float] = (0.0,), radius: float = 1e-3, n: int = 200, seed: int = 0,
                solvers: Sequence[str] = ("ours", "broyden", "cmaes")) -> list[NoiseRow]:
    """One row per (arm, sigma, glitch, solver, target): `n` targets of
    ``random_reachable(arm, n, seed=seed)`` per arm, goal `radius` [m], every solver told
    ``sensor_noise = sigma`` and stopping by the same confirmation rule."""
    table = _solvers()
    rows: list[NoiseRow] = []
    for name in arms:
        real = noise_arm(name)
        targets = random_reachable(real, n, seed=seed)
        if real.is_planar:
            targets = targets[:, :2]
        for sigma in sigmas:
            for glitch in glitches:
                for solver in solvers:
                    arm = NoisyArm(real, sigma, seed=seed + 1, glitch=glitch)
                    for i, (reached, q, err, sd, nobs, fk, travel, reason) in enumerate(
                            table[solver](arm, targets, sigma, radius, seed)):
                        rows.append(NoiseRow(name, sigma, glitch, radius, solver, i, bool(reached),
                                             arm.true_error(q, targets[i]), float(err), float(sd), int(nobs),
                                             int(fk), float(travel), reason))
    return rows


def summarise(rows: Sequence[NoiseRow]) -> list[dict]:
    """Per (arm, sigma, glitch, radius, solver): n, reported reached, truly within the radius,
    false reached (reported reached, true error > radius), true error median / max, median samples."""
    groups: dict[tuple, list[NoiseRow]] = {}
    for r in rows:
        groups.setdefault((r.arm, r.sigma, r.glitch, r.radius, r.solver), []).append(r)
    out = []
    for (arm, sigma, glitch, radius, solver), g in groups.items():
        true = np.array([r.true_error for r in g])
        out.append({"arm": arm, "sigma": sigma, "glitch": glitch, "radius": radius, "solver": solver, "n": len(g),
                    "reported_reached": sum(r.reported_reached for r in g),
                    "truly_within": int(np.sum(true <= radius)),
                    "false_reached": sum(r.reported_reached and r.true_error > radius for r in g),
                    "true_median": float(np.median(true)), "true_max": float(np.max(true)),
                    "median_samples": float(np.median([r.fk_evaluations for r in g]))})
    return out
