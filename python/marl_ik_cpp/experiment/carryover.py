"""What the carry-over experiments share (issue 12): :mod:`.trajectory`, :mod:`.many_targets`
and :mod:`.many_joints` run :meth:`marl_ik_cpp.Solver.solve_sequence` (one arm, targets in
order, what was learnt kept) beside per-target solves and the model-free peers of
:mod:`marl_ik_cpp.peers` on the same targets with the same FK: the model-less Broyden
controller with restarts (each target alone, and ``broyden_sequence``: its memory variant,
the targets in order), scipy's ``least_squares``, CMA-ES and Nelder-Mead (the last three
need the ``peers`` extra).

Their rows (:data:`ROWS`, one per (case, solver, target)) hold the labels, the target's
``index`` in its sequence, its seed, the target, ``reached``, ``error`` [m],
``fk_evaluations`` and ``joint_travel``, then the robot spec and the config. They run on
the execution layer of every experiment (threads or Ray, rows written as they come,
``resume``): a sequence is one unit of work (target i depends on targets 0..i-1), solved
by one call; the peers and the per-target solves are batched as usual. Seeds: target i of
a sequence uses ``seed + i``; per-target solves and peers use the same seed per target.
"""

from __future__ import annotations

import functools
import logging
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np

from .._core import Solver
from ..backends import cached_solver
from ..peers import broyden_sequence
from ..peers import PEERS, missing_extra
from ..rows import RowSchema
from ..specs import config_from_dict, robot_from_spec
from ..targets import random_reachable
from .arguments import positive_int
from .registry import Plan
from .run import Execution, ExperimentResult, RunOptions, resumed_note
from .tasks import TaskBlock, TaskList

__all__ = ["CarryOverResult", "MAX_PATH_TARGETS", "PATH_LENGTH", "ROWS", "SHAPES", "path_targets", "peer_blocks", "per_target_block",
           "path_targets_count", "sequence_block"]

#: The path shapes of :func:`~.trajectory.trajectory`.
SHAPES = ("line", "circle", "figure8")
#: The length of every path [m] (100 targets 5 mm apart; 25 targets 2 cm apart).
PATH_LENGTH = 0.495
#: The most targets of one path of :func:`~.trajectory.trajectory` (a spacing of 4.95 um at
#: the least): each is a solve with its rows, kept in memory until the experiment's files are written.
MAX_PATH_TARGETS = 100_000
#: The pose whose tip is the centre of the paths, per robot kind.
_CENTRE_POSE = {"baxter_left_arm": [0.0, -0.3, 0.0, 1.2, 0.0, 0.8, 0.0]}
_PEER_BUDGET = 20000  # FK evaluations a peer may spend on one target

#: The rows of the carry-over experiments.
ROWS = RowSchema(("reached", "error", "fk_evaluations", "joint_travel"), place=(None, "index"),
                 fields_before_robot=True)

log = logging.getLogger("marl_ik_cpp.experiment")


@dataclass
class CarryOverResult(ExperimentResult):
    """Rows (one per (case, solver, target)), a summary per case and solver, the files."""


# --------------------------------------------------------------------------- paths


def _resample(curve: np.ndarray, spacing: float, n: int) -> np.ndarray:
    """n points along a dense polyline, `spacing` [m] apart by arc length."""
    seg = np.linalg.norm(np.diff(curve, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    want = spacing * np.arange(n)
    if want[-1] > s[-1] * (1 + 1e-6):
        raise ValueError(f"a path of {n} targets {spacing} m apart is longer than the curve ({s[-1]:.3f} m)")
    return np.stack([np.interp(want, s, curve[:, k]) for k in range(3)], axis=1)


def path_targets_count(spacing) -> int:
    """The targets of a path `spacing` [m] apart: PATH_LENGTH / spacing + 1, at most
    MAX_PATH_TARGETS. ValueError naming `spacings` otherwise."""
    try:
        value = float(spacing)
    except (TypeError, ValueError):
        raise ValueError(f"spacings must be numbers [m], got {spacing!r}") from None
    if not (np.isfinite(value) and value > 0):
        raise ValueError(f"spacings must be finite and > 0 [m], got {spacing!r}")
    n = PATH_LENGTH / value + 1
    if n > MAX_PATH_TARGETS:
        raise ValueError(f"spacings: {value:g} m gives {n:.4g} targets on a {PATH_LENGTH} m path, more than the "
                         f"{MAX_PATH_TARGETS} allowed (MAX_PATH_TARGETS); use a spacing >= "
                         f"{PATH_LENGTH / (MAX_PATH_TARGETS - 1):.3g} m")
    return int(np.floor(PATH_LENGTH / value + 1e-9)) + 1


def path_targets(shape: str, centre, spacing: float, n: int, *, planar: bool = False) -> np.ndarray:
    """n targets [m], `spacing` apart along a path of length PATH_LENGTH through `centre`:
    a line (along y), a circle or a figure eight (a lemniscate of Gerono), in the y-z plane
    (the x-y plane for planar arms). Returns shape (n, 3)."""
    if shape not in SHAPES:
        raise ValueError(f"shape must be one of {', '.join(SHAPES)}, got {shape!r}")
    if not (np.isfinite(spacing) and spacing > 0):
        raise ValueError(f"spacing must be > 0, got {spacing}")
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    c = np.asarray(centre, dtype=float)
    t = np.linspace(0.0, 1.0, 20001)
    if shape == "line":
        u, v = (t - 0.5) * PATH_LENGTH, 0.0 * t
    elif shape == "circle":
        r = PATH_LENGTH / (2 * np.pi)
        u, v = r * np.cos(2 * np.pi * t), r * np.sin(2 * np.pi * t)
    else:  # Gerono's lemniscate x = a sin s, y = a sin s cos s; its length is about 6.097 a
        a = PATH_LENGTH / 6.0972
        s = 2 * np.pi * t
        u, v = a * np.sin(s), a * np.sin(s) * np.cos(s)
    a_axis, b_axis = (np.array([1.0, 0, 0]), np.array([0, 1.0, 0])) if planar else (np.array([0, 1.0, 0]),
                                                                                     np.array([0, 0, 1.0]))
    curve = c + np.outer(u, a_axis) + np.outer(v, b_axis)
    return _resample(curve, spacing, n)


def path_centre(spec: Mapping, robot) -> np.ndarray:
    """The centre of the paths [m] (3,) of an arm: the tip at :data:`_CENTRE_POSE` (the Baxter),
    60 % of the reach off the x axis (a planar arm), or halfway between the rest tip and a
    random reachable one."""
    q = _CENTRE_POSE.get(spec.get("kind"))
    if q is not None:
        return robot.fk(q)
    if robot.is_planar:  # 60 % of the reach, off the x axis
        return 0.6 * robot.reach * np.array([np.cos(0.5), np.sin(0.5), 0.0])
    # another arm: the tip halfway between rest and a random pose
    return 0.5 * (robot.fk(robot.rest) + random_reachable(robot, 1, seed=0)[0])


# --------------------------------------------------------------------------- the units of work


def _fields(r) -> dict:
    return {"reached": bool(r.reached), "error": float(r.error), "fk_evaluations": int(r.fk_evaluations),
            "joint_travel": float(r.joint_travel)}


def in_sequence(robot: dict, config: dict, targets: list, seed: int, threads: int = 1,
                history: bool = False) -> list[dict]:
    """The targets in order by a fresh solver's ``solve_sequence`` (target i with seed + i)."""
    del threads, history
    solver = Solver(robot_from_spec(robot), config_from_dict(config))
    return [_fields(r) for r in solver.solve_sequence(np.asarray(targets, dtype=float), seed=int(seed))]


def per_target(robot: dict, config: dict, targets: list, seed: int, threads: int = 1,
               history: bool = False) -> list[dict]:
    """Each target alone (``solve_many``, target i with seed + i)."""
    del history
    results = cached_solver(robot, config).solve_many(np.asarray(targets, dtype=float), seed=int(seed),
                                                      threads=int(threads))
    return [_fields(r) for r in results]


def peer(name: str, robot: dict, config: dict, targets: list, seed: int, threads: int = 1,
         history: bool = False) -> list[dict]:
    """Each target alone by the peer `name` of :data:`marl_ik_cpp.peers.PEERS` (seed + i), to the
    config's target radius, within :data:`_PEER_BUDGET` FK evaluations."""
    del threads, history
    arm, solve = robot_from_spec(robot), PEERS[name]
    return [_fields(solve(arm, np.asarray(t, dtype=float), config["target_radius"], seed=int(seed) + i,
                          max_evaluations=_PEER_BUDGET)) for i, t in enumerate(targets)]


def peer_in_sequence(robot: dict, config: dict, targets: list, seed: int, threads: int = 1,
                     history: bool = False) -> list[dict]:
    """The targets in order by the memory variant of the Broyden controller
    (:func:`marl_ik_cpp.peers.broyden_sequence`, target i with seed + i)."""
    del threads, history
    results = broyden_sequence(robot_from_spec(robot), np.asarray(targets, dtype=float), config["target_radius"],
                               seed=int(seed), max_evaluations=_PEER_BUDGET)
    return [_fields(r) for r in results]


#: The peers that solve the targets in order, as one arm: their units are sequences.
SEQUENCE_PEERS = {"broyden_sequence": peer_in_sequence}
#: Every peer of the carry-over experiments, strongest first; the default of --peers.
ALL_PEERS = ("broyden", "broyden_sequence", "least_squares", "cmaes", "nelder_mead")


def sequence_block(name: str, labels: Mapping, spec: dict, config: dict, targets, seed: int) -> TaskBlock:
    """The targets in sequence (solver label ``marl_ik_sequence``)."""
    return TaskBlock(name, spec, config, targets, 1, seed, {**labels, "solver": "marl_ik_sequence"}, ROWS,
                     in_sequence, sequence=True)


def per_target_block(name: str, labels: Mapping, spec: dict, config: dict, targets, seed: int,
                     solver: str) -> TaskBlock:
    """Each target alone by ours, labelled `solver`."""
    return TaskBlock(name, spec, config, targets, 1, seed, {**labels, "solver": solver}, ROWS, per_target)


def peer_blocks(name: str, labels: Mapping, spec: dict, config: dict, targets, seed: int,
                peers: Sequence[str]) -> list[TaskBlock]:
    """One block per peer (ValueError naming an unknown one)."""
    for p in peers:
        if p not in PEERS and p not in SEQUENCE_PEERS:
            raise ValueError(f"peers: unknown peer {p!r}; known: {', '.join(ALL_PEERS)}")
    return [TaskBlock(name, spec, config, targets, 1, seed, {**labels, "solver": p}, ROWS, SEQUENCE_PEERS[p],
                      sequence=True) if p in SEQUENCE_PEERS else
            TaskBlock(name, spec, config, targets, 1, seed, {**labels, "solver": p}, ROWS, functools.partial(peer, p))
            for p in peers]


def available_peers(peers: Sequence[str] = ALL_PEERS) -> tuple[str, ...]:
    """The peers whose module is installed (Broyden's need none)."""
    missing = set(missing_extra(peers))
    return tuple(p for p in peers if p not in missing)


# --------------------------------------------------------------------------- statistics


class Cases:
    """Per (case, solver), row by row: targets reached, and over the rows with index >= skip
    the median samples and joint travel (all rows, and the reached ones), the largest error."""

    def __init__(self, case_keys: Sequence[str], skip: int = 0) -> None:
        self.case_keys, self.skip = tuple(case_keys), skip
        self.groups: dict[tuple, dict] = {}

    def add(self, r: Mapping) -> dict:
        """Adds a row; returns its group's numbers so far."""
        key = tuple(r[k] for k in self.case_keys) + (r["solver"],)
        g = self.groups.get(key)
        if g is None:
            g = self.groups[key] = {"n": 0, "reached": 0, "fk": [], "fk_reached": [], "travel": [], "error": None}
        g["n"] += 1
        g["reached"] += r["reached"]
        if g["error"] is None or r["error"] > g["error"]:  # as max() does
            g["error"] = r["error"]
        if r["index"] >= self.skip:
            g["fk"].append(r["fk_evaluations"])
            g["travel"].append(r["joint_travel"])
            if r["reached"]:
                g["fk_reached"].append(r["fk_evaluations"])
        return g

    def result(self) -> list[dict]:
        def med(xs):
            return float(np.median(xs)) if xs else None

        return [{**dict(zip(self.case_keys, key[:-1])), "solver": key[-1], "n": g["n"], "reached": g["reached"],
                 "from_index": self.skip, "median_samples": med(g["fk"]),
                 "median_samples_reached": med(g["fk_reached"]), "median_travel": med(g["travel"]), "max_error_mm": 1000.0 * g["error"]}
                for key, g in self.groups.items()]


# --------------------------------------------------------------------------- running


def run_carryover(name: str, kind: str, blocks: list[TaskBlock], add: Callable[[dict], None],
                  summary: Callable[[], dict], opts: RunOptions) -> CarryOverResult:
    """Runs the blocks of a carry-over experiment (each row to `add`), then its summary()."""
    execution = Execution(TaskList(blocks, ROWS), opts, name, kind, history=False)
    execution.run(add)
    return execution.finish(CarryOverResult(name, kind, None, summary()))


def reproduction_peers(plan: Plan) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The peers of the reproduction's carry-over steps (full mode, quick mode): every peer
    whose module is installed (the Broyden controller and its memory variant always; least
    squares, CMA-ES and Nelder-Mead with the peers extra, else a warning, once); the quick
    mode runs the two Broyden peers, the strongest."""
    if "carryover_peers" not in plan.memo:
        peers = available_peers()
        if len(peers) < len(ALL_PEERS):
            log.warning("the carry-over experiments run without least squares, CMA-ES and Nelder-Mead: they need "
                        "the peers extra (pip install 'marl_ik_cpp[peers]')")
        plan.memo["carryover_peers"] = peers
    peers = plan.memo["carryover_peers"]
    return peers, ("broyden", "broyden_sequence")


def say_solves(plan: Plan, r: CarryOverResult) -> CarryOverResult:
    """The reproduction's line of a carry-over step."""
    plan.say(f"{r.name}: {r.solves} solves  [{r.wall_time:.1f} s]{resumed_note(r)}")
    return r


# --------------------------------------------------------------------------- the command line


def add_arguments(p, *, robot: bool, peers: bool, n: int | None = None) -> None:
    """The flags of the carry-over commands before their own: --robot, --radius (and --n, --peers)."""
    if robot:
        p.add_argument("--robot", default="baxter", help="a robot spec as for the other experiments "
                                                        "(default: baxter)")
    p.add_argument("--radius", type=float, default=0.008, help="goal radius [m] (default 0.008)")
    if peers:
        p.add_argument("--n", type=positive_int, default=n, help="targets (per arm)")
        p.add_argument("--peers", default=",".join(ALL_PEERS),
                       help=f"comma-separated peers ({', '.join(ALL_PEERS)}; '' for none; least_squares, cmaes "
                            "and nelder_mead need the peers extra)")


def peers_arg(args, cli) -> tuple[str, ...]:
    """The peers of --peers (a usage error if they need the peers extra and it is missing)."""
    peers = tuple(p for p in args.peers.split(",") if p)
    missing = missing_extra(peers)
    if missing:
        cli.error(f"--peers {','.join(missing)} needs the peers extra: pip install 'marl_ik_cpp[peers]' "
                  "(or leave them out)")
    return peers
