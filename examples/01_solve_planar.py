"""Example 1: solve one target for the paper's planar 6-DOF arm."""

import numpy as np

import marl_ik_cpp as mik

arm = mik.Robot.planar(n_joints=6, length=1.0)  # equal links, 1 m in total, joints in [-pi, pi]
solver = mik.Solver(arm, mik.SolverConfig.paper_planar())  # Table 1 of the paper
target = arm.fk([0.4, -0.3, 0.5, 0.2, -0.6, 0.3])  # a reachable target [m]

res = solver.solve(target, seed=1)
print(f"status {res.status.name}, error {res.error * 1000:.2f} mm, {res.episodes} episodes, {res.actions} actions")
print("q =", np.round(res.q, 4), "rad")
print("best reward per episode:", res.history["best_reward"][:10], "...")
