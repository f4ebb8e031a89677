"""Measures the MuJoCo arm of marl_ik_cpp.sim: how far its settled tip is from the kinematic FK.

For n random poses (uniform servo targets within the limits, wrist_3 at rest, seed --seed)
it prints, as Markdown:

- the servo sag: |settled tip - kinematic FK of the same targets| [mm] and the largest
  joint sag |settled angle - target| [mrad] (median, 90th percentile, max);
- how settled "settled" is: the tip's further motion when the arm, after fk returned,
  is simulated --extra more steps [um];
- that the settled tip does not depend on the time step or on where the arm came from:
  the largest difference from the same arm at --fine-timestep, and from an arm that keeps
  its state between calls (keep_state=True, moved there from the previous pose) [um];
- the cost of one fk call: simulation steps and wall time;
- whether every settled tip is below its kinematic one, and how the sag goes with the
  tip's horizontal distance from the base axis (correlation).

    nice python bench/sim_sag.py [--n 200] [--seed 0] [--extra 2000] [--fine-timestep 0.002]

Needs the sim extra: pip install 'marl_ik_cpp[sim]'.
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

from marl_ik_cpp.sim import MujocoArm


def _row(name: str, values, unit: str) -> str:
    v = np.asarray(values)
    return f"| {name} | {np.median(v):.3g} | {np.percentile(v, 90):.3g} | {v.max():.3g} | {unit} |"


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--n", type=int, default=200, help="random poses (default 200)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--extra", type=int, default=2000, help="steps simulated after fk returned (default 2000)")
    p.add_argument("--fine-timestep", type=float, default=0.002, help="[s] the comparison arm's time step")
    args = p.parse_args()
    if args.n < 1 or args.extra < 1:
        p.error("--n and --extra must be >= 1")
    arm, fine, kept = MujocoArm(), MujocoArm(timestep=args.fine_timestep), MujocoArm(keep_state=True)
    rng = np.random.default_rng(args.seed)
    sag, drop, horizontal, joint_sag, further, vs_fine, vs_kept, steps, seconds = ([] for _ in range(9))
    for _ in range(args.n):
        q = rng.uniform(arm.lower, arm.upper)
        q[-1] = arm.rest[-1]
        s0, t0 = arm.steps, time.perf_counter()
        tip = arm.fk(q)
        seconds.append(time.perf_counter() - t0)
        steps.append(arm.steps - s0)
        kinematic = arm.kinematic_fk(q)
        sag.append(1e3 * np.linalg.norm(tip - kinematic))
        drop.append(1e3 * (kinematic[2] - tip[2]))
        horizontal.append(np.hypot(kinematic[0], kinematic[1]))
        joint_sag.append(1e3 * np.max(np.abs(arm.joints() - q)))
        vs_fine.append(1e6 * np.linalg.norm(fine.fk(q) - tip))
        vs_kept.append(1e6 * np.linalg.norm(kept.fk(q) - tip))
        mujoco.mj_step(arm.model, arm.data, nstep=args.extra)
        mujoco.mj_kinematics(arm.model, arm.data)
        further.append(1e6 * np.linalg.norm(arm.tip() - tip))
    prm = arm.params
    print(f"MuJoCo {mujoco.__version__}, {args.n} random poses (seed {args.seed}); kp {prm.kp_shoulder:g} / "
          f"{prm.kp_wrist:g} N m/rad, payload {prm.payload:g} kg, timestep {1e3 * prm.timestep:g} ms, "
          f"settle_tol {prm.settle_tol:g} rad/s\n")
    print("| quantity | median | 90 % | max | unit |\n|---|---|---|---|---|")
    print(_row("tip sag: settled tip - kinematic FK", sag, "mm"))
    print(_row("largest joint sag: settled angle - target", joint_sag, "mrad"))
    print(_row(f"tip motion in {args.extra} more steps after settling", further, "um"))
    print(_row(f"settled tip - the same at timestep {1e3 * args.fine_timestep:g} ms", vs_fine, "um"))
    print(_row("settled tip - the same with keep_state=True", vs_kept, "um"))
    print(_row("simulation steps per fk call", steps, "steps"))
    print(_row("wall time per fk call", 1e3 * np.array(seconds), "ms"))
    print(f"\nEvery settled tip is below its kinematic one: {all(d > 0 for d in drop)} (by {min(drop):.3g} mm at "
          f"least); correlation of the sag with the tip's horizontal distance from the base axis: "
          f"{np.corrcoef(sag, horizontal)[0, 1]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
