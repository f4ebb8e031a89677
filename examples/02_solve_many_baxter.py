"""Example 2: many Baxter targets on a thread pool; each uses seed + i."""

import marl_ik_cpp as mik

baxter = mik.Robot.baxter_left_arm()  # shipped URDF, neutral rest pose, left_w2 locked
solver = mik.Solver(baxter, mik.SolverConfig.paper_baxter())  # Table 3 of the paper
targets = mik.targets.random_reachable(baxter, 10, seed=0)  # FK of uniform in-limit joint angles

for i, res in enumerate(solver.solve_many(targets, seed=0, threads=2)):
    print(f"target {i}: {res.status.name}, error {res.error * 1000:.2f} mm after {res.episodes} episodes")
