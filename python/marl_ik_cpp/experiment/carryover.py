"""Learning carried over (issue 12): trajectories, many targets, many joints.

Each experiment runs :meth:`marl_ik_cpp.Solver.solve_sequence` (one arm, targets in
order, what was learnt kept) beside per-target solves and the model-free peers of
:mod:`marl_ik_cpp.peers` (CMA-ES, Nelder-Mead; the ``peers`` extra), on the same
targets with the same FK, and writes ``<name>.csv`` and ``<name>.json`` (one row per
(case, solver, target)). A row holds the robot spec, the config, the target, its seed
and the result: ``reached``, ``error`` [m], ``fk_evaluations`` and ``joint_travel``.

- :func:`trajectory`: targets along a line, a circle and a figure eight, 5 mm and
  2 cm apart; samples and joint travel per target, the tip error along the path.
- :func:`many_targets`: random reachable targets in sequence: samples per target
  against its index (a learning curve); CMA-ES and Nelder-Mead solve each target
  alone (they have no memory), their medians are flat lines.
- :func:`many_joints`: planar arms of 6 to 96 joints (1 m): per-target (paper's mode
  and the precise pipeline) and carried-over modes against CMA-ES and Nelder-Mead.

A sequence is one unit of work (target i depends on targets 0..i-1), so these
experiments run their sequences one after the other; the files are written at the
end, atomically, in the locked output directory. Seeds: target i of a sequence uses
``seed + i``; per-target solves and peers use the same seed per target.
"""

from __future__ import annotations

import csv
import io
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Mapping, Sequence

import numpy as np

from .. import SolverConfig
from ..backends import config_dict, robot_from_spec, robot_spec
from ..targets import random_reachable
from .output import OutputDir, replace_atomically

__all__ = ["CarryOverResult", "MAX_PATH_TARGETS", "SHAPES", "path_targets", "trajectory", "many_targets", "many_joints"]

#: The most targets of one path of :func:`trajectory` (a spacing of 4.95 um at the least):
#: each is a solve with its rows, kept in memory until the experiment's files are written.
MAX_PATH_TARGETS = 100_000
#: The path shapes of :func:`trajectory`.
SHAPES = ("line", "circle", "figure8")
#: The length of every path [m] (100 targets 5 mm apart; 25 targets 2 cm apart).
PATH_LENGTH = 0.495
#: The pose whose tip is the centre of the paths, per robot kind.
_CENTRE_POSE = {"baxter_left_arm": [0.0, -0.3, 0.0, 1.2, 0.0, 0.8, 0.0]}

_PEER_BUDGET = 20000  # FK evaluations a peer may spend on one target


@dataclass
class CarryOverResult:
    """Rows (one per (case, solver, target)), a summary per case and solver, the files."""

    name: str
    kind: str
    rows: list[dict]
    summary: dict
    paths: dict[str, str] = field(default_factory=dict)
    wall_time: float = 0.0


# --------------------------------------------------------------------------- paths


def _resample(curve: np.ndarray, spacing: float, n: int) -> np.ndarray:
    """n points along a dense polyline, `spacing` [m] apart by arc length."""
    seg = np.linalg.norm(np.diff(curve, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    want = spacing * np.arange(n)
    if want[-1] > s[-1] * (1 + 1e-6):
        raise ValueError(f"a path of {n} targets {spacing} m apart is longer than the curve ({s[-1]:.3f} m)")
    return np.stack([np.interp(want, s, curve[:, k]) for k in range(3)], axis=1)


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


def _centre(spec: Mapping, robot) -> np.ndarray:
    q = _CENTRE_POSE.get(spec.get("kind"))
    if q is not None:
        return robot.fk(q)
    if robot.is_planar:  # 60 % of the reach, off the x axis
        return 0.6 * robot.reach * np.array([np.cos(0.5), np.sin(0.5), 0.0])
    # another arm: the tip halfway between rest and a random pose
    return 0.5 * (robot.fk(robot.rest) + random_reachable(robot, 1, seed=0)[0])


# --------------------------------------------------------------------------- solving


def _config(spec: Mapping, robot, radius: float, config) -> SolverConfig:
    if config is None:
        cfg = SolverConfig.for_robot(robot)
    elif isinstance(config, Mapping):
        cfg = SolverConfig.from_dict(dict(config))
    else:
        cfg = config.replace()
    cfg.target_radius = float(radius)
    cfg.validate()
    return cfg


def _row(labels: Mapping, spec: Mapping, cfg: Mapping, target, seed: int, r) -> dict:
    return {**labels, "seed": int(seed), "target": [float(v) for v in target], "reached": bool(r.reached),
            "error": float(r.error), "fk_evaluations": int(r.fk_evaluations),
            "joint_travel": float(r.joint_travel), "robot": dict(spec), "config": dict(cfg)}


def _sequence_rows(labels, spec, robot, cfg, targets, seed) -> list[dict]:
    from .. import Solver

    results = Solver(robot, cfg).solve_sequence(np.asarray(targets), seed=seed)
    c = config_dict(cfg)
    return [_row({**labels, "solver": "marl_ik_sequence", "index": i}, spec, c, t, seed + i, r)
            for i, (t, r) in enumerate(zip(targets, results))]


def _per_target_rows(labels, spec, robot, cfg, targets, seed, solver_name) -> list[dict]:
    from .. import Solver

    results = Solver(robot, cfg).solve_many(np.asarray(targets), seed=seed, threads=1)
    c = config_dict(cfg)
    return [_row({**labels, "solver": solver_name, "index": i}, spec, c, t, seed + i, r)
            for i, (t, r) in enumerate(zip(targets, results))]


def _peer_rows(labels, spec, robot, cfg, targets, seed, peers) -> list[dict]:
    from ..peers import PEERS

    rows = []
    c = config_dict(cfg)
    for name in peers:
        if name not in PEERS:
            raise ValueError(f"peers: unknown peer {name!r}; known: {', '.join(PEERS)}")
        for i, t in enumerate(targets):
            r = PEERS[name](robot, t, cfg.target_radius, seed=seed + i, max_evaluations=_PEER_BUDGET)
            rows.append(_row({**labels, "solver": name, "index": i}, spec, c, t, seed + i, r))
    return rows


# --------------------------------------------------------------------------- statistics and files


def _summaries(rows: Sequence[Mapping], case_keys: Sequence[str], skip: int = 0) -> list[dict]:
    """Per (case, solver): targets reached, and over the rows with index >= skip the median
    samples and joint travel (all rows, and the reached ones), the largest error."""
    groups: dict[tuple, list] = {}
    for r in rows:
        groups.setdefault(tuple(r[k] for k in case_keys) + (r["solver"],), []).append(r)
    out = []
    for key, rs in groups.items():
        tail = [r for r in rs if r["index"] >= skip]
        ok = [r for r in tail if r["reached"]]
        med = lambda xs: float(np.median(xs)) if xs else None  # noqa: E731
        out.append({**dict(zip(case_keys, key[:-1])), "solver": key[-1], "n": len(rs),
                    "reached": sum(r["reached"] for r in rs), "from_index": skip,
                    "median_samples": med([r["fk_evaluations"] for r in tail]),
                    "median_samples_reached": med([r["fk_evaluations"] for r in ok]),
                    "median_travel": med([r["joint_travel"] for r in tail]),
                    "max_error_mm": 1000.0 * max(r["error"] for r in rs)})
    return out


_CSV_LAST = ("solver", "index", "seed", "target", "reached", "error", "fk_evaluations", "joint_travel", "robot",
             "config")


def _csv_text(rows: Sequence[Mapping]) -> str:
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    cols = [k for k in keys if k not in _CSV_LAST] + [k for k in _CSV_LAST if k in keys]
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(cols)
    for r in rows:
        w.writerow([v if isinstance(v, str) else json.dumps(v, separators=(",", ":"), sort_keys=True)
                    for v in (r.get(c, "") for c in cols)])
    return buf.getvalue()


def _check_out(out_dir, name: str) -> None:
    """Refuses (ForeignFile) a file at one of the names _finish writes that marl_ik_cpp did
    not write, before the experiment runs."""
    if out_dir is not None:
        with OutputDir(out_dir) as out:
            out.check([f"{name}.csv", f"{name}.json", "timings.json"])


def _finish(name: str, kind: str, rows: list[dict], summary: dict, out_dir, t0: float) -> CarryOverResult:
    res = CarryOverResult(name, kind, rows, summary, wall_time=time.perf_counter() - t0)
    if out_dir is not None:
        with OutputDir(out_dir) as out:
            files = [f"{name}.csv", f"{name}.json"]
            out.claim(files)
            from .. import __version__

            doc = {"experiment": name, "kind": kind, "marl_ik_cpp": __version__, "summary": summary, "rows": rows}
            replace_atomically(out.path / files[0], lambda f: f.write(_csv_text(rows)))
            replace_atomically(out.path / files[1], lambda f: json.dump(doc, f, separators=(",", ":")))
            out.record_time(name, res.wall_time, solves=len(rows))
            res.paths = {"csv": str(out.path / files[0]), "json": str(out.path / files[1])}
    return res


# --------------------------------------------------------------------------- experiments


def _path_targets_count(spacing) -> int:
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


def trajectory(
    robot: str | dict = "baxter",
    *,
    shapes: Sequence[str] = SHAPES,
    spacings: Sequence[float] = (0.005, 0.02),
    radius: float = 0.008,
    config=None,
    seed: int = 0,
    out_dir=None,
    name: str = "trajectory",
    say: Callable[[str], None] | None = None,
) -> CarryOverResult:
    """Each shape at each spacing: one :meth:`~marl_ik_cpp.Solver.solve_sequence` along
    ``path_targets(shape, centre, spacing, n)`` with n = PATH_LENGTH / spacing + 1
    (100 targets 5 mm apart, 25 targets 2 cm apart), a fresh solver each, goal radius
    `radius` [m]. The summary gives the medians from the 11th target on. Every spacing must
    be finite, > 0 and give at most MAX_PATH_TARGETS targets (ValueError naming `spacings`,
    before anything runs)."""
    t0 = time.perf_counter()
    counts = [_path_targets_count(spacing) for spacing in spacings]  # every spacing checked before any solve
    _check_out(out_dir, name)
    spec = robot_spec(robot)
    arm = robot_from_spec(spec)
    cfg = _config(spec, arm, radius, config)
    centre = _centre(spec, arm)
    rows: list[dict] = []
    for shape in shapes:
        for spacing, n in zip(spacings, counts):
            targets = path_targets(shape, centre, spacing, n, planar=arm.is_planar)
            rows += _sequence_rows({"experiment": name, "shape": shape, "spacing": float(spacing)}, spec, arm, cfg,
                                   targets, seed)
            if say:
                tail = [r["fk_evaluations"] for r in rows[-n:]][10:]
                say(f"{name} {shape} {1000 * spacing:g} mm: reached {sum(r['reached'] for r in rows[-n:])}/{n}, "
                    f"median samples after 10: {np.median(tail) if tail else '-'}")
    summary = {"robot": spec, "config": config_dict(cfg), "seed": seed, "centre": [float(v) for v in centre],
               "cases": _summaries(rows, ("shape", "spacing"), skip=10)}
    return _finish(name, "trajectory", rows, summary, out_dir, t0)


def many_targets(
    robot: str | dict = "baxter",
    *,
    n: int = 300,
    radius: float = 0.008,
    peers: Sequence[str] = ("cmaes", "nelder_mead"),
    config=None,
    seed: int = 0,
    target_seed: int | None = None,
    out_dir=None,
    name: str = "many_targets",
    say: Callable[[str], None] | None = None,
) -> CarryOverResult:
    """`n` random reachable targets (``random_reachable(robot, n, seed=target_seed)``,
    target_seed defaulting to seed) solved in sequence by ours, and one by one by each
    peer. The summary gives the medians over all targets and over the last third."""
    t0 = time.perf_counter()
    _check_out(out_dir, name)
    spec = robot_spec(robot)
    arm = robot_from_spec(spec)
    cfg = _config(spec, arm, radius, config)
    targets = random_reachable(arm, n, seed=seed if target_seed is None else target_seed)
    labels = {"experiment": name}
    rows = _sequence_rows(labels, spec, arm, cfg, targets, seed)
    rows += _peer_rows(labels, spec, arm, cfg, targets, seed, peers)
    summary = {"robot": spec, "config": config_dict(cfg), "seed": seed, "n": n,
               "all": _summaries(rows, ()), "last_third": _summaries(rows, (), skip=n - n // 3)}
    if say:
        for s in summary["last_third"]:
            say(f"{name} {s['solver']}: reached {s['reached']}/{s['n']}, median samples over the last "
                f"{n // 3}: {s['median_samples']}")
    return _finish(name, "many_targets", rows, summary, out_dir, t0)


def many_joints(
    joints: Sequence[int] = (6, 12, 24, 48, 96),
    *,
    n: int = 40,
    radius: float = 0.008,
    peers: Sequence[str] = ("cmaes", "nelder_mead"),
    seed: int = 0,
    out_dir=None,
    name: str = "many_joints",
    say: Callable[[str], None] | None = None,
) -> CarryOverResult:
    """Planar arms of each joint count, total length 1 m, `n` random reachable targets
    each: ours per target in the paper's mode (``marl_ik``, SolverConfig.for_robot) and
    in the precise pipeline (``marl_ik_precise``), ours in sequence, and the peers."""
    t0 = time.perf_counter()
    _check_out(out_dir, name)
    rows: list[dict] = []
    for k in joints:
        spec = robot_spec(f"planar:{int(k)}:1.0")
        arm = robot_from_spec(spec)
        cfg = _config(spec, arm, radius, None)
        targets = random_reachable(arm, n, seed=seed)
        labels = {"experiment": name, "joints": int(k)}
        rows += _per_target_rows(labels, spec, arm, cfg, targets, seed, "marl_ik")
        precise = cfg.replace(refine_below=radius * 1.0001)
        rows += _per_target_rows(labels, spec, arm, precise, targets, seed, "marl_ik_precise")
        rows += _sequence_rows(labels, spec, arm, cfg, targets, seed)
        rows += _peer_rows(labels, spec, arm, cfg, targets, seed, peers)
        if say:
            say(f"{name} {k} joints: done [{time.perf_counter() - t0:.1f} s]")
    summary = {"seed": seed, "n": n, "joints": [int(k) for k in joints], "cases": _summaries(rows, ("joints",))}
    return _finish(name, "many_joints", rows, summary, out_dir, t0)
