"""The continuum-arm experiment of the reproduction (beyond the paper; issue 10).

:func:`continuum_sweep` solves random reachable targets (uniform actuator values
within the limits -> FK, :func:`marl_ik_cpp.targets.random_reachable`) on the
continuum presets with ``SolverConfig.for_robot(arm)`` and the paper's 8 mm goal,
through :func:`marl_ik_cpp.experiment.workspace_sweep`: the rows, files, resume
and seeds are those of every other experiment. :func:`reproduce_continuum` is the
part of ``python -m marl_ik_cpp reproduce`` that runs it and times a typical solve;
:func:`marl_ik_cpp.report.continuum_section` writes its report section.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Callable, Mapping, Sequence

from . import experiment as ex

__all__ = ["CONTINUUM_ARMS", "continuum_name", "continuum_sweep", "reproduce_continuum"]

#: The presets of the experiment: the STIFF-FLOP-like 3 x 50 mm arm (9 chamber lengths)
#: and the 3-section arm of 40 mm sections bent by (theta, phi).
CONTINUUM_ARMS = ("stiff_flop", "3x40")


def continuum_name(preset: str) -> str:
    """The experiment name (and file stem) of a preset's sweep: continuum_<preset>."""
    return f"continuum_{preset}"


def continuum_sweep(arms: Sequence[str] = CONTINUUM_ARMS, *, n: int = 200, seed: int = 0,
                    out_dir=None, **run) -> dict[str, ex.SweepResult]:
    """One :func:`~marl_ik_cpp.experiment.workspace_sweep` per preset on ``n`` random
    reachable targets (``random_reachable(arm, n, seed=seed)``) with
    ``SolverConfig.for_robot(arm)``; `run` takes the backend options of workspace_sweep
    (backend, threads, progress, resume, ...). Returns {preset: result}."""
    return {preset: ex.workspace_sweep({"kind": "continuum", "preset": preset}, n=n, seed=seed, out_dir=out_dir,
                                       name=continuum_name(preset), **run)
            for preset in arms}


def reproduce_continuum(out: Path, *, quick: bool, seed: int, run: Mapping,
                        say: Callable[[str], None]) -> list[ex.SweepResult]:
    """The reproduction's continuum section: the sweep (50 targets per arm with quick, else
    200), then the typical solve of each arm re-solved alone on one thread and timed
    (``<name>_example`` in timings.json; kept when a resumed sweep solved nothing new)."""
    results = continuum_sweep(n=50 if quick else 200, seed=seed, out_dir=out, **run)
    for preset, res in results.items():
        s = res.summary
        say(f"{res.name}: reached {s['reached']}/{s['n']} within {1000 * s['config']['target_radius']:g} mm, "
            f"converged {s['converged']}, mean episodes {s['episodes_mean'] or 0:.1f}  [{res.wall_time:.1f} s]")
        if res.resumed == res.solves and ex.has_time(out, f"{res.name}_example"):
            continue
        row = ex.example_row(res.rows)
        t0 = time.perf_counter()
        again = ex.rerun_row(row)
        ex.record_time(out, f"{res.name}_example", time.perf_counter() - t0, target_index=row["target_index"],
                       actions=row["actions"], reproduced=ex.rows_match(again, row))
    return list(results.values())
