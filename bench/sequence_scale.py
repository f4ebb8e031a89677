#!/usr/bin/env python3
"""solve_sequence over many targets: time per target and memory stay flat (issue 21, item 8).

One ``Solver.solve_sequence`` experience over N random reachable Baxter targets
(``random_reachable(arm, N, seed)``) at 1 mm (``for_robot(arm).replace(target_radius=1e-3)``),
fed in chunks of ``--chunk`` targets to one solver (the experience carries over between
calls as within one). Per chunk: wall time per target [ms], the FK evaluations per target,
the observations remembered, the solved targets kept, and the process's RSS [MB]
(VmRSS of /proc/self/status) after the chunk.

    python bench/sequence_scale.py [--n 100000] [--chunk 10000] [--seed 0] [--capacity N]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import marl_ik_cpp as mik
from marl_ik_cpp.targets import random_reachable


def rss_mb() -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100_000)
    parser.add_argument("--chunk", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--capacity", type=int, default=None, help="memory_capacity (default: the config's)")
    args = parser.parse_args()
    arm = mik.Robot.baxter_left_arm()
    config = mik.SolverConfig.for_robot(arm).replace(target_radius=1e-3)
    if args.capacity is not None:
        config = config.replace(memory_capacity=args.capacity)
    targets = random_reachable(arm, args.n, seed=args.seed)
    solver = mik.Solver(arm, config)
    print(f"Baxter, {args.n} targets at 1 mm, memory_capacity {config.memory_capacity}; RSS before: {rss_mb():.0f} MB")
    print("| targets | ms / target | FK / target | reached | solved kept | RSS [MB] |")
    print("|---:|---:|---:|---:|---:|---:|")
    for start in range(0, args.n, args.chunk):
        chunk = targets[start:start + args.chunk]
        t0 = time.perf_counter()
        rows = solver.solve_sequence(chunk, seed=start)
        wall = time.perf_counter() - t0
        fk = np.mean([r.fk_evaluations for r in rows])
        reached = sum(r.reached for r in rows)
        kept = len(solver.solved_targets)
        print(f"| {start + 1}-{start + len(chunk)} | {1000 * wall / len(chunk):.3f} | {fk:.1f} | {reached} | "
              f"{kept} | {rss_mb():.0f} |", flush=True)


if __name__ == "__main__":
    main()
