"""Example 3: constant-curvature continuum arms, solved with SolverConfig.for_robot.

A 3-section arm of 40 mm sections bent by (theta, phi) per section, and the
STIFF-FLOP-like arm of 3 x 50 mm modules driven by 9 chamber lengths [m].
"""

import numpy as np

import marl_ik_cpp as mik

for arm in (mik.Robot.continuum(sections=3, section_length=0.04, actuation="bend"),
            mik.Robot.continuum_preset("stiff_flop")):
    targets = mik.targets.random_reachable(arm, 20, seed=1)  # tips at random actuator values
    solver = mik.Solver(arm, mik.SolverConfig.for_robot(arm))
    results = solver.solve_many(targets, seed=0, threads=2)
    reached = sum(r.reached for r in results)
    print(f"{arm.name} ({arm.n_active} agents, reach {1000 * arm.reach:.0f} mm): {reached}/20 reached, "
          f"median {np.median([r.episodes for r in results]):.0f} episodes")
    best = results[0]
    print(f"  target 0: {best.status.name}, error {1000 * best.error:.1f} mm, q = {np.round(best.q, 4)}")
    shape = arm.points(best.q, per_section=8)  # the curved arm at its solution, shape (1 + 8 sections, 3)
    print(f"  shape: {len(shape)} points from {np.round(shape[0], 3)} to {np.round(shape[-1], 3)} m")
