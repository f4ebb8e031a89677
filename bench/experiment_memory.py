"""Peak memory (RSS) of ``python -m marl_ik_cpp experiment sweep`` against the number of targets.

Each run is a fresh process (``ru_maxrss`` of the child from ``os.wait4``: what
``/usr/bin/time -v`` reports as "Maximum resident set size"), writing into a temporary
directory that is removed afterwards. Repeats each size and prints the median peak RSS
[MB] and wall time [s], and the ratio of each size's RSS to the smallest size's.

    nice python bench/experiment_memory.py --sizes 1000,10000,100000,1000000 --set episodes=1
    nice python bench/experiment_memory.py --sizes 1000,10000,100000            # default episodes

``--pythonpath DIR`` runs another copy of the package (e.g. main's, to measure "before").
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time


def run_once(n: int, settings: list[str], threads: int, pythonpath: str | None) -> tuple[float, float, int]:
    """(peak RSS [MB], wall [s], exit code) of one sweep of n targets in a fresh process."""
    out = tempfile.mkdtemp(prefix="marl_ik_mem_")
    env = dict(os.environ)
    if pythonpath:
        env["PYTHONPATH"] = pythonpath
    cmd = [sys.executable, "-m", "marl_ik_cpp", "experiment", "sweep", "--n", str(n), "--quiet",
           "--threads", str(threads), "--out", out]
    for s in settings:
        cmd += ["--set", s]
    try:
        t0 = time.perf_counter()
        # one child per call: wait4 gives that child's own peak RSS (ru_maxrss, KiB on Linux)
        child = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        _, status, usage = os.wait4(child.pid, 0)
        wall = time.perf_counter() - t0
        code = os.waitstatus_to_exitcode(status)
        if code != 0:
            print(f"n={n}: exit {code}: {child.stderr.read().decode()[-2000:]}", file=sys.stderr)
        child.stderr.close()
        return usage.ru_maxrss / 1024.0, wall, code
    finally:
        shutil.rmtree(out, ignore_errors=True)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sizes", default="1000,10000,100000", help="comma-separated target counts")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="passed on as --set")
    p.add_argument("--repeat", type=int, default=1, help="runs per size (median reported)")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--pythonpath", default=None, help="PYTHONPATH of the child (another copy of the package)")
    args = p.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    print(f"experiment sweep, --set {' '.join(args.set) or '(defaults)'}, {args.threads} threads, "
          f"median of {args.repeat}; load average {os.getloadavg()[0]:.2f}")
    print("| targets | peak RSS [MB] | ratio to the smallest | wall [s] |")
    print("|---:|---:|---:|---:|")
    first = None
    for n in sizes:
        runs = [run_once(n, args.set, args.threads, args.pythonpath) for _ in range(args.repeat)]
        if any(code != 0 for _, _, code in runs):
            print(f"| {n} | failed | | |")
            continue
        rss = statistics.median(r for r, _, _ in runs)
        wall = statistics.median(w for _, w, _ in runs)
        first = first or rss
        print(f"| {n} | {rss:.0f} | {rss / first:.2f} | {wall:.1f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
