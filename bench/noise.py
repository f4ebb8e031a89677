"""The acceptance checks of issue 18 (real sensing), measured: prints a Markdown table.

On N random reachable targets per arm (planar 6-DOF, Baxter left arm, 3 x 40 mm continuum;
default 200), 1 mm goal, every solver told sensor_noise = the true sigma (the noise is the
arm's: NoisyArm wraps the real fk):

- sigma = 0.5 mm: truly within 1 mm >= 97 %, false reached <= 1 %, median samples <= 3 x
  the same solver's noise-free median;
- sigma = 1 mm: truly within >= 90 %, false reached <= 1 %;
- 2 % glitches (+20 mm or NaN) at sigma = 0.1 mm: truly within >= 97 %, false reached <= 1 %;
- a 0.1 mm goal at sigma = 0.5 mm: false reached <= 1 %.

    python bench/noise.py [--n 200] [--solvers ours,broyden,cmaes] [--arms planar,baxter,continuum_3x40]
"""

from __future__ import annotations

import argparse
import time

from marl_ik_cpp.experiment.noise import NOISE_ARMS, noise_sweep, summarise


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200, help="targets per arm (default 200)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--arms", default=",".join(NOISE_ARMS))
    ap.add_argument("--solvers", default="ours", help="comma-separated: ours, broyden, cmaes")
    args = ap.parse_args()
    arms, solvers = args.arms.split(","), args.solvers.split(",")
    t0 = time.perf_counter()
    rows = noise_sweep(arms, (0.0, 5e-4, 1e-3), n=args.n, seed=args.seed, solvers=solvers)
    rows += noise_sweep(arms, (1e-4,), glitches=(0.02,), n=args.n, seed=args.seed, solvers=solvers)
    rows += noise_sweep(arms, (5e-4,), radius=1e-4, n=args.n, seed=args.seed, solvers=solvers)
    table = summarise(rows)
    free = {(s["arm"], s["solver"]): s["median_samples"] for s in table if s["sigma"] == 0.0}
    print(f"{args.n} targets per arm, seed {args.seed}, {time.perf_counter() - t0:.0f} s\n")
    print("| arm | sigma [mm] | glitch | goal [mm] | solver | reported reached | truly within | false reached "
          "| true error median / max [mm] | median samples | check |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for s in table:
        n, within, false = s["n"], s["truly_within"] / s["n"], s["false_reached"] / s["n"]
        check = ""
        if s["radius"] == 1e-3 and s["sigma"] == 5e-4 and s["glitch"] == 0.0:
            ratio = s["median_samples"] / max(free.get((s["arm"], s["solver"]), 1.0), 1.0)
            ok = within >= 0.97 and false <= 0.01 and ratio <= 3.0
            check = f"{'pass' if ok else 'FAIL'} (samples x{ratio:.1f})"
        elif s["radius"] == 1e-3 and s["sigma"] == 1e-3:
            check = "pass" if within >= 0.90 and false <= 0.01 else "FAIL"
        elif s["glitch"] > 0.0:
            check = "pass" if within >= 0.97 and false <= 0.01 else "FAIL"
        elif s["radius"] == 1e-4:
            check = "pass" if false <= 0.01 else "FAIL"
        print(f"| {s['arm']} | {s['sigma'] * 1e3:g} | {s['glitch']:g} | {s['radius'] * 1e3:g} | {s['solver']} "
              f"| {s['reported_reached']}/{n} | {s['truly_within']}/{n} | {s['false_reached']}/{n} "
              f"| {s['true_median'] * 1e3:.2f} / {s['true_max'] * 1e3:.2f} | {s['median_samples']:g} | {check} |")


if __name__ == "__main__":
    main()
