"""Measures the candidate defaults of SolverConfig.for_robot for continuum arms.

Every row is SolverConfig.for_robot(arm) with the fields shown changed, on the
same random reachable targets (uniform actuator values within the limits -> FK,
marl_ik_cpp.targets.random_reachable, seed --target-seed), solve_many with seed 0. It prints
a Markdown table: targets reached within the radius, converged, median episodes
and the median time per solve.

    nice python scripts/measure_continuum.py [--n 200] [--threads 2] [--arms stiff_flop,3x40,2x40]
                                             [--only-default] [--target-seed S]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import marl_ik_cpp as mik
from marl_ik_cpp.targets import random_reachable

#: Table 3's increments relative to its largest one.
STEPS = np.array([-1.0, -0.2, -0.1, -0.05, 0.0, 0.05, 0.1, 0.2, 1.0])


def actions(largest: float) -> list[float]:
    return [float(v) for v in STEPS * largest]


def candidates(arm: mik.Robot) -> list[tuple[str, dict]]:
    span = min(arm.upper[j] - arm.lower[j] for j in arm.active_joints)
    rows: list[tuple[str, dict]] = [("for_robot (default)", {})]
    for frac in (0.025, 0.05, 0.1, 0.2):
        rows.append((f"largest step {frac:g} x span ({1000 * frac * span:.3g} m-units/1000)",
                     {"actions": actions(frac * span)}))
    rows.append(("paper_baxter actions (rad)", {"actions": list(mik.SolverConfig.paper_baxter().actions)}))
    rows.append(("tiles 20x6x10", {"tiles": (20, 6, 10)}))
    rows.append(("tiles 40x12x20", {"tiles": (40, 12, 20)}))
    rows.append(("offsets uniform", {"offsets": mik.OffsetMode.uniform}))
    rows.append(("attempts 3", {"attempts": 3}))
    return rows


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--n", type=int, default=200)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--arms", default="stiff_flop,3x40,2x40")
    p.add_argument("--only-default", action="store_true", help="measure the for_robot default alone")
    p.add_argument("--target-seed", type=int, default=0, help="seed of random_reachable (default 0)")
    args = p.parse_args()
    print("| arm | variant | reached | converged | median episodes | median ms per solve |")
    print("|---|---|---|---|---|---|")
    for name in args.arms.split(","):
        arm = mik.Robot.continuum_preset(name)
        targets = random_reachable(arm, args.n, seed=args.target_seed)
        rows = candidates(arm)[:1] if args.only_default else candidates(arm)
        for label, over in rows:
            cfg = mik.SolverConfig.for_robot(arm).replace(**over) if over else mik.SolverConfig.for_robot(arm)
            solver = mik.Solver(arm, cfg)
            t0 = time.perf_counter()
            res = solver.solve_many(targets, seed=0, threads=args.threads)
            wall = time.perf_counter() - t0
            reached = sum(r.reached for r in res)
            conv = sum(r.status == mik.Status.converged for r in res)
            eps = float(np.median([r.episodes for r in res]))
            ms = 1000 * float(np.median([r.seconds for r in res]))
            print(f"| {name} | {label} | {reached}/{args.n} ({100 * reached / args.n:.1f} %) | {conv} | {eps:g} | "
                  f"{ms:.1f} |  <!-- {wall:.1f} s -->", flush=True)


if __name__ == "__main__":
    main()
