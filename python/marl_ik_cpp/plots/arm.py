"""What every figure shares: the arm's shape (:func:`arm_points`, :func:`plot_arm`), the colours
of reached and missed targets, and how a figure is saved."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np

from .._core import Robot
from ..specs import robot_from_spec

__all__ = ["MISS", "OK", "PER_SECTION", "arm_points", "obj", "plot_arm", "radius_of", "robot_of", "save"]

OK, MISS = "#1a9850", "#d73027"


def obj(v):
    """A value of a row: parsed if it is the JSON text of a CSV cell."""
    return json.loads(v) if isinstance(v, str) else v


def save(fig, path) -> str:
    """Saves a figure as a PNG (110 dpi, tight) and closes it; returns the path."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return str(path)


def radius_of(rows: Sequence[Mapping]) -> float:
    """The target radius [m] of the rows' config."""
    return float(obj(rows[0]["config"])["target_radius"])


# --------------------------------------------------------------------------- arm geometry


#: Points drawn along each curved section (continuum arms); chains have straight links.
PER_SECTION = 16


def robot_of(spec_or_robot) -> Robot:
    """A Robot, or the robot of a spec (a dict, or its JSON text)."""
    return spec_or_robot if isinstance(spec_or_robot, Robot) else robot_from_spec(obj(spec_or_robot))


def arm_points(spec, q: Sequence[float], *, per_section: int = PER_SECTION) -> np.ndarray:
    """The arm's shape [m] at joint values q, shape (k, 3), base first, tip last.

    One call for every kind of arm: ``robot.points(q, per_section=...)`` (the base,
    every joint origin or section end, ``per_section`` points along each curved
    section, the tip), with consecutive coincident points merged. ``spec`` is a
    robot spec (as rows store it) or a Robot."""
    pts = robot_of(spec).points(np.asarray(obj(q), dtype=float), per_section=per_section)
    keep = np.ones(len(pts), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-12
    return pts[keep]


def plot_arm(ax, spec, q, *, color="#225ea8", label=None, alpha=1.0) -> None:
    """Draws the arm at q on a 2-D axis (planar) or a 3-D axis: a polyline through
    :func:`arm_points`, marked at the joints (continuum arms: at the section ends)."""
    robot = robot_of(spec)
    p = arm_points(robot, q)
    every = PER_SECTION if robot.model_kind == "continuum" else 1
    style = {"color": color, "ms": 3, "lw": 2, "alpha": alpha, "label": label, "markevery": every}
    if getattr(ax, "name", "") == "3d":
        ax.plot(p[:, 0], p[:, 1], p[:, 2], "-o", **style)
    else:
        ax.plot(p[:, 0], p[:, 1], "-o", **style)
