#!/usr/bin/env python3
"""The measurements behind the precise pipeline's defaults (docs/algorithm.md, "Precision").

For each arm, random reachable targets (seed 5) at 1 mm and 0.1 mm, solved with
SolverConfig.for_robot(arm) and with other handover radii and approach action scales:
targets reached, median FK samples and median joint travel of the reached ones.

    nice python scripts/measure_precision.py [--n 200] [--arms planar,baxter,3x40,stiff_flop]
"""

import argparse

import numpy as np

import marl_ik_cpp as mik

ARMS = {
    "planar": lambda: mik.Robot.planar(n_joints=6, length=1.0),
    "baxter": mik.Robot.baxter_left_arm,
    "3x40": lambda: mik.Robot.continuum_preset("3x40"),
    "stiff_flop": lambda: mik.Robot.continuum_preset("stiff_flop"),
}
#: (handover radius as a fraction of the reach, approach action scale); None = the default.
VARIANTS = [None, (0.08, 2.0), (0.08, 4.0), (0.15, 4.0), (0.2, 2.0), (0.2, 4.0), (0.3, 2.0)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--arms", default=",".join(ARMS))
    args = ap.parse_args()
    print("| arm | radius | handover | approach actions | reached | median samples | median travel |")
    print("|---|---|---|---|---|---|---|")
    for name in args.arms.split(","):
        robot = ARMS[name]()
        targets = mik.targets.random_reachable(robot, args.n, seed=5)
        for radius in (1e-3, 1e-4):
            for v in VARIANTS:
                cfg = mik.SolverConfig.for_robot(robot).replace(target_radius=radius)
                if v is not None:
                    cfg.handover_radius, cfg.approach_action_scale = v[0] * robot.reach, v[1]
                res = mik.Solver(robot, cfg).solve_many(targets, seed=0)
                ok = [r for r in res if r.reached]
                label = "default" if v is None else f"{cfg.handover_radius * 1000:.0f} mm"
                print(f"| {name} | {radius * 1000:g} mm | {label} | x{cfg.approach_action_scale:g} | {len(ok)}/{len(res)} "
                      f"| {np.median([r.fk_evaluations for r in ok]):.0f} | {np.median([r.joint_travel for r in ok]):.2f} |",
                      flush=True)


if __name__ == "__main__":
    main()
