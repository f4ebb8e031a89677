#!/usr/bin/env python3
"""The model-based anchor on pose targets: KDL's LMA and NR_JL (bench/kdl_ik.cpp, ``--poses``)
and, when PyPI ``pytracik`` is installed, TRAC-IK, on the same 4 x 4 frames.

For bench/pose.py (issue 19, item 5)::

    from pose_anchor import kdl_pose_rows, trac_ik_pose_rows
    rows = kdl_pose_rows(build_dir, "baxter7", frames)          # frames: shape (N, 4, 4)
    rows = kdl_pose_rows(build_dir, "panda", frames, solver="kdl_nr_jl", restarts=20)

Robots: ``"baxter7"`` (``Robot.baxter_left_arm().with_locked([])``), ``"panda"`` and ``"ur5"``
(example-robot-data, ``marl_ik_cpp.arms.example_robot``), or a URDF path with ``base_link`` and
``tip_link``. Each row: ``reached`` (error <= radius, angle_error <= tolerance and every joint
within its limits), ``error`` [m], ``angle_error`` [rad], ``seconds`` (wall time of the solve,
all starts), ``iterations`` (LMA) or ``fk`` (NR_JL: FK calls), ``within_limits``, ``starts``.
Errors are measured with marl_ik's own FK, so every solver is judged by the same model.

Run alone, it prints a small table: ``python bench/pose_anchor.py --build build/bench --n 20``.
"""

from __future__ import annotations

import argparse
import csv
import io
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

SOLVERS = ("kdl_lma", "kdl_nr_jl")
#: The defaults of the pose experiments: 1 mm and 0.5 degree.
RADIUS = 1e-3
TOLERANCE = math.radians(0.5)


def _robot(robot: str, base_link: str | None = None, tip_link: str | None = None):
    """(marl_ik_cpp.Robot, the program's --robot arguments) of a name or URDF path."""
    import marl_ik_cpp as mik
    from marl_ik_cpp import arms

    if robot == "baxter7":
        return mik.Robot.baxter_left_arm().with_locked([]), ["--robot", "baxter7"]
    if robot in arms.EXAMPLE_ROBOTS:
        spec = arms.EXAMPLE_ROBOTS[robot]
        path = arms.example_robot_urdf(robot)
        return (mik.Robot.from_urdf(path, base_link=spec.base_link, tip_link=spec.tip_link),
                ["--robot", str(path), "--base-link", spec.base_link, "--tip-link", spec.tip_link])
    if base_link is None or tip_link is None:
        raise ValueError(f"robot {robot!r} is not 'baxter7', 'panda' or 'ur5': a URDF path needs base_link and "
                         f"tip_link")
    return (mik.Robot.from_urdf(robot, base_link=base_link, tip_link=tip_link),
            ["--robot", str(robot), "--base-link", base_link, "--tip-link", tip_link])


def program(build_dir) -> Path:
    """The marl_ik_kdl_ik program of a build with the bench programs (-DMARL_IK_BUILD_BENCH=ON)."""
    exe = Path(build_dir) / "bench" / "marl_ik_kdl_ik"
    if not exe.is_file():
        raise FileNotFoundError(f"{exe} does not exist: build with -DMARL_IK_BUILD_BENCH=ON")
    return exe


def kdl_pose_rows(build_dir, robot: str, frames, *, solver: str = "kdl_lma", base_link: str | None = None,
                  tip_link: str | None = None, radius: float = RADIUS, tolerance: float = TOLERANCE,
                  restarts: int = 0, seed: int = 0, rotation_weight: float = 1.0) -> list[dict]:
    """KDL on pose targets `frames`, shape (N, 4, 4): one row per frame (see the module docstring).

    solver: ``"kdl_lma"`` (ChainIkSolverPos_LMA, weights [1, 1, 1, w, w, w] with w =
    rotation_weight, revolute joints it leaves outside the limits turned back by whole turns) or
    ``"kdl_nr_jl"`` (ChainIkSolverPos_NR_JL on the full frame). The first start is the rest pose;
    a start that does not reach is followed by up to `restarts` random in-limit starts."""
    if solver not in SOLVERS:
        raise ValueError(f"solver must be one of {SOLVERS}, got {solver!r}")
    return _run_kdl(build_dir, robot, frames, base_link, tip_link, radius, tolerance, restarts, seed,
                    rotation_weight)[solver]


def _run_kdl(build_dir, robot, frames, base_link, tip_link, radius, tolerance, restarts, seed,
             rotation_weight) -> dict[str, list[dict]]:
    """Both KDL solvers in one run of the program: {solver: rows}."""
    from marl_ik_cpp.targets import rows_from_poses

    _, robot_args = _robot(robot, base_link, tip_link)
    rows = rows_from_poses(np.asarray(frames, dtype=float))
    with tempfile.TemporaryDirectory() as tmp:
        targets = Path(tmp) / "poses.csv"
        with open(targets, "w") as f:
            f.write("x,y,z,qw,qx,qy,qz\n")
            for row in rows:
                f.write(",".join(repr(float(v)) for v in row) + "\n")
        args = [str(program(build_dir)), "--poses", *robot_args, "--targets", str(targets), "--radius", repr(radius),
                "--tolerance", repr(tolerance), "--restarts", str(restarts), "--seed", str(seed),
                "--rotation-weight", repr(rotation_weight)]
        p = subprocess.run(args, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(args)} failed ({p.returncode}): {p.stderr.strip()}")
    out: dict[str, list[dict]] = {s: [] for s in SOLVERS}
    for rec in csv.DictReader(io.StringIO(p.stdout)):
        error, angle, within = float(rec["error"]), float(rec["angle_error"]), rec["within_limits"] == "true"
        work = int(rec["iterations_or_fk"])
        out[rec["solver"]].append(dict(
            reached=within and error <= radius and angle <= tolerance, error=error, angle_error=angle,
            seconds=float(rec["seconds"]), within_limits=within, starts=int(rec["starts"]),
            iterations=work if rec["solver"] == "kdl_lma" else None,
            fk=work if rec["solver"] == "kdl_nr_jl" else None))
    return out


def trac_ik_available() -> bool:
    try:
        import trac_ik  # noqa: F401  (PyPI pytracik)
    except ImportError:
        return False
    return True


def trac_ik_pose_rows(robot: str, frames, *, base_link: str | None = None, tip_link: str | None = None,
                      radius: float = RADIUS, tolerance: float = TOLERANCE, timeout: float = 0.005,
                      epsilon: float = 1e-5) -> list[dict]:
    """TRAC-IK (PyPI pytracik, solver type Speed, `timeout` [s] per target) on pose targets, seeded at
    the rest pose; rows as kdl_pose_rows (no iterations). pytracik keeps the joint limits in float32,
    so its answers are clipped to the robot's limits (a change of ~1e-7 rad) before they are
    measured. ImportError when pytracik is not installed."""
    import marl_ik_cpp as mik
    from trac_ik import TracIK

    arm, robot_args = _robot(robot, base_link, tip_link)
    tmp = None
    if robot == "baxter7":
        tmp = tempfile.TemporaryDirectory()
        urdf = Path(tmp.name) / "baxter.urdf"
        urdf.write_text(mik.Robot.baxter_left_arm_urdf())
    else:
        urdf = Path(robot_args[1])
    try:
        ik = TracIK(arm.base_link, arm.tip_link, str(urdf), timeout=timeout, epsilon=epsilon, solver_type="Speed")
    finally:
        if tmp is not None:
            tmp.cleanup()
    rest = np.asarray(arm.rest, dtype=float)
    probe = np.asarray(arm.lower) * 0.3 + np.asarray(arm.upper) * 0.7
    for q in (rest, probe):
        pos, _ = ik.fk(q)
        if not np.allclose(pos, arm.fk(q), atol=1e-9):
            raise RuntimeError("TRAC-IK's chain differs from marl_ik's")
    lower, upper = (np.asarray(v, dtype=float) for v in ik.joint_limits)
    if not (np.allclose(lower, arm.lower, atol=1e-6) and np.allclose(upper, arm.upper, atol=1e-6)):
        # seen with example-robot-data's Panda: pytracik reads its limits as 0
        raise RuntimeError(f"TRAC-IK's joint limits differ from marl_ik's for {robot!r}: lower {lower.tolist()}, "
                           f"upper {upper.tolist()} against {arm.lower.tolist()}, {arm.upper.tolist()}")
    rows = []
    for frame in np.asarray(frames, dtype=float):
        start = time.perf_counter()
        q = ik.ik(frame[:3, 3], frame[:3, :3], rest)
        seconds = time.perf_counter() - start
        q = rest if q is None else np.asarray(q, dtype=float)  # failure: the arm stays at rest
        # pytracik holds the limits in float32: an answer at a limit may lie ~1e-7 rad beyond ours
        q = np.clip(q, arm.lower, arm.upper)
        got = arm.fk_pose(q)
        error = float(np.linalg.norm(got[:3, 3] - frame[:3, 3]))
        angle = float(np.linalg.norm(mik.rotation_error(got[:3, :3], frame[:3, :3])))
        within = bool(np.all(q >= arm.lower) and np.all(q <= arm.upper))
        rows.append(dict(reached=within and error <= radius and angle <= tolerance, error=error, angle_error=angle,
                         seconds=seconds, within_limits=within, starts=1, iterations=None, fk=None))
    return rows


def main(argv=None) -> int:
    from marl_ik_cpp.targets import random_reachable_poses

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", required=True, help="a CMake build with -DMARL_IK_BUILD_BENCH=ON")
    ap.add_argument("--robots", default="baxter7,panda,ur5")
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--seed", type=int, default=11, help="seed of the frames (random_reachable_poses)")
    ap.add_argument("--restarts", type=int, default=0)
    args = ap.parse_args(argv)
    print("| arm | solver | reached | median error [mm] | median angle [deg] | median ms |")
    print("|---|---|---|---|---|---|")
    for name in args.robots.split(","):
        arm, _ = _robot(name)
        frames = random_reachable_poses(arm, args.n, seed=args.seed)
        results = _run_kdl(args.build, name, frames, None, None, RADIUS, TOLERANCE, args.restarts, 0, 1.0)
        if trac_ik_available():
            try:
                results["trac_ik"] = trac_ik_pose_rows(name, frames)
            except RuntimeError as e:
                print(f"trac_ik left out for {name}: {e}", file=sys.stderr)
        for solver, rows in results.items():
            share = sum(r["reached"] for r in rows) / len(rows)
            print(f"| {name} | {solver} | {100 * share:.1f} % | {1e3 * np.median([r['error'] for r in rows]):.3g} | "
                  f"{math.degrees(np.median([r['angle_error'] for r in rows])):.3g} | "
                  f"{1e3 * np.median([r['seconds'] for r in rows]):.3g} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
