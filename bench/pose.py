#!/usr/bin/env python3
"""Pose targets: ours against the model-free peers on position and orientation (issue 19).

On the same random reachable frames (``marl_ik_cpp.targets.random_reachable_poses(arm, n,
seed)``: the tip frames of uniform in-limit joint values) of the Baxter left arm with all
seven joints, the example-robot-data Panda and UR5 (``marl_ik_cpp.arms.example_robot``;
left out without the ``robots`` extra), at 1 mm and 0.5 degree, and of the 3 x 40 mm
continuum arm with direction targets (the frame's position and tool axis) at 1 mm and
1 degree; from the rest pose, one target at a time, each solver stopping at its first
observation within both tolerances, at most 3000 samples a target (CMA-ES 20000):

- ``ours``: ``SolverConfig.for_robot(arm)`` with ``target_radius`` (and, for the
  continuum arm, ``orientation_tolerance``) set; seed = target index.
- ``broyden``, ``least_squares``, ``cmaes``: ``marl_ik_cpp.peers`` on the same residual
  (the solver's ``orientation_scale`` passed to them).
- ``kdl (model)``: KDL's solvers on the model's full frame, the model-based anchor
  (bench/pose_anchor.py, when the bench program is built; ``--build``).

CMA-ES runs on the first ``--cmaes-n`` targets (it is slow in Python); the check against
it compares ours on the same targets. Per cell: share reached, median samples over the
reached targets (set-up evaluations charged), 90th percentile over all, median travel,
median angle error. Checks the levels of issue 19 and writes the "Pose targets" section of
docs/pose.md between its markers.

    python bench/pose.py [--n 200] [--seed 7] [--cmaes-n 50] [--scales]

``--scales`` instead measures ours for several ``orientation_scale`` values (docs/pose.md).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import marl_ik_cpp as mik
from marl_ik_cpp.display import fmt
from marl_ik_cpp.peers import broyden_solve, cmaes_solve, least_squares_solve

sys.path.insert(0, str(Path(__file__).resolve().parent))
from precision import cell  # noqa: E402  (the same cells as the precision table)

ROOT = Path(__file__).resolve().parent.parent
BEGIN, END = "<!-- pose:begin -->", "<!-- pose:end -->"
BUDGET = 3000
RADIUS = 1e-3


def arms() -> dict:
    """name -> (robot, kind of target, orientation tolerance [rad])."""
    out = {"baxter7": (mik.Robot.baxter_left_arm().with_locked([]), "pose", np.radians(0.5))}
    try:
        from marl_ik_cpp.arms import example_robot
        out.update({name: (example_robot(name), "pose", np.radians(0.5)) for name in ("panda", "ur5")})
    except ImportError as e:
        print(f"left out Panda and UR5: {e}", file=sys.stderr)
    out["continuum_3x40"] = (mik.Robot.continuum_preset("3x40"), "direction", np.radians(1.0))
    return out


def problems(robot, kind: str, frames: np.ndarray) -> list[tuple[np.ndarray, dict]]:
    """(target, keywords) per frame: the frame itself, or its position with direction=."""
    if kind == "pose":
        return [(f, {}) for f in frames]
    return [(f[:3, 3], {"direction": f[:3, :3] @ robot.tool_axis}) for f in frames]


def config_for(robot, tolerance: float, scale: float | None = None) -> mik.SolverConfig:
    cfg = mik.SolverConfig.for_robot(robot).replace(target_radius=RADIUS, orientation_tolerance=tolerance)
    if scale is not None:
        cfg.orientation_scale = scale
    return cfg


def run_ours(robot, probs, cfg) -> list[dict]:
    solver = mik.Solver(robot, cfg)
    setup = (solver.setup_evaluations + robot.setup_evaluations) / len(probs)  # charged to every target
    rows = []
    for i, (t, kw) in enumerate(probs):
        t0 = time.perf_counter()
        r = solver.solve(t, seed=i, **kw)
        rows.append(dict(reached=bool(r.reached), fk=int(r.fk_evaluations) + setup, seconds=time.perf_counter() - t0,
                         travel=float(r.joint_travel), angle=float(r.angle_error)))
    return rows


def run_peer(fn, robot, probs, cfg, budget=BUDGET) -> list[dict]:
    rows = []
    for i, (t, kw) in enumerate(probs):
        r = fn(robot, t, RADIUS, seed=i, max_evaluations=budget, orientation_tolerance=cfg.orientation_tolerance,
               orientation_scale=cfg.orientation_scale, **kw)
        rows.append(dict(reached=r.reached, fk=r.fk_evaluations, seconds=r.seconds, travel=r.joint_travel,
                         angle=r.angle_error))
    return rows


def anchor_rows(build: Path, name: str, robot, kind: str, frames: np.ndarray) -> list[dict] | None:
    """KDL on the model's full frame, if bench/pose_anchor.py and its program are there."""
    if kind != "pose":
        return None
    try:
        from pose_anchor import kdl_pose_rows
    except ImportError:
        return None
    rows = kdl_pose_rows(build, name, frames)
    if rows is None:
        return None
    for r in rows:
        r.update(fk=None, travel=None, angle=r["angle_error"])
        r["reached"] = r["error"] <= RADIUS and r["angle_error"] <= np.radians(0.5)
    return rows


def with_angle(c: dict, rows: list[dict]) -> dict:
    ok = [r["angle"] for r in rows if r["reached"]]
    c["angle_deg"] = float(np.degrees(np.median(ok))) if ok else None
    return c


def acceptance(results: dict, cmaes_n: int) -> list[tuple[str, bool]]:
    checks = []
    for name, res in results.items():
        o, b = res["ours"], res.get("broyden")
        if name == "continuum_3x40":
            checks.append((f"{name}, directions at 1 mm / 1 degree: reached {100 * o['share']:.1f} % >= 97 %",
                           o["share"] >= 0.97))
            continue
        checks.append((f"{name}: reached {100 * o['share']:.1f} % >= 99 %", o["share"] >= 0.99))
        if b is not None:
            checks.append((f"{name}: median samples {o['fk']:.1f} <= broyden's {b['fk']:.1f}", o["fk"] <= b["fk"]))
            checks.append((f"{name}: median travel {o['travel']:.2f} <= broyden's {b['travel']:.2f}",
                           o["travel"] <= b["travel"]))
        c, oc = res.get("cmaes"), res.get("ours, CMA-ES's targets")
        if c is not None and c["fk"] is not None:
            checks.append((f"{name}: median samples on the first {cmaes_n} targets {oc['fk']:.1f} < half of "
                           f"CMA-ES's {c['fk']:.1f}", oc["fk"] < 0.5 * c["fk"]))
    return checks


def measure(args) -> tuple[dict, float]:
    results: dict = {}
    t_start = time.perf_counter()
    for name, (robot, kind, tol) in arms().items():
        frames = mik.targets.random_reachable_poses(robot, args.n, seed=args.seed)
        probs = problems(robot, kind, frames)
        cfg = config_for(robot, tol)
        ours = run_ours(robot, probs, cfg)
        res = {"ours": with_angle(cell(ours), ours)}
        for peer, fn in (("broyden", broyden_solve), ("least_squares", least_squares_solve)):
            rows = run_peer(fn, robot, probs, cfg)
            res[peer] = with_angle(cell(rows, ours), rows)
        if args.cmaes_n > 0:
            k = min(args.cmaes_n, args.n)
            rows = run_peer(cmaes_solve, robot, probs[:k], cfg, budget=20000)
            res["cmaes"] = with_angle(cell(rows, ours[:k]), rows)
            res["ours, CMA-ES's targets"] = with_angle(cell(ours[:k]), ours[:k])
        anchor = anchor_rows(args.build, name, robot, kind, frames)
        if anchor is not None:
            res["kdl (model)"] = with_angle(cell(anchor), anchor)
        results[name] = res
        print(name, {k: (round(v["share"], 3), v["fk"], v["p90"]) for k, v in res.items()}, flush=True)
    return results, time.perf_counter() - t_start


def section(args, results: dict, total: float, checks) -> str:
    lines = [BEGIN, "## Pose targets: 1 mm and 0.5 degree", "",
             f"`python bench/pose.py --n {args.n} --seed {args.seed} --cmaes-n {args.cmaes_n}` ({total:.0f} s). "
             f"{args.n} random reachable frames per arm (`random_reachable_poses`), the same for every solver, from "
             "the rest pose, each solver stopping at its first observation within 1 mm and 0.5 degree (the "
             "continuum arm: direction targets, 1 mm and 1 degree), at most 3000 samples a target (CMA-ES 20000, "
             f"on the first {args.cmaes_n} targets). Samples are FK evaluations, set-up charged; median over the "
             "reached targets, 90th percentile over all; travel is the sum of |dq|_1 over every motion.", "",
             "| arm | solver | reached | median samples | 90th pct samples | median travel | median angle [deg] | "
             "targets both reached: samples, travel (ours / peer) |",
             "|---|---|---|---|---|---|---|---|"]
    for name, res in results.items():
        for solver, c in res.items():
            b = c.get("both")
            both = "-" if not b else (f"{b['n']}: {fmt(b['ours_fk'], '.0f')} / {fmt(b['fk'], '.0f')}, "
                                      f"{fmt(b['ours_travel'], '.1f')} / {fmt(b['travel'], '.1f')}")
            lines.append(f"| {name} | {solver} | {100 * c['share']:.1f} % | {fmt(c['fk'], '.0f')} | "
                         f"{fmt(c['p90'], '.0f')} | {fmt(c['travel'], '.2f')} | {fmt(c['angle_deg'], '.2f')} | {both} |")
    lines += ["", "Acceptance (issue 19):", ""]
    lines += [f"- {'holds' if ok else 'FAILS'}: {text}" for text, ok in checks]
    return "\n".join(lines + ["", END])


def scales(args) -> None:
    """Median samples of ours for several orientation scales (docs/pose.md's scale table)."""
    for name, (robot, kind, tol) in arms().items():
        probs = problems(robot, kind, mik.targets.random_reachable_poses(robot, args.n, seed=args.seed))
        for scale in (0.01, 0.03, 0.1, 0.3, 1.0):
            rows = run_ours(robot, probs, config_for(robot, tol, scale))
            c = cell(rows)
            print(f"| {name} | {scale:g} | {100 * c['share']:.1f} % | {fmt(c['fk'], '.1f')} | {fmt(c['p90'], '.0f')} |",
                  flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=200, help="targets per arm")
    ap.add_argument("--seed", type=int, default=7, help="target seed")
    ap.add_argument("--cmaes-n", type=int, default=50, help="targets CMA-ES solves (0: none)")
    ap.add_argument("--build", type=Path, default=ROOT / "build" / "bench", help="CMake build dir with bench/")
    ap.add_argument("--scales", action="store_true", help="measure orientation_scale instead")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "pose.md")
    args = ap.parse_args()
    if args.scales:
        scales(args)
        return
    results, total = measure(args)
    checks = acceptance(results, args.cmaes_n)
    text = args.out.read_text() if args.out.is_file() else ""
    new = section(args, results, total, checks)
    if BEGIN in text and END in text:
        text = text[: text.index(BEGIN)] + new + text[text.index(END) + len(END):]
    else:
        text = text.rstrip("\n") + "\n\n" + new + "\n"
    args.out.write_text(text)
    for text_, ok in checks:
        print(("holds: " if ok else "FAILS: ") + text_)
    sys.exit(0 if all(ok for _, ok in checks) else 1)


if __name__ == "__main__":
    main()
