"""Reproducible target sets.

- :func:`random_reachable`: the tip positions of random in-limit joint vectors,
  reachable by construction (the paper's "random goals", and the 150 Baxter
  targets).
- :func:`planar_workspace`: a deterministic sunflower (Vogel / Fibonacci) spiral
  of points spread evenly over the reachable disk of a planar arm (the paper's
  142 workspace points).
- :func:`random_reachable_poses`: the tip frames of the same joint draws, shape (n, 4, 4).
- :func:`load_targets` / :func:`save_targets`: any target file (CSV, NPY, JSON), positions
  or poses (7 columns x, y, z, qw, qx, qy, qz); :func:`poses_from_rows` and
  :func:`rows_from_poses` convert between those rows and 4 x 4 frames.
"""

from __future__ import annotations

import os

import numpy as np

from ._core import Robot, check_pose, pose_from_quaternion, quaternion_from_rotation, read_targets

__all__ = [
    "GOLDEN_ANGLE",
    "load_targets",
    "planar_workspace",
    "poses_from_rows",
    "random_reachable",
    "random_reachable_poses",
    "rows_from_poses",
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


def poses_from_rows(rows) -> np.ndarray:
    """The 4 x 4 frames, shape (N, 4, 4), of pose rows x, y, z [m], qw, qx, qy, qz, shape (N, 7)
    (as :func:`load_targets` reads them): each quaternion of norm within 1e-3 of 1, normalised
    (``marl_ik_cpp.pose_from_quaternion``). ValueError naming the row otherwise."""
    r = np.asarray(rows, dtype=float)
    if r.ndim != 2 or r.shape[1] != 7:
        raise ValueError(f"rows must have shape (N, 7) (x, y, z, qw, qx, qy, qz), got {r.shape}")
    out = np.empty((len(r), 4, 4))
    for i, row in enumerate(r):
        try:
            out[i] = pose_from_quaternion(row[:3], row[3:])
        except ValueError as e:
            raise ValueError(f"rows[{i}]: {e}") from None
    return out


def rows_from_poses(poses) -> np.ndarray:
    """Pose rows x, y, z [m], qw, qx, qy, qz, shape (N, 7), of frames of shape (N, 4, 4) (each a
    homogeneous transform, checked as ``marl_ik_cpp.check_pose``); the quaternions have w >= 0."""
    p = np.asarray(poses, dtype=float)
    if p.ndim != 3 or p.shape[1:] != (4, 4):
        raise ValueError(f"poses must have shape (N, 4, 4), got {p.shape}")
    out = np.empty((len(p), 7))
    for i, frame in enumerate(p):
        checked = check_pose(frame, name=f"poses[{i}]")
        out[i, :3] = checked[:3, 3]
        out[i, 3:] = quaternion_from_rotation(checked[:3, :3])
    return out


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
    """Targets from a file: positions [m], shape (N, 3) (a 2-column file gets z = 0), or
    poses, shape (N, 7): x, y, z [m], qw, qx, qy, qz (:func:`poses_from_rows` makes frames).

    The core's reader (``targets_file.hpp``), the same as ``marl_ik sweep --targets``:

    - ``.npy``: float64 or float32, C order, shape (N, 2), (N, 3) or (N, 7);
    - ``.json``: a list of [x, y(, z)] or [x, y, z, qw, qx, qy, qz], or an object with
      a ``"targets"`` list;
    - anything else (``.csv``, ``.txt``): one target per line, values separated by
      commas or whitespace, an optional header ``x,y``, ``x,y,z`` or
      ``x,y,z,qw,qx,qy,qz`` (an ``id`` column may come first), ``#`` comments, an
      optional UTF-8 byte-order mark.

    Every row has as many values as the header or the first row; a pose's quaternion
    (w first) must have a norm within 1e-3 of 1 (kept as written). Raises
    FileNotFoundError for a missing file and ValueError naming the file and line
    for an empty cell, a short or long row, a ';'-separated line, a value that is
    not a finite number, a quaternion that is not of unit norm, or a file without targets.
    """
    data = read_targets(os.fspath(path))
    if data.shape[1] == 2:
        data = np.column_stack([data, np.zeros(len(data))])
    return data


def save_targets(path, targets) -> None:
    """Writes targets as CSV: positions [m], shape (N, 2) or (N, 3), with an ``x,y,z``
    header; poses, shape (N, 7) rows or (N, 4, 4) frames, with ``x,y,z,qw,qx,qy,qz``."""
    t = np.asarray(targets, dtype=float)
    if t.ndim == 3:
        t = rows_from_poses(t)
    elif t.ndim == 2 and t.shape[1] == 7:
        poses_from_rows(t)  # the quaternions must be unit, as load_targets requires
    elif t.ndim != 2 or t.shape[1] not in (2, 3):
        raise ValueError(f"targets must have shape (N, 2), (N, 3), (N, 7) or (N, 4, 4), got {t.shape}")
    if t.shape[1] == 2:
        t = np.column_stack([t, np.zeros(len(t))])
    with open(path, "w") as f:
        f.write("x,y,z,qw,qx,qy,qz\n" if t.shape[1] == 7 else "x,y,z\n")
        for row in t:
            f.write(",".join(repr(float(v)) for v in row) + "\n")
