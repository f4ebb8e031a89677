"""Reproducible target sets: every target is the tip position of a joint vector,
so every target is reachable by construction."""

from __future__ import annotations

import numpy as np

from ._core import Robot

__all__ = ["random_reachable"]


def random_reachable(robot: Robot, n: int, *, seed: int = 0) -> np.ndarray:
    """Tip positions [m] of ``n`` joint vectors drawn uniformly within the limits.

    Locked joints stay at their rest value. Returns shape (n, 3); for planar
    arms the z column is 0. The same (robot, n, seed) always gives the same set.
    """
    if n < 0:
        raise ValueError(f"n must be >= 0, got {n}")
    rng = np.random.default_rng(seed)
    lower, upper, rest = robot.lower, robot.upper, robot.rest
    targets = np.empty((n, 3))
    for i in range(n):
        q = rng.uniform(lower, upper)
        locked = np.asarray(robot.locked, dtype=bool)
        q[locked] = rest[locked]
        targets[i] = robot.fk(q)
    return targets
