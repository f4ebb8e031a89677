"""Pose targets (``experiment pose``, issue 19): position and orientation, model-free, ours
against the peers of :mod:`marl_ik_cpp.peers` on the same random reachable frames.

Arms: the Baxter left arm with all seven joints, the example-robot-data Panda and UR5 (left
out, with a note, without the ``robots`` extra) with pose targets at 1 mm and 0.5 degree, and
the 3 x 40 mm continuum arm with direction targets (the frame's position and tool axis
``frame[:3, :3] @ robot.tool_axis``) at 1 mm and 1 degree. Targets:
``random_reachable_poses(arm, n, seed)`` (the tip frames of uniform in-limit joint values).
Solvers, each from the rest pose, one target at a time, stopping at the first observation
within both tolerances: ``ours`` (``SolverConfig.for_robot`` with ``target_radius`` and
``orientation_tolerance``), ``broyden`` and ``least_squares`` (3000 samples a target) and
``cmaes`` (20000, on the first ``cmaes_n`` targets), on the solver's residual
(``orientation_tolerance`` and ``orientation_scale`` passed to them).

A task's target is the frame flattened (16 values, row-major) or the position and the
direction (6 values), so that the rows, files, resume and backends are those of every other
experiment (:class:`~.tasks.TaskBlock`, :class:`~.run.Execution`); the units of work here
unflatten it and build the arm as ``robot_from_spec(spec).with_locked([])`` (no joint locked:
the Baxter's spec is the shipped arm, which locks left_w2; the other arms lock none). Rows: arm, target_kind, solver, reached, error [m], angle_error [rad],
fk_evaluations, joint_travel, seconds, setup_evaluations (ours: the solver's and the robot's
set-up samples, for the whole run, not charged to the rows), q. Seeds: target i of a block
uses seed + i, for every solver. The report section and the figures are this module's own.
"""

from __future__ import annotations

import functools
import json
import logging
import time
from typing import Callable, Sequence

import numpy as np

from .. import Robot, Solver, SolverConfig
from ..arms import EXAMPLE_ROBOTS, example_robot_urdf
from ..display import fmt
from ..peers import PEERS, missing_extra
from ..rows import RowSchema
from ..specs import config_dict, config_from_dict, robot_from_spec, robot_spec
from ..targets import random_reachable_poses
from .arguments import positive_int
from .registry import Command, Experiment, Figure, Plan, Step, register
from .run import Execution, ExperimentResult, RunOptions, resumed_note, wrote_line
from .tasks import TaskBlock, TaskList

__all__ = ["ARMS", "EXPERIMENT", "ROWS", "arm_cases", "pose_experiment", "unflatten"]

#: name -> (target kind, orientation tolerance [deg]); the radius is 1 mm for all.
ARMS = {"baxter7": ("pose", 0.5), "panda": ("pose", 0.5), "ur5": ("pose", 0.5), "continuum_3x40": ("direction", 1.0)}
SOLVERS = ("ours", "broyden", "least_squares", "cmaes")
RADIUS = 1e-3  #: [m]
#: FK samples a peer may spend on one target (as bench/pose.py).
BUDGET = {"broyden": 3000, "least_squares": 3000, "cmaes": 20000}

ROWS = RowSchema(("reached", "error", "angle_error", "fk_evaluations", "joint_travel", "seconds",
                  "setup_evaluations", "q"),
                 compare=("reached", "error", "angle_error", "fk_evaluations", "joint_travel", "q"),
                 place=(None, "target_index"), fields_before_robot=True)

log = logging.getLogger("marl_ik_cpp.experiment")


# --------------------------------------------------------------------------- arms and targets


def _spec(name: str) -> dict | None:
    """The robot spec of arm `name` (None for Panda or UR5 without the robots extra)."""
    if name == "baxter7":
        return {"kind": "baxter_left_arm"}  # built with no joint locked (_robot)
    if name == "continuum_3x40":
        return {"kind": "continuum", "preset": "3x40"}
    try:
        path = example_robot_urdf(name)
    except (ImportError, FileNotFoundError) as e:
        log.warning("experiment pose leaves out %s: %s", name, e)
        return None
    return robot_spec(str(path), base_link=EXAMPLE_ROBOTS[name].base_link, tip_link=EXAMPLE_ROBOTS[name].tip_link)


_ROBOTS: dict = {}


def _robot(spec: dict) -> Robot:
    """The arm of a row: the spec's robot with no joint locked (``with_locked([])``: the Baxter
    with all seven joints, its rest pose kept; the other arms have no locks), built once per process."""
    key = json.dumps(spec, sort_keys=True)
    if key not in _ROBOTS:
        if len(_ROBOTS) > 64:
            _ROBOTS.clear()
        _ROBOTS[key] = robot_from_spec(spec).with_locked([])
    return _ROBOTS[key]


def _solver(spec: dict, config: dict) -> Solver:
    key = json.dumps([spec, config], sort_keys=True)
    if key not in _ROBOTS:
        _ROBOTS[key] = Solver(_robot(spec), config_from_dict(config))
    return _ROBOTS[key]


def unflatten(target) -> tuple[np.ndarray, dict]:
    """A task's target as a solve takes it: a (4, 4) frame of 16 values, or a position and
    ``direction=`` of 6 values."""
    t = np.asarray(target, dtype=float)
    if t.shape == (16,):
        return t.reshape(4, 4), {}
    if t.shape == (6,):
        return t[:3], {"direction": t[3:]}
    raise ValueError(f"a pose task's target has 16 (a frame) or 6 (position, direction) values, got {t.shape}")


def _targets(robot: Robot, kind: str, n: int, seed: int) -> np.ndarray:
    frames = random_reachable_poses(robot, n, seed=seed)
    if kind == "pose":
        return frames.reshape(n, 16)
    return np.array([np.concatenate([f[:3, 3], f[:3, :3] @ robot.tool_axis]) for f in frames]).reshape(n, 6)


def _config(robot: Robot, tolerance_deg: float) -> dict:
    return config_dict(SolverConfig.for_robot(robot).replace(target_radius=RADIUS,
                                                            orientation_tolerance=float(np.radians(tolerance_deg))))


# --------------------------------------------------------------------------- the units of work


def _row(r, seconds: float, setup: int) -> dict:
    return {"reached": bool(r.reached), "error": float(r.error), "angle_error": float(r.angle_error),
            "fk_evaluations": int(r.fk_evaluations), "joint_travel": float(r.joint_travel), "seconds": seconds,
            "setup_evaluations": setup, "q": [float(v) for v in np.asarray(r.q)]}


def ours(robot: dict, config: dict, targets: list, seed: int, threads: int = 1, history: bool = False) -> list[dict]:
    """Each target alone by ``Solver.solve`` (target i with seed + i), timed one by one."""
    del threads, history
    solver = _solver(robot, config)
    setup = int(solver.setup_evaluations + solver.robot.setup_evaluations)
    out = []
    for i, t in enumerate(targets):
        target, kw = unflatten(t)
        t0 = time.perf_counter()
        r = solver.solve(target, seed=int(seed) + i, **kw)
        out.append(_row(r, time.perf_counter() - t0, setup))
    return out


def peer(name: str, robot: dict, config: dict, targets: list, seed: int, threads: int = 1,
         history: bool = False) -> list[dict]:
    """Each target alone by the peer `name` (seed + i) on the solver's residual, within BUDGET[name]."""
    del threads, history
    arm, solve = _robot(robot), PEERS[name]
    out = []
    for i, t in enumerate(targets):
        target, kw = unflatten(t)
        r = solve(arm, target, config["target_radius"], seed=int(seed) + i, max_evaluations=BUDGET[name],
                  orientation_tolerance=config["orientation_tolerance"],
                  orientation_scale=config["orientation_scale"], **kw)
        out.append(_row(r, float(r.seconds), 0))
    return out


def arm_cases(arms: Sequence[str]) -> dict[str, tuple[dict, str, float]]:
    """name -> (robot spec, target kind, orientation tolerance [deg]) of the arms available
    (ValueError naming an unknown one)."""
    out = {}
    for name in arms:
        if name not in ARMS:
            raise ValueError(f"arms: unknown arm {name!r}; known: {', '.join(ARMS)}")
        spec = _spec(name)
        if spec is not None:
            out[name] = (spec, *ARMS[name])
    return out


def _blocks(name: str, arm: str, spec: dict, kind: str, tol: float, n: int, seed: int,
            solvers: Sequence[str], cmaes_n: int) -> list[TaskBlock]:
    robot = _robot(spec)
    targets, config = _targets(robot, kind, n, seed), _config(robot, tol)
    blocks = []
    for s in solvers:
        t = targets[:cmaes_n] if s == "cmaes" else targets
        work = ours if s == "ours" else functools.partial(peer, s)
        blocks.append(TaskBlock(name, spec, config, t, 1, seed, {"arm": arm, "target_kind": kind, "solver": s},
                                ROWS, work))
    return blocks


# --------------------------------------------------------------------------- the experiment


class _Cells:
    """Per (arm, solver), row by row: the numbers of the summary."""

    def __init__(self) -> None:
        self.cells: dict[tuple, dict] = {}

    def add(self, r: dict) -> None:
        c = self.cells.setdefault((r["arm"], r["solver"]), {k: [] for k in ("reached", "fk", "travel", "error",
                                                                            "angle", "seconds")})
        c["setup"] = r["setup_evaluations"]
        for k, v in (("reached", r["reached"]), ("fk", r["fk_evaluations"]), ("travel", r["joint_travel"]),
                     ("error", r["error"]), ("angle", r["angle_error"]), ("seconds", r["seconds"])):
            c[k].append(v)

    def result(self) -> list[dict]:
        def med(xs, scale=1.0):
            return float(scale * np.median(xs)) if len(xs) else None

        out = []
        for (arm, solver), c in self.cells.items():
            ok = np.asarray(c["reached"], dtype=bool)
            fk = np.asarray(c["fk"], dtype=float)
            pick = lambda k: np.asarray(c[k], dtype=float)[ok]  # noqa: E731
            out.append({"arm": arm, "solver": solver, "n": len(ok), "reached": int(ok.sum()),
                        "median_samples": med(fk[ok]), "p90_samples": float(np.percentile(fk, 90)),
                        "median_travel": med(pick("travel")), "median_error_mm": med(pick("error"), 1e3),
                        "max_error_mm": float(1e3 * pick("error").max()) if ok.any() else None,
                        "median_angle_deg": med(pick("angle"), 180 / np.pi),
                        "max_angle_deg": float(np.degrees(pick("angle").max())) if ok.any() else None,
                        "median_seconds": med(c["seconds"]), "setup_evaluations": c["setup"]})
        return out


def pose_experiment(arms: Sequence[str] = tuple(ARMS), *, n: int = 200, solvers: Sequence[str] = SOLVERS,
                    cmaes_n: int = 50, seed: int = 7, name: str = "pose", say: Callable[[str], None] | None = None,
                    options: RunOptions | None = None, **run) -> ExperimentResult:
    """`n` random reachable frames per arm of `arms` (those available), solved by each of
    `solvers` (CMA-ES on the first `cmaes_n`); `seed`: of the targets
    (``random_reachable_poses``) and of the solves (target i: seed + i); `say` gets a line per
    arm left out; `run`: the fields of :class:`RunOptions`, or `options`."""
    opts = RunOptions.build(options, run, "pose_experiment")
    for s in solvers:
        if s not in SOLVERS:
            raise ValueError(f"solvers: unknown solver {s!r}; known: {', '.join(SOLVERS)}")
    cases = arm_cases(arms)
    if say:
        for a in arms:
            if a not in cases:
                say(f"{name}: left out {a} (needs the robots extra: pip install 'marl_ik_cpp[robots]')")
    if not cases:
        raise ValueError(f"arms: none of {', '.join(arms)} is available (Panda and UR5 need the robots extra)")
    blocks = [b for arm, (spec, kind, tol) in cases.items()
              for b in _blocks(name, arm, spec, kind, tol, n, seed, solvers, cmaes_n)]
    cells = _Cells()
    execution = Execution(TaskList(blocks, ROWS), opts, name, "pose", history=False)
    execution.run(cells.add)
    summary = {"n": n, "seed": seed, "cmaes_n": cmaes_n, "radius_m": RADIUS, "solvers": list(solvers),
               "arms": {a: {"target_kind": k, "orientation_tolerance_deg": t} for a, (_, k, t) in cases.items()},
               "cells": cells.result()}
    return execution.finish(ExperimentResult(name, "pose", None, summary))


def summary_lines(r: ExperimentResult) -> list[str]:
    """A line per (arm, solver): reached, median samples and travel."""
    return [f"{r.name} {c['arm']} {c['solver']}: reached {c['reached']}/{c['n']}, median samples "
            f"{fmt(c['median_samples'], '.0f')}, median travel {fmt(c['median_travel'], '.2f')}"
            for c in r.summary["cells"]]


# --------------------------------------------------------------------------- the report section


_INTRO = ("Random reachable frames (`random_reachable_poses`: the tip frames of uniform in-limit joint values), the "
          "same for every solver, each solved alone from the rest pose; every solver stops at its first observation "
          "within 1 mm and the angle (the continuum arm: direction targets, the tool axis along a vector). Ours: "
          "`SolverConfig.for_robot`; the peers (`marl_ik_cpp.peers`) on the solver's residual, 3000 samples a target "
          "(CMA-ES 20000, on the first {cmaes_n}). Samples are FK evaluations (set-up not charged: ours spends "
          "the set-up column once per arm); samples, travel, errors and angles: medians and largest over the "
          "reached targets, the 90th percentile of samples over all; travel is the sum of |dq|_1 over every motion.")


def _section(src) -> list[str]:
    docs = src.docs_of_kind("pose")
    if not docs:
        return []
    L = ["## Pose targets: position and orientation (issue 19)", ""]
    for doc in docs:
        s = doc["summary"]
        L += [_INTRO.format(cmaes_n=s["cmaes_n"]) + f" `{doc['experiment']}`: {s['n']} targets per arm, seed "
              f"{s['seed']} ({src.time(doc['experiment'])}).", "",
              "| arm | target | solver | reached | median samples | 90th pct samples | median travel | "
              "median error [mm] | largest error [mm] | median angle [deg] | largest angle [deg] | set-up |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for c in s["cells"]:
            a = s["arms"][c["arm"]]
            L.append(f"| {c['arm']} | {a['target_kind']}, 1 mm / {a['orientation_tolerance_deg']:g} deg | "
                     f"{c['solver']} | {c['reached']}/{c['n']} | {fmt(c['median_samples'], '.0f')} | "
                     f"{fmt(c['p90_samples'], '.0f')} | {fmt(c['median_travel'], '.2f')} | "
                     f"{fmt(c['median_error_mm'], '.3f')} | {fmt(c['max_error_mm'], '.3f')} | "
                     f"{fmt(c['median_angle_deg'], '.2f')} | {fmt(c['max_angle_deg'], '.2f')} | "
                     f"{c['setup_evaluations']} |")
        L += ["", src.figure(doc["experiment"], "pose", "frames", "solved poses with tool axes"), "",
              src.figure(doc["experiment"], "pose", "samples", "samples per solver"), ""]
    return L


# --------------------------------------------------------------------------- the figures


def _frame_rows(doc: dict, k: int) -> list[dict]:
    """The first k pose rows of ours (of the first arm with pose targets), else of the first solver."""
    rows = [r for r in doc["rows"] if r["target_kind"] == "pose"] or doc["rows"]
    arm = rows[0]["arm"]
    mine = [r for r in rows if r["arm"] == arm and r["solver"] == "ours"] or [r for r in rows if r["arm"] == arm]
    return mine[:k]


def _draw_frames(doc: dict, path, timings) -> str:
    """A 3-D plot of a few targets' frames (x, y, z in red, green, blue) and, from each
    solved tip, its tool axis (black, dashed where the solve missed)."""
    import matplotlib.pyplot as plt

    rows = _frame_rows(doc, 6)
    robot = _robot(rows[0]["robot"])
    size = 0.08 * robot.reach
    fig = plt.figure(figsize=(6.5, 6))
    ax = fig.add_subplot(projection="3d")
    for r in rows:
        target, kw = unflatten(r["target"])
        if kw:
            p, axes = target, [(kw["direction"], "tab:blue")]
        else:
            p, axes = target[:3, 3], [(target[:3, j], c) for j, c in enumerate(("tab:red", "tab:green", "tab:blue"))]
        for v, c in axes:
            ax.quiver(*p, *(size * v), color=c, linewidth=2)
        tip = robot.fk_pose(np.asarray(r["q"]))
        tool = tip[:3, :3] @ robot.tool_axis
        ax.quiver(*tip[:3, 3], *(1.4 * size * tool), color="k", linewidth=1, linestyle="-" if r["reached"] else "--")
        ax.scatter(*tip[:3, 3], color="k", s=8)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(f"{rows[0]['arm']}, {rows[0]['solver']}: target frames (x y z: red green blue) and\n"
                 "the reached tips' tool axes (black)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)


def _draw_samples(doc: dict, path, timings) -> str:
    """Samples per target (log scale) of every solver, one panel per arm; reached targets only."""
    import matplotlib.pyplot as plt

    arms = list(dict.fromkeys(r["arm"] for r in doc["rows"]))
    fig, axes = plt.subplots(1, len(arms), figsize=(3.2 * len(arms) + 1, 3.6), squeeze=False)
    for ax, arm in zip(axes[0], arms):
        solvers = list(dict.fromkeys(r["solver"] for r in doc["rows"] if r["arm"] == arm))
        data = [[r["fk_evaluations"] for r in doc["rows"] if r["arm"] == arm and r["solver"] == s and r["reached"]]
                or [np.nan] for s in solvers]
        ax.boxplot(data, showfliers=True)
        ax.set_xticks(range(1, len(solvers) + 1), solvers)
        ax.set_yscale("log")
        ax.set_title(arm, fontsize=9)
        ax.tick_params(axis="x", labelrotation=30, labelsize=8)
    axes[0][0].set_ylabel("FK samples, reached targets")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)


# --------------------------------------------------------------------------- the command line


def _arguments(p) -> None:
    p.add_argument("--quick", action="store_true", help="5 Baxter-7 targets, ours and broyden (seconds)")
    p.add_argument("--n", type=positive_int, default=None, help="targets per arm (default 200; --quick 5)")
    p.add_argument("--arms", default=None, help=f"comma-separated arms of {', '.join(ARMS)} (default: all)")
    p.add_argument("--solvers", default=None, help=f"comma-separated solvers of {', '.join(SOLVERS)} (default: all)")
    p.add_argument("--cmaes-n", type=positive_int, default=50, help="CMA-ES on the first N targets (default 50)")
    p.add_argument("--name", default="pose", help="base name of the output files")


def _command(args, cli) -> ExperimentResult:
    arms = args.arms.split(",") if args.arms else (["baxter7"] if args.quick else list(ARMS))
    solvers = args.solvers.split(",") if args.solvers else (["ours", "broyden"] if args.quick else list(SOLVERS))
    missing = missing_extra(solvers)
    if missing:
        cli.error(f"--solvers {missing[0]} needs the peers extra: pip install 'marl_ik_cpp[peers]'")
    try:
        return pose_experiment(arms, n=args.n or (5 if args.quick else 200), solvers=solvers, cmaes_n=args.cmaes_n,
                               seed=args.seed, name=args.name, say=cli.say, options=cli.options)
    except ValueError as e:
        cli.error(str(e))


def _lines(r: ExperimentResult, args) -> list[str]:
    return summary_lines(r) + [wrote_line(r)]


# --------------------------------------------------------------------------- the reproduction


def _reproduce(plan: Plan) -> ExperimentResult:
    if plan.quick:
        r = pose_experiment(("baxter7",), n=5, solvers=("ours", "broyden"), seed=plan.seed, options=plan.options)
    else:
        solvers = [s for s in SOLVERS if s not in missing_extra(SOLVERS)]
        r = pose_experiment(n=30, solvers=solvers, cmaes_n=10, seed=plan.seed, say=plan.say, options=plan.options)
    for line in summary_lines(r):
        plan.say(line)
    plan.say(f"{r.name}: {r.solves} solves  [{r.wall_time:.1f} s]{resumed_note(r)}")
    return r


EXPERIMENT = register(Experiment(
    name="pose",
    kind="pose",
    rows=ROWS,
    section=_section,
    figures=(Figure("frames", _draw_frames), Figure("samples", _draw_samples)),
    commands=(Command("pose", "pose and direction targets (issue 19): ours against Broyden, least squares and "
                      "CMA-ES on the Baxter-7, Panda, UR5 and the 3 x 40 mm continuum arm", _arguments, _command,
                      _lines),),
    steps=(Step("pose", _reproduce, order=110),),
    order=60,
))
