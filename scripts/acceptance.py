"""Measures the learner issue's acceptance numbers:

  python scripts/acceptance.py [--n 100] [--seed 0] [--threads 2] [--attempts 1]

Targets are FK of uniform in-limit joint angles (marl_ik_cpp.targets.random_reachable).
Prints reached-within-radius counts, mean error, determinism checks.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import marl_ik_cpp as mik
from marl_ik_cpp.targets import random_reachable


def run(name: str, robot: mik.Robot, config: mik.SolverConfig, n: int, seed: int, threads: int) -> None:
    targets = random_reachable(robot, n, seed=seed)
    solver = mik.Solver(robot, config)
    t0 = time.perf_counter()
    results = solver.solve_many(targets, seed=seed, threads=threads)
    wall = time.perf_counter() - t0
    errors = np.array([r.error for r in results])
    reached = sum(r.reached for r in results)
    statuses = {s.name: sum(r.status == s for r in results) for s in mik.Status.__members__.values()}
    print(f"{name} (attempts={config.attempts}): reached {reached}/{n} within {config.target_radius * 1000:g} mm "
          f"({100.0 * reached / n:.0f}%), mean error of reached "
          f"{errors[errors <= config.target_radius].mean() * 1000:.2f} mm, "
          f"median episodes {np.median([r.episodes for r in results]):.0f}, statuses {statuses}, "
          f"wall {wall:.1f} s on {threads} threads")
    # determinism: same seed twice, and solve_many(threads) against sequential solves
    again = solver.solve(targets[0], seed=seed)
    assert np.array_equal(again.q, results[0].q), "same seed gave a different q"
    for i in range(min(5, n)):
        one = solver.solve(targets[i], seed=seed + i)
        assert np.array_equal(one.q, results[i].q) and one.actions == results[i].actions, \
            f"solve_many differs from sequential solve at target {i}"
    print(f"{name}: determinism ok (same seed twice; solve_many(threads={threads}) == sequential on 5 targets)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--attempts", type=int, default=1, help="SolverConfig.attempts (1 = the paper)")
    args = parser.parse_args()
    run("planar", mik.Robot.planar(n_joints=6, length=1.0),
        mik.SolverConfig.paper_planar().replace(attempts=args.attempts), args.n, args.seed, args.threads)
    run("baxter", mik.Robot.baxter_left_arm(),
        mik.SolverConfig.paper_baxter().replace(attempts=args.attempts), args.n, args.seed, args.threads)


if __name__ == "__main__":
    main()
