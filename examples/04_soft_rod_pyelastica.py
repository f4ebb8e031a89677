"""Example 4: a soft arm simulated by PyElastica, solved through Robot.from_function.

A 20 cm Cosserat rod (PyElastica, a real soft-body simulator) stands on its base
along +z, in two segments with two muscle-like bending moments each: 4 actuators,
4 agents. The solver sees only the tip of the settled rod, as it would on a real
soft arm. Needs the soft extra: pip install 'marl_ik_cpp[soft]'.

    python examples/04_soft_rod_pyelastica.py [--targets 3] [--episodes 60] [--radius 0.001]

With --radius below 8 mm the solver runs its precise pipeline (docs/algorithm.md):
the learners approach, a model-free finish estimates how the tip moves from the
rod's own responses and ends the solve.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import marl_ik_cpp as mik
from marl_ik_cpp.soft import ElasticaArm, elastica_available


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--targets", type=int, default=3, help="random reachable targets (default 3)")
    p.add_argument("--episodes", type=int, default=60, help="episode budget per target (default 60)")
    p.add_argument("--radius", type=float, default=None, help="goal radius [m] (default: for_robot's 8 mm)")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    if not elastica_available():
        print("this example needs PyElastica: pip install 'marl_ik_cpp[soft]'")
        return 0
    t0 = time.perf_counter()
    sim = ElasticaArm(segments=2)
    robot = sim.robot()  # origin: the base; reach: 1.1 x the rod's length (no fk call spent)
    print(f"{robot.name}: {robot.n_joints} bending moments in +-{sim.moment_max:.4f} N m, "
          f"built in {time.perf_counter() - t0:.1f} s (the first run also compiles PyElastica's kernels)")
    # Targets: the settled tips at random moments (reachable by construction).
    rng = np.random.default_rng(args.seed)
    targets = [robot.fk(rng.uniform(robot.lower, robot.upper)) for _ in range(args.targets)]
    cfg = mik.SolverConfig.for_robot(robot).replace(episodes=args.episodes)
    if args.radius is not None:
        cfg.target_radius = args.radius
    solver = mik.Solver(robot, cfg)
    for i, target in enumerate(targets):
        steps0 = sim.steps
        try:
            res = solver.solve(target, seed=args.seed + i)
        except RuntimeError as e:  # fk's error ends the solve; at some moments the rod never settles
            print(f"target {i} {np.round(target, 3)} m: the solve ended on the simulator's error: {e}")
            continue
        print(f"target {i} {np.round(target, 3)} m: {res.status.name}, error {1000 * res.error:.1f} mm, "
              f"{res.episodes} episodes, {res.fk_evaluations} fk calls ({sim.steps - steps0} rod steps), "
              f"joint travel {res.joint_travel:.3f} N m, {res.seconds:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
