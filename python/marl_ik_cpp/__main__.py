"""Command line: ``python -m marl_ik_cpp demo``."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from . import Robot, Solver, SolverConfig, __version__


def _demo(args: argparse.Namespace) -> int:
    cases = [
        ("planar", Robot.planar(n_joints=6, length=1.0), SolverConfig.paper_planar(),
         Robot.planar(n_joints=6, length=1.0).fk([0.4, -0.3, 0.5, 0.2, -0.6, 0.3])),
        ("baxter", Robot.baxter_left_arm(), SolverConfig.paper_baxter(),
         Robot.baxter_left_arm().fk([0.3, -0.4, 0.2, 1.0, 0.1, 0.5, 0.0])),
    ]
    for name, robot, config, target in cases:
        res = Solver(robot, config).solve(target, seed=args.seed)
        print(f"{name}: target {np.round(target, 4)} m")
        print(f"  status {res.status.name}, error {res.error * 1000:.2f} mm, "
              f"{res.episodes} episodes, {res.actions} actions")
        print(f"  q = {np.round(res.q, 4)} rad")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m marl_ik_cpp", description=__doc__)
    parser.add_argument("--version", action="version", version=__version__)
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="solve one planar and one Baxter target and print the results")
    demo.add_argument("--seed", type=int, default=1)
    demo.set_defaults(run=_demo)
    args = parser.parse_args(argv)
    return args.run(args)


if __name__ == "__main__":
    sys.exit(main())
