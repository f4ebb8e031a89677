"""The reproduction of the paper: every experiment's steps, the figures and ``report.md`` in
one directory (``python -m marl_ik_cpp reproduce``).

The steps are those the experiment modules declare (:func:`marl_ik_cpp.experiment.registry.steps`,
in their order; ``--quick`` leaves out the full-only ones). It touches only the files it
writes: the CSV, JSON and journal of each step, ``timings.json``, ``report.md`` and the
figures, each recorded in the directory's manifest (see :mod:`marl_ik_cpp.experiment.output`).
Without ``resume`` it first deletes the files that the manifest says an earlier
reproduction wrote (another mode's would end up in the report, or be resumed later), and
logs that it replaces them; a file at one of its names that marl_ik_cpp did not write (a
user's own ``report.md``) makes it refuse before anything is written.
"""

from __future__ import annotations

import importlib.util
import logging
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from . import backends, report
from .experiment import registry
from .experiment.output import OutputDir, say_replaced
from .experiment.resultfile import JOURNAL_SUFFIX
from .experiment.run import ExperimentResult, RunOptions, rerun_row, rows_match
from .rows import example_row

__all__ = ["REPRODUCE_NAMES", "Reproduction", "reproduce", "reproduction_names"]

log = logging.getLogger("marl_ik_cpp.experiment")


@dataclass
class Reproduction:
    """What reproduce() did: the results of each experiment (by name), the figures and the
    report written, and the wall time [s] of the whole call."""

    out_dir: str
    results: dict[str, ExperimentResult] = field(default_factory=dict)
    figures: list[str] = field(default_factory=list)
    report: str = ""
    wall_time: float = 0.0


def reproduction_names(quick: bool = False) -> list[str]:
    """The names (file stems) of the reproduction's steps, in order (quick: without the full-only ones)."""
    return [s.name for s in registry.steps() if not (quick and s.full_only)]


def __getattr__(name: str):
    if name == "REPRODUCE_NAMES":  # the names of every step of the full reproduction, as registered now
        return tuple(reproduction_names())
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _time_example(out: OutputDir, result: ExperimentResult) -> None:
    """Fig. 3 / Figs. 6-7: one typical solve of a sweep re-solved alone, on one thread, and timed
    (<name>_example in timings.json; kept when a resumed sweep solved nothing new)."""
    name = f"{result.name}_example"
    if result.resumed == result.solves and out.has_time(name):
        return
    row = example_row(result.rows)
    t0 = time.perf_counter()
    again = rerun_row(row)
    wall = time.perf_counter() - t0
    out.record_time(name, wall, target_index=row["target_index"], actions=row["actions"],
                    reproduced=rows_match(again, row))


def reproduce(
    out_dir="results",
    *,
    quick: bool = False,
    backend: str = "threads",
    threads: int | None = None,
    ray_address: str | None = None,
    seed: int = 0,
    resume: bool = False,
    progress: bool | None = None,
    say: Callable[[str], None] | None = print,
) -> Reproduction:
    """Runs every step of the reproduction into `out_dir` (the paper's planar grid, sweep,
    repeatability and ablation; the Baxter sweep, and in the full mode its grid and
    repeatability; then the experiments beyond the paper), times one example solve of each
    sweep, draws the figures (with the ``plot`` extra) and writes ``report.md``. `say` gets
    the summary lines of each step (None: silent). The result files do not depend on
    backend or threads."""
    options = RunOptions(backend, threads, ray_address, progress, out_dir=out_dir, resume=resume)
    options.check()
    if seed < 0:
        raise ValueError(f"seed must be >= 0, got {seed}")
    if backend == "ray" and importlib.util.find_spec("ray") is None:
        raise RuntimeError("the ray backend needs Ray: pip install 'marl_ik_cpp[ray]'")
    echo = say or (lambda text: None)
    names = reproduction_names(quick)
    own = [n + s for n in names for s in (".csv", ".json", JOURNAL_SUFFIX)] + ["timings.json", "report.md"]
    t_start = time.perf_counter()
    with OutputDir(out_dir, run="reproduce") as out:
        out.check(own)  # a user's file at one of these names: refused before anything is written
        if not resume:
            earlier = out.files_of("reproduce")
            say_replaced(out.path, [n for n in earlier if (out.path / n).exists()])
            out.remove(earlier)
        out.claim(own)
        done = Reproduction(str(out.path))
        plan = registry.Plan(out.path, quick, seed, options.replace(out_dir=out.path), echo, done.results)
        keep = _run_steps(plan, out, ray_address, threads)
        run_info = {"mode": "quick" if quick else "full", "backend": backend, "threads": threads or os.cpu_count(),
                    **({"resumed": True} if any(x.resumed for x in done.results.values()) else {})}
        if "experiments_total" not in keep:
            out.record_time("experiments_total", time.perf_counter() - t_start, **run_info)
        done.figures = _figures(out, names)
        done.report = report.write_report(out.path)
        done.wall_time = time.perf_counter() - t_start
        if "reproduce_total" not in keep:
            out.record_time("reproduce_total", done.wall_time, **run_info)
        report.write_report(out.path)  # again, with the total time
    echo(f"wrote {len(done.figures)} figures and {done.report}  [total {done.wall_time:.1f} s]")
    return done


def _run_steps(plan: registry.Plan, out: OutputDir, ray_address: str | None, threads: int | None) -> list[str]:
    """Runs the steps (on Ray, in one cluster for all of them); returns the totals of timings.json
    to keep: those of an earlier run when resuming a finished directory solved nothing."""
    ray = plan.options.backend == "ray"
    if ray:
        backends.ray_init(ray_address, threads)
    try:
        for step in registry.steps():
            if plan.quick and step.full_only:
                continue
            result = plan.results[step.name] = step.run(plan)
            if step.example:
                _time_example(out, result)
    finally:
        if ray:
            backends.ray_shutdown()
    # --resume of a finished directory: nothing solved, so the totals (and the report) stay
    nothing_new = all(x.resumed == x.solves for x in plan.results.values())
    return [k for k in ("experiments_total", "reproduce_total") if nothing_new and out.has_time(k)]


def _figures(out: OutputDir, names: list[str]) -> list[str]:
    """Draws the figures of these experiments (claiming each file first); none without matplotlib."""
    if importlib.util.find_spec("matplotlib") is None:
        log.warning("figures not drawn: they need matplotlib (pip install 'marl_ik_cpp[plot]'); "
                    "report.md is written without them")
        return []
    from . import plots

    return plots.make_all(out.path, only=names, claim=lambda path: out.claim([Path(path).name]))
