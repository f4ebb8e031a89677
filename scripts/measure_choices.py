"""Measures the vague-point choices of the Baxter preset (docs/algorithm.md):

  python scripts/measure_choices.py [--n 100] [--seeds 0 1 2]

Each row is paper_baxter() with one field changed, on the same random
reachable targets (FK of uniform in-limit joint angles) and the same seeds.
"""

from __future__ import annotations

import argparse

import numpy as np

import marl_ik_cpp as mik
from marl_ik_cpp.targets import random_reachable

VARIANTS = {
    "preset (replacing, asymmetric, estimated ranges)": {},
    "trace_mode=accumulating": {"trace_mode": mik.TraceMode.accumulating},
    "offsets=uniform": {"offsets": mik.OffsetMode.uniform},
    "ranges=given (R 0-1 m, theta 0-46 deg)": {"ranges": mik.RangeMode.given},
    "greedy_after=1": {"greedy_after": 1},
    "greedy_after=5": {"greedy_after": 5},
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=int, default=100)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    robot = mik.Robot.baxter_left_arm()
    base = mik.SolverConfig.paper_baxter()
    sets = {seed: random_reachable(robot, args.n, seed=seed) for seed in args.seeds}
    print(f"| variant | reached of {args.n}, per target set (seeds {', '.join(map(str, args.seeds))}) | diverged | median episodes |")
    print("|---|---|---|---|")
    for name, change in VARIANTS.items():
        solver = mik.Solver(robot, base.replace(**change))
        reached, diverged, episodes = [], 0, []
        for seed, targets in sets.items():
            results = solver.solve_many(targets, seed=seed, threads=args.threads)
            reached.append(sum(r.reached for r in results))
            diverged += sum(r.status == mik.Status.diverged for r in results)
            episodes += [r.episodes for r in results]
        print(f"| {name} | {', '.join(map(str, reached))} (mean {np.mean(reached):.1f}) | {diverged} | "
              f"{np.median(episodes):.0f} |", flush=True)


if __name__ == "__main__":
    main()
