#!/usr/bin/env python3
"""Does keeping the learners' weights help solve_sequence? (docs/algorithm.md,
"Learning carried over").

The same random reachable targets (``random_reachable(robot, n, seed=0)``) solved in
order with ``Solver.solve_sequence(seed=0)`` and ``SolverConfig.for_robot(robot)``,
with ``keep_learners`` on and off, at 8 mm and 1 mm: targets reached, and the median
FK samples of the last 100 targets and of all of them.

    nice python scripts/measure_keep_learners.py [--n 300]
"""

import argparse

import numpy as np

import marl_ik_cpp as mik


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--n", type=int, default=300, help="targets per arm (default 300)")
    args = p.parse_args()
    print("| arm | radius | learners | reached | median samples, last 100 | median samples, all |")
    print("|---|---|---|---|---|---|")
    for robot in (mik.Robot.baxter_left_arm(), mik.Robot.planar()):
        targets = mik.targets.random_reachable(robot, args.n, seed=0)
        for radius in (0.008, 0.001):
            for keep in (True, False):
                cfg = mik.SolverConfig.for_robot(robot)
                cfg.target_radius = radius
                cfg.keep_learners = keep
                runs = mik.Solver(robot, cfg).solve_sequence(targets, seed=0)
                samples = [r.fk_evaluations for r in runs]
                print(f"| {robot.name} | {1000 * radius:g} mm | {'kept' if keep else 'reset'} | "
                      f"{sum(r.reached for r in runs)}/{len(runs)} | {np.median(samples[-100:]):g} | "
                      f"{np.median(samples):g} |")


if __name__ == "__main__":
    main()
