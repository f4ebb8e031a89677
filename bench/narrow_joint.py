#!/usr/bin/env python3
"""SolverConfig.for_robot on an arm with one degenerate joint range (issue 21, item 7).

A function Baxter (the shipped left arm's FK behind ``Robot.from_function``, its limits,
left_w2 locked as in ``Robot.baxter_left_arm``) with left_e0 restricted to +-0.01 rad. Three
configs, each solving the same 10 random reachable targets of the restricted arm (``solve``
from rest, seeds 0..9, ``for_robot``'s 8 mm, the paper's mode):

- "unrestricted": for_robot of the same function Baxter without the restriction;
- "before": for_robot's old rule on the restricted arm, every action scaled to the
  narrowest range (largest = 0.175 / pi x 0.02 rad = 0.0011 rad), written out here as the
  old code computed it;
- "after": for_robot now (the degenerate range left out, with a warning).

Prints the largest action, the median FK evaluations (samples) and the targets missed.

    python bench/narrow_joint.py [--n 10] [--seed 0]
"""

from __future__ import annotations

import argparse
import logging
import math

import numpy as np

import marl_ik_cpp as mik
from marl_ik_cpp.targets import random_reachable

NARROW = "left_e0"
BAXTER_STEPS = (-1.0, -0.2, -0.1, -0.05, 0.0, 0.05, 0.1, 0.2, 1.0)


def function_baxter(narrow: float | None) -> mik.Robot:
    baxter = mik.Robot.baxter_left_arm()
    lower, upper = baxter.lower.copy(), baxter.upper.copy()
    if narrow is not None:
        j = baxter.joint_names.index(NARROW)
        lower[j], upper[j] = -narrow, narrow

    def baxter_fk(q):
        return baxter.fk(q)

    arm = mik.Robot.from_function(baxter_fk, lower, upper, rest=np.clip(baxter.rest, lower, upper),
                                  names=baxter.joint_names, origin=baxter.origin, reach=baxter.reach,
                                  name="function-baxter")
    return arm.with_locked(baxter.locked_joints)


def old_rule(arm: mik.Robot, config: mik.SolverConfig) -> mik.SolverConfig:
    span = min(arm.upper[j] - arm.lower[j] for j in arm.active_joints)
    largest = 0.175 / math.pi * span
    return config.replace(actions=[f * largest for f in BAXTER_STEPS])


def run(arm: mik.Robot, config: mik.SolverConfig, targets: np.ndarray) -> tuple[float, int]:
    solver = mik.Solver(arm, config)
    results = [solver.solve(t, seed=i) for i, t in enumerate(targets)]
    return float(np.median([r.fk_evaluations for r in results])), sum(not r.reached for r in results)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING, format="warning: %(message)s")
    restricted = function_baxter(0.01)
    targets = random_reachable(restricted, args.n, seed=args.seed)
    unrestricted = function_baxter(None)
    cases = {"unrestricted": (unrestricted, mik.SolverConfig.for_robot(unrestricted)),
             "before": (restricted, old_rule(restricted, mik.SolverConfig.for_robot(restricted))),
             "after": (restricted, mik.SolverConfig.for_robot(restricted))}
    print(f"| config | largest action [rad] | median samples | missed of {args.n} |")
    print("|---|---:|---:|---:|")
    for name, (arm, config) in cases.items():
        median, missed = run(arm, config, targets)
        print(f"| {name} | {max(config.actions):.4g} | {median:g} | {missed} |", flush=True)


if __name__ == "__main__":
    main()
