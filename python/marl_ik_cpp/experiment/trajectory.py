"""Learning carried over along a path (``experiment trajectory``): targets along a line, a
circle and a figure eight, 5 mm and 2 cm apart, each path one ``solve_sequence``; samples
and joint travel per target, the tip error along the path (:mod:`.carryover`).
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from ..specs import config_dict, robot_from_spec, robot_spec, solver_config
from .arguments import float_list
from .carryover import (ROWS, SHAPES, Cases, CarryOverResult, add_arguments, path_centre, path_targets,
                        path_targets_count, run_carryover, say_solves, sequence_block)
from .registry import Command, Experiment, Figure, Plan, Step, register
from .run import RunOptions, wrote_line

__all__ = ["EXPERIMENT", "trajectory"]


def trajectory(
    robot: str | dict = "baxter",
    *,
    shapes: Sequence[str] = SHAPES,
    spacings: Sequence[float] = (0.005, 0.02),
    radius: float = 0.008,
    config=None,
    seed: int = 0,
    name: str = "trajectory",
    say: Callable[[str], None] | None = None,
    options: RunOptions | None = None,
    **run,
) -> CarryOverResult:
    """Each shape at each spacing: one :meth:`~marl_ik_cpp.Solver.solve_sequence` along
    ``path_targets(shape, centre, spacing, n)`` with n = PATH_LENGTH / spacing + 1
    (100 targets 5 mm apart, 25 targets 2 cm apart), a fresh solver each, goal radius
    `radius` [m]. The summary gives the medians from the 11th target on. Every spacing must
    be finite, > 0 and give at most MAX_PATH_TARGETS targets (ValueError naming `spacings`,
    before anything runs). `say` gets a line per path as it is done; `run`: the fields of
    :class:`RunOptions`, or `options`."""
    counts = [path_targets_count(spacing) for spacing in spacings]  # every spacing checked before any solve
    opts = RunOptions.build(options, run, "trajectory")
    spec = robot_spec(robot)
    arm = robot_from_spec(spec)
    cfg = solver_config(arm, config, radius=radius)
    c = config_dict(cfg)
    centre = path_centre(spec, arm)
    blocks, sizes = [], {}
    for shape in shapes:
        for spacing, n in zip(spacings, counts):
            targets = path_targets(shape, centre, spacing, n, planar=arm.is_planar)
            blocks.append(sequence_block(name, {"shape": shape, "spacing": float(spacing)}, spec, c, targets, seed))
            sizes[(shape, float(spacing))] = n
    cases = Cases(("shape", "spacing"), skip=10)

    def add(r: dict) -> None:
        g = cases.add(r)
        n = sizes[(r["shape"], r["spacing"])]
        if say and r["index"] == n - 1:
            tail = g["fk"]
            say(f"{name} {r['shape']} {1000 * r['spacing']:g} mm: reached {g['reached']}/{n}, "
                f"median samples after 10: {np.median(tail) if tail else '-'}")

    def summary() -> dict:
        return {"robot": spec, "config": c, "seed": seed, "centre": [float(v) for v in centre],
                "cases": cases.result()}

    return run_carryover(name, "trajectory", blocks, add, summary, opts)


# --------------------------------------------------------------------------- the command line


def _arguments(p) -> None:
    add_arguments(p, robot=True, peers=False)
    p.add_argument("--shapes", default="line,circle,figure8", help="comma-separated: line, circle, figure8")
    p.add_argument("--spacings", type=float_list, default=[0.005, 0.02],
                   help="distances between targets [m] (default 0.005,0.02)")
    p.add_argument("--name", default=None, help="base name of the output files")


def _command(args, cli) -> CarryOverResult:
    return trajectory(args.robot, shapes=[s for s in args.shapes.split(",") if s], spacings=args.spacings,
                      radius=args.radius, seed=args.seed, name=args.name or "trajectory", say=cli.say,
                      options=cli.options)


def _lines(r: CarryOverResult, args) -> list[str]:
    return [wrote_line(r)]


# --------------------------------------------------------------------------- the reproduction


def _baxter(plan: Plan) -> CarryOverResult:
    return say_solves(plan, trajectory("baxter", shapes=("circle",) if plan.quick else SHAPES,
                                       spacings=(0.005,) if plan.quick else (0.005, 0.02), seed=plan.seed,
                                       name="baxter_trajectory", options=plan.options))


def _baxter_1mm(plan: Plan) -> CarryOverResult:
    return say_solves(plan, trajectory("baxter", radius=0.001, seed=plan.seed, name="baxter_trajectory_1mm",
                                       options=plan.options))


EXPERIMENT = register(Experiment(
    name="trajectory",
    kind="trajectory",
    rows=ROWS,
    section="carry-over",
    figures=(Figure("", "trajectory"),),
    commands=(Command("trajectory", "learning carried over along a line, a circle and a figure eight "
                      "(solve_sequence)", _arguments, _command, _lines),),
    steps=(Step("baxter_trajectory", _baxter, order=100),
           Step("baxter_trajectory_1mm", _baxter_1mm, order=103, full_only=True)),
    order=50,
))
