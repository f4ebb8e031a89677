"""Robots and solver configs as the rows of a result file record them: plain JSON dicts.

- :func:`robot_spec` / :func:`robot_from_spec`: the core's robot spec (``robot_spec.hpp``)
  as a dict, and the robot it describes (a URDF spec carries the file's content
  fingerprint, so a changed file is refused).
- :func:`config_dict` / :func:`config_from_dict`: a ``SolverConfig`` as a dict and back.
- :func:`solver_config`: the one way to build the config of a robot for a goal radius
  (``SolverConfig.for_robot`` unless a config is given), used by every experiment that
  sets its own radius.
"""

from __future__ import annotations

import json
import os
from typing import Mapping, Sequence

from ._core import RangeMode, Robot, RobotSpec, Solver, SolverConfig

__all__ = ["config_dict", "config_from_dict", "default_config", "robot_from_spec", "robot_spec", "solver_config",
           "spec_and_config"]


def robot_spec(robot: str | dict, *, base_link: str | None = None, tip_link: str | None = None,
               n_joints: int | None = None, length: float | None = None, locked: Sequence[str] = ()) -> dict:
    """A plain, JSON-able description of a robot, from which :func:`robot_from_spec` rebuilds it.

    The core's robot spec (``robot_spec.hpp``), the same as ``marl_ik --robot``:
    a string ``"planar"`` (6 joints, 1 m), ``"planar:N"`` or ``"planar:N:LENGTH"``
    (or ``n_joints`` / ``length``), ``"baxter"`` (the shipped left arm), or the path
    of a URDF file (then ``base_link`` and ``tip_link`` are needed); ``locked``
    joints are held at rest besides the robot's own. A URDF spec records the file's
    content fingerprint, so a file changed since is refused when rebuilt. A spec
    dict is returned in its canonical form (pinned, if it was not).
    """
    if isinstance(robot, Robot):
        raise TypeError("pass a robot spec (a string or dict, see robot_spec), not a Robot: rows must "
                        "record how to rebuild the robot")
    if isinstance(robot, dict):
        if base_link or tip_link or n_joints is not None or length is not None or locked:
            raise ValueError("robot_spec: a spec dict takes no base_link, tip_link, n_joints, length or locked")
        spec = RobotSpec.from_json(json.dumps(robot))
    elif isinstance(robot, (str, os.PathLike)) and os.fspath(robot):
        spec = RobotSpec.parse(os.fspath(robot), base_link=base_link, tip_link=tip_link, n_joints=n_joints,
                               length=length, locked=list(locked))
    else:
        raise ValueError(f"robot must be 'planar[:N[:LENGTH]]', 'baxter' or a URDF path, got {robot!r}")
    return json.loads(spec.pinned().to_json())


def robot_from_spec(spec: dict) -> Robot:
    """The robot a :func:`robot_spec` dict describes (ValueError if its URDF file changed since)."""
    return RobotSpec.from_json(json.dumps(spec)).build()


def config_from_dict(d: Mapping) -> SolverConfig:
    """The SolverConfig of a ``SolverConfig.to_dict()`` dict (enum fields may be names): every
    field is set first, then the whole config is validated once."""
    return SolverConfig.from_dict(dict(d))


def config_dict(config: SolverConfig) -> dict:
    """config.to_dict() with JSON types only (tuples as lists), as rows store it."""
    return json.loads(json.dumps(config.to_dict()))


def default_config(spec: dict) -> SolverConfig:
    """The default config of a robot spec's robot: ``SolverConfig.for_robot`` (the paper's
    presets for its two arms), as every surface uses when no preset is named."""
    return SolverConfig.for_robot(robot_from_spec(spec))


def spec_and_config(robot, config=None, base_link: str | None = None, tip_link: str | None = None) -> tuple[dict, dict]:
    """The robot spec and the (validated) config dict of an experiment's arguments: `config`
    None (:func:`default_config`), a SolverConfig or a config dict."""
    spec = robot_spec(robot, base_link=base_link, tip_link=tip_link)
    if config is None:
        config = default_config(spec)
    elif isinstance(config, Mapping):
        config = config_from_dict(config)
    config.validate()
    return spec, config_dict(config)


def solver_config(robot: Robot, config=None, *, radius: float | None = None,
                  given_ranges: bool = False) -> SolverConfig:
    """The config of `robot` for a goal `radius` [m]: `config` (None: ``SolverConfig.for_robot(robot)``;
    a config dict; a SolverConfig, copied), then, with given_ranges, the tile coder's estimated
    ranges computed once on `robot` and fixed (``ranges = given``: a solver of this config never
    samples its arm to find them), then ``target_radius = radius``; validated."""
    if config is None:
        cfg = SolverConfig.for_robot(robot)
    elif isinstance(config, Mapping):
        cfg = SolverConfig.from_dict(dict(config))
    else:
        cfg = config.replace()
    if given_ranges and cfg.ranges == RangeMode.estimate:
        for key, value in Solver(robot, cfg).tile_coder.ranges.items():
            setattr(cfg, key, value)
        cfg.ranges = RangeMode.given
    if radius is not None:
        cfg.target_radius = float(radius)
    cfg.validate()
    return cfg
