"""Reproducible target sets.

- :func:`random_reachable`: the tip positions of random in-limit joint vectors,
  reachable by construction (the paper's "random goals", and the 150 Baxter
  targets).
- :func:`planar_workspace`: a deterministic sunflower (Vogel / Fibonacci) spiral
  of points spread evenly over the reachable disk of a planar arm (the paper's
  142 workspace points).
- :func:`load_targets` / :func:`save_targets`: any target file (CSV, NPY, JSON).
"""

from __future__ import annotations

import os

import numpy as np

from ._core import Robot, read_targets

__all__ = [
    "GOLDEN_ANGLE",
    "load_targets",
    "planar_workspace",
    "random_reachable",
    "random_reachable_poses",
    "save_targets",
]

#: The golden angle pi * (3 - sqrt(5)) [rad], the angular step of the sunflower spiral.
GOLDEN_ANGLE = float(np.pi * (3.0 - np.sqrt(5.0)))


def random_reachable(robot: Robot, n: int, *, seed: int = 0) -> np.ndarray:
    """Tip positions [m] of ``n`` joint vectors drawn uniformly within the limits.

    Locked joints stay at their rest value. Returns shape (n, 3); for planar
    arms the z column is 0. The same (robot, n, seed) always gives the same set.
    """
    return np.array([robot.fk(q) for q in _uniform_poses(robot, n, seed)]).reshape(n, 3)


def random_reachable_poses(robot: Robot, n: int, *, seed: int = 0) -> np.ndarray:
    """Tip frames (4 x 4, ``Robot.fk_pose``) of the joint vectors ``random_reachable``
    draws for the same (robot, n, seed): shape (n, 4, 4), their translations equal to its
    positions. Pose targets that the arm reaches; for direction targets take the
    translation and ``frame[:3, :3] @ robot.tool_axis``. ValueError naming the robot if
    it gives no tip frame (``has_orientation`` is False)."""
    return np.array([robot.fk_pose(q) for q in _uniform_poses(robot, n, seed)]).reshape(n, 4, 4)


def _uniform_poses(robot: Robot, n: int, seed: int):
    """n joint vectors uniform within the limits, locked joints at rest (seeded)."""
    if n < 0:
        raise ValueError(f"n must be >= 0, got {n}")
    rng = np.random.default_rng(seed)
    lower, upper, rest = robot.lower, robot.upper, robot.rest
    locked = np.asarray(robot.locked, dtype=bool)
    for _ in range(n):
        q = rng.uniform(lower, upper)
        q[locked] = rest[locked]
        yield q


def planar_workspace(
    n: int = 142,
    *,
    length: float = 1.0,
    r_min: float = 0.05,
    r_max: float = 0.95,
) -> np.ndarray:
    """``n`` targets [m] spread evenly over the annulus ``r_min*length <= |p| <= r_max*length``.

    A sunflower (Vogel) spiral: point k (k = 0 .. n-1) has radius
    ``sqrt(a^2 + (k + 0.5) / n * (b^2 - a^2))`` with ``a = r_min*length`` and
    ``b = r_max*length`` (equal area per point, so the density is uniform over the
    annulus) and angle ``k * GOLDEN_ANGLE`` (137.5 deg), measured from +x. The set
    depends on nothing but the arguments: no random numbers.

    The defaults cover the reachable disk of a planar arm of total ``length``
    (every |p| <= length is reachable when the joints turn through +-180 deg),
    leaving out 5 % at the centre and at the rim, where the arm is folded on
    itself or fully stretched. Returns shape (n, 3) with z = 0.
    """
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    if not np.isfinite(length) or length <= 0.0:
        raise ValueError(f"length must be > 0, got {length}")
    if not 0.0 <= r_min < r_max <= 1.0:
        raise ValueError(f"need 0 <= r_min < r_max <= 1, got r_min={r_min}, r_max={r_max}")
    k = np.arange(n, dtype=float)
    a, b = r_min * length, r_max * length
    radius = np.sqrt(a * a + (k + 0.5) / n * (b * b - a * a))
    angle = k * GOLDEN_ANGLE
    out = np.zeros((n, 3))
    out[:, 0] = radius * np.cos(angle)
    out[:, 1] = radius * np.sin(angle)
    return out


def load_targets(path) -> np.ndarray:
    """Targets [m] from a file, shape (N, 3) (a 2-column file gets z = 0).

    The core's reader (``targets_file.hpp``), the same as ``marl_ik sweep --targets``:

    - ``.npy``: float64 or float32, C order, shape (N, 2) or (N, 3);
    - ``.json``: a list of [x, y(, z)] or an object with a ``"targets"`` list;
    - anything else (``.csv``, ``.txt``): one target per line, values separated by
      commas or whitespace, an optional header ``x,y`` or ``x,y,z`` (an ``id``
      column may come first), ``#`` comments, an optional UTF-8 byte-order mark.

    Every row has as many values as the header or the first row. Raises
    FileNotFoundError for a missing file and ValueError naming the file and line
    for an empty cell, a short or long row, a ';'-separated line, a value that is
    not a finite number, or a file without targets.
    """
    data = read_targets(os.fspath(path))
    if data.shape[1] == 2:
        data = np.column_stack([data, np.zeros(len(data))])
    return data


def save_targets(path, targets) -> None:
    """Writes targets [m], shape (N, 2) or (N, 3), as CSV with an ``x,y,z`` header."""
    t = np.asarray(targets, dtype=float)
    if t.ndim != 2 or t.shape[1] not in (2, 3):
        raise ValueError(f"targets must have shape (N, 2) or (N, 3), got {t.shape}")
    if t.shape[1] == 2:
        t = np.column_stack([t, np.zeros(len(t))])
    with open(path, "w") as f:
        f.write("x,y,z\n")
        for row in t:
            f.write(",".join(repr(float(v)) for v in row) + "\n")
