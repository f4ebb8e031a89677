"""Example 6: a rigid arm simulated by MuJoCo under gravity, solved through Robot.from_function.

A 6-joint arm in a UR5e-like geometry (marl_ik_cpp.sim.MujocoArm) holds its pose with
position servos of finite gain, so it settles below where its joint targets point: the
settled tip differs from the kinematic FK of the same targets by the servo sag
(median 7 mm, up to 38 mm; docs/arms.md). The solver sees only the settled tip, as on
a real arm; targets are settled tips at random servo targets (reachable by
construction). Beside it, a model-based IK on the arm's kinematic model
(marl_ik_cpp.model_ik_solve) applied to the simulated arm without looking misses by
the sag, and model_ik_corrected steps on the arm with the model's Jacobian.
Needs the sim extra: pip install 'marl_ik_cpp[sim]'.

    python examples/06_mujoco_arm.py [--targets 20] [--radius 0.001] [--seed 0]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import marl_ik_cpp as mik
from marl_ik_cpp.sim import MujocoArm, mujoco_available
from marl_ik_cpp.targets import random_reachable


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--targets", type=int, default=20, help="random reachable targets (default 20)")
    p.add_argument("--radius", type=float, default=0.001, help="goal radius [m] (default 0.001)")
    p.add_argument("--seed", type=int, default=0, help="seed of the targets; target i is solved with seed + i")
    args = p.parse_args()
    if args.targets < 1:
        p.error("--targets must be >= 1")
    if not mujoco_available():
        print("this example needs MuJoCo: pip install 'marl_ik_cpp[sim]'")
        return 0
    sim = MujocoArm()
    robot = sim.robot()  # origin: the shoulder; reach: a proven bound (no fk call spent)
    model = sim.kinematic_robot()  # the same arm without physics: what a model-based IK knows
    print(f"{robot.name}: {robot.n_active} servos (wrist_3 locked), kp {sim.params.kp_shoulder:g} / "
          f"{sim.params.kp_wrist:g} N m/rad, {sim.params.payload:g} kg payload, reach {sim.reach:.3f} m")
    targets = random_reachable(robot, args.targets, seed=args.seed)  # settled tips
    solver = mik.Solver(robot, mik.SolverConfig.for_robot(robot).replace(target_radius=args.radius))
    correction = mik.CorrectionSettings(radius=args.radius)
    ours, kinematic, corrected = [], [], []
    for i, target in enumerate(targets):
        res = solver.solve(target, seed=args.seed + i)
        ours.append((res.reached, res.error, res.fk_evaluations, res.seconds))
        kin = mik.model_ik_solve(model, target)  # on the kinematic model, applied unseen
        kinematic.append((kin.error, float(np.linalg.norm(sim.fk(kin.q) - target))))
        t0 = time.perf_counter()
        cor = mik.model_ik_corrected(model, robot, target, correction=correction)
        corrected.append((cor.error <= args.radius, cor.error, cor.observations, time.perf_counter() - t0))
        print(f"target {i:2d}: {res.status.name}, error {1e3 * res.error:.3f} mm, {res.fk_evaluations} samples, "
              f"{res.seconds:.2f} s | kinematic IK misses the arm by {1e3 * kinematic[-1][1]:.2f} mm "
              f"({1e3 * kin.error:.4f} mm on the model) | corrected: {cor.status.name}, {1e3 * cor.error:.3f} mm, "
              f"{cor.observations} samples")
    summary(args.radius, ours, kinematic, corrected)
    return 0


def summary(radius: float, ours, kinematic, corrected) -> None:
    n = len(ours)
    for name, rows in (("marl_ik (model-free, on the simulated arm)", ours),
                       ("model_ik_corrected (kinematic model + observations)", corrected)):
        reached, error, samples, seconds = (np.array(c, dtype=float) for c in zip(*rows))
        print(f"{name}: reached {int(reached.sum())}/{n} within {1e3 * radius:g} mm; error median "
              f"{1e3 * np.median(error):.3f} mm, max {1e3 * error.max():.3f} mm; samples median "
              f"{np.median(samples):g}, max {samples.max():g}; median {np.median(seconds):.2f} s per target")
    on_model, on_arm = (1e3 * np.array(c) for c in zip(*kinematic))
    print(f"model_ik_solve (kinematic model, applied unseen): within {1e3 * radius:g} mm on "
          f"{int((on_arm <= 1e3 * radius).sum())}/{n}; misses the simulated arm by a median {np.median(on_arm):.2f} mm, "
          f"max {on_arm.max():.2f} mm (on the model: max {on_model.max():.4f} mm)")


if __name__ == "__main__":
    raise SystemExit(main())
