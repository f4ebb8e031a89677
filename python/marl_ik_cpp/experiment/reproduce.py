"""The reproduction of the paper: every experiment, the figures and ``report.md`` in one
directory (``python -m marl_ik_cpp reproduce``).

It touches only the files it writes: the CSV, JSON and journal of each experiment,
``timings.json``, ``report.md`` and the figures, each recorded in the directory's
manifest (see :mod:`.output`). Without ``resume`` it first deletes the files that the
manifest says an earlier reproduction wrote (another mode's would end up in the
report, or be resumed later), and logs that it replaces them; a file at one of its
names that marl_ik_cpp did not write (a user's own ``report.md``) makes it refuse
before anything is written.
"""

from __future__ import annotations

import importlib.util
import logging
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from .. import backends
from .experiments import DEFAULT_VARIANTS, ExperimentResult, ablation, model_selection, repeatability, rerun_row
from .experiments import rows_match, workspace_sweep
from .output import OutputDir, say_replaced
from .resultfile import JOURNAL_SUFFIX
from .stats import example_row

__all__ = ["REPRODUCE_NAMES", "Reproduction", "reproduce"]

#: The experiments that reproduce writes, <name>.csv / <name>.json / <name>_*.png (quick: not the Baxter grid
#: and repeatability).
REPRODUCE_NAMES = ("planar_grid", "planar_sweep", "planar_repeat", "planar_ablation", "baxter_grid",
                   "baxter_sweep", "baxter_repeat", "continuum_stiff_flop", "continuum_3x40", "miscalibration",
                   "baxter_trajectory", "baxter_trajectory_1mm", "baxter_sequence", "baxter_sequence_1mm",
                   "planar_sequence", "many_joints")
_FULL_ONLY = ("baxter_grid", "baxter_repeat", "baxter_trajectory_1mm", "baxter_sequence_1mm", "many_joints")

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


def _fmt(v, spec=".2f") -> str:
    return "-" if v is None else format(v, spec)


def summary_line(name: str, s: dict) -> str:
    """One line of counts and means of an experiment's summary."""
    return (f"{name}: reached {s['reached']}/{s['n']} within radius, converged {s['converged']}, "
            f"error {_fmt(s['error_mm_mean'])} +- {_fmt(s['error_mm_sd'])} mm, "
            f"mean episodes {_fmt(s['episodes_mean'], '.1f')}")


def resumed_note(r: ExperimentResult) -> str:
    return f" (resumed: {r.resumed}/{r.solves} rows were done)" if r.resumed else ""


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
    """Runs every experiment of the paper into `out_dir` (planar grid, sweep,
    repeatability and ablation; the Baxter sweep, and in the full mode its grid and
    repeatability), times one example solve of each sweep, draws the figures (with the
    ``plot`` extra) and writes ``report.md``. `say` gets one line per experiment (None:
    silent). The result files do not depend on backend or threads."""
    backends.check_run_arguments(backend, threads, ray_address)
    if seed < 0:
        raise ValueError(f"seed must be >= 0, got {seed}")
    if backend == "ray" and importlib.util.find_spec("ray") is None:
        raise RuntimeError("the ray backend needs Ray: pip install 'marl_ik_cpp[ray]'")
    echo = say or (lambda text: None)
    names = [n for n in REPRODUCE_NAMES if not (quick and n in _FULL_ONLY)]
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
        kw = {"backend": backend, "threads": threads, "ray_address": ray_address, "progress": progress,
              "resume": resume, "out_dir": out.path}
        mode = "quick" if quick else "full"
        if backend == "ray":
            backends.ray_init(ray_address, threads)
        try:
            results = done.results
            _run_experiments(results, quick, seed, kw, echo)
            from ..continuum import reproduce_continuum  # beyond the paper: continuum arms

            run = {k: v for k, v in kw.items() if k != "out_dir"}
            for res in reproduce_continuum(out.path, quick=quick, seed=seed, run=run, say=echo):
                results[res.name] = res
            from .miscalibration import reproduce_miscalibration  # beyond the paper: why model-free

            results["miscalibration"] = reproduce_miscalibration(out.path, quick=quick, seed=seed, run=run, say=echo)
            _run_carryover(out.path, quick, seed, resume, echo)  # beyond the paper: learning carried over
            # --resume of a finished directory: nothing solved, so the timings (and the report) stay
            nothing_new = all(x.resumed == x.solves for x in results.values())
            keep = [k for k in ("planar_sweep_example", "baxter_sweep_example", "experiments_total",
                                "reproduce_total") if nothing_new and out.has_time(k)]
            resumed = {"resumed": True} if any(x.resumed for x in results.values()) else {}

            # Fig. 3 / Figs. 6-7: time one typical solve alone, on one thread
            for name in ("planar_sweep", "baxter_sweep"):
                if f"{name}_example" in keep:
                    continue
                row = example_row(results[name].rows)
                t0 = time.perf_counter()
                again = rerun_row(row)
                wall = time.perf_counter() - t0
                out.record_time(f"{name}_example", wall, target_index=row["target_index"], actions=row["actions"],
                                reproduced=rows_match(again, row))
        finally:
            if backend == "ray":
                backends.ray_shutdown()
        run_info = {"mode": mode, "backend": backend, "threads": threads or os.cpu_count(), **resumed}
        if "experiments_total" not in keep:
            out.record_time("experiments_total", time.perf_counter() - t_start, **run_info)
        done.figures = _figures(out, names)
        from .. import report

        done.report = report.write_report(out.path)
        done.wall_time = time.perf_counter() - t_start
        if "reproduce_total" not in keep:
            out.record_time("reproduce_total", done.wall_time, **run_info)
        report.write_report(out.path)  # again, with the total time
    echo(f"wrote {len(done.figures)} figures and {done.report}  [total {done.wall_time:.1f} s]")
    return done


def _run_experiments(results: dict, quick: bool, seed: int, kw: dict, echo: Callable[[str], None]) -> None:
    runs_grid, runs_repeat, runs_ablation = (1, 2, 2) if quick else (5, 5, 5)
    variants = dict(DEFAULT_VARIANTS)
    if not quick:  # the paper's accumulating traces too (the preset uses replacing)
        variants["reward_guided_accumulating"] = {"reward_guided": True, "trace_mode": "accumulating"}
        variants["no_reward_guided_accumulating"] = {"reward_guided": False, "trace_mode": "accumulating"}

    r = results["planar_grid"] = model_selection("planar", goals=20, runs=runs_grid, seed=seed, name="planar_grid",
                                                 history=False, **kw)
    b = r.best
    echo(f"planar_grid: {len(r.cells)} cells x {r.summary['goals']} goals x {runs_grid} run(s); best "
         f"T={b['tilings']} alpha={b['alpha']:g}: reached {b['reached']}/{b['n']}, error "
         f"{_fmt(b['error_mm_mean'])} +- {_fmt(b['error_mm_sd'])} mm, episodes "
         f"{_fmt(b['episodes_mean'], '.1f')}  [{r.wall_time:.1f} s]{resumed_note(r)}")
    s = results["planar_sweep"] = workspace_sweep("planar", seed=seed, name="planar_sweep", **kw)
    echo(summary_line("planar_sweep", s.summary) + f"  [{s.wall_time:.1f} s]{resumed_note(s)}")
    p = results["planar_repeat"] = repeatability("planar", runs=runs_repeat, seed=seed, name="planar_repeat", **kw)
    echo(summary_line("planar_repeat", p.summary) + f"; reached in all {runs_repeat} runs: "
         f"{p.summary['reached_all_runs']}/{p.summary['targets']}  [{p.wall_time:.1f} s]{resumed_note(p)}")
    a = results["planar_ablation"] = ablation("planar", goals=20, runs=runs_ablation, seed=seed, variants=variants,
                                              name="planar_ablation", **kw)
    for vname, v in a.variants.items():
        echo(f"planar_ablation {vname}: reached per run {v['reached_per_run']}, converged per run "
             f"{v['converged_per_run']}, repeatable {v['repeatable']}, mean episodes "
             f"{_fmt(v['episodes_mean'], '.1f')}, median accumulated |reward| "
             f"{v['accumulated_abs_reward_median']:.3g}")
    echo(f"planar_ablation: [{a.wall_time:.1f} s]{resumed_note(a)}")
    if not quick:
        g = results["baxter_grid"] = model_selection("baxter", goals=20, runs=5, seed=seed, name="baxter_grid",
                                                     history=False, **kw)
        b = g.best
        echo(f"baxter_grid: best T={b['tilings']} alpha={b['alpha']:g}: reached {b['reached']}/{b['n']}, "
             f"episodes {_fmt(b['episodes_mean'], '.1f')}  [{g.wall_time:.1f} s]{resumed_note(g)}")
    bx = results["baxter_sweep"] = workspace_sweep("baxter", n=50 if quick else 150, seed=seed, name="baxter_sweep",
                                                   **kw)
    echo(summary_line("baxter_sweep", bx.summary) + f"  [{bx.wall_time:.1f} s]{resumed_note(bx)}")
    if not quick:
        bp = results["baxter_repeat"] = repeatability("baxter", n=150, runs=5, seed=seed, name="baxter_repeat", **kw)
        echo(summary_line("baxter_repeat", bp.summary) + f"; reached in all 5 runs: "
             f"{bp.summary['reached_all_runs']}/150  [{bp.wall_time:.1f} s]{resumed_note(bp)}")


def _run_carryover(out: Path, quick: bool, seed: int, resume: bool, echo: Callable[[str], None]) -> None:
    """The carry-over experiments (experiment/carryover.py): trajectories and targets in sequence
    on the Baxter and the planar arm, against CMA-ES and Nelder-Mead where the peers extra is
    installed; in full mode also at 1 mm and the many-joints comparison. They run in seconds
    (the peers, in Python, take most of it); with resume a finished one is not run again."""
    from . import carryover as co

    peers = ("cmaes", "nelder_mead") if importlib.util.find_spec("cmaes") else ()
    if not peers:
        log.warning("the carry-over experiments run without CMA-ES and Nelder-Mead: they need the peers extra "
                    "(pip install 'marl_ik_cpp[peers]')")
    quick_peers = peers[:1]
    plan = [("baxter_trajectory", lambda n: co.trajectory("baxter", shapes=("circle",) if quick else co.SHAPES,
                                                          spacings=(0.005,) if quick else (0.005, 0.02),
                                                          seed=seed, out_dir=out, name=n)),
            ("baxter_sequence", lambda n: co.many_targets("baxter", n=30 if quick else 300,
                                                          peers=quick_peers if quick else peers, seed=seed,
                                                          out_dir=out, name=n)),
            ("planar_sequence", lambda n: co.many_targets("planar", n=30 if quick else 300,
                                                          peers=quick_peers if quick else peers, seed=seed,
                                                          out_dir=out, name=n))]
    if not quick:
        plan += [("baxter_trajectory_1mm", lambda n: co.trajectory("baxter", radius=0.001, seed=seed, out_dir=out,
                                                                   name=n)),
                 ("baxter_sequence_1mm", lambda n: co.many_targets("baxter", n=300, radius=0.001, peers=peers,
                                                                   seed=seed, out_dir=out, name=n)),
                 ("many_joints", lambda n: co.many_joints(n=20, peers=peers, seed=seed, out_dir=out, name=n))]
    for name, run in plan:
        if resume and (out / f"{name}.json").is_file():
            continue
        r = run(name)
        echo(f"{name}: {len(r.rows)} solves  [{r.wall_time:.1f} s]")


def _figures(out: OutputDir, names: list[str]) -> list[str]:
    """Draws the figures of these experiments (claiming each file first); none without matplotlib."""
    if importlib.util.find_spec("matplotlib") is None:
        log.warning("figures not drawn: they need matplotlib (pip install 'marl_ik_cpp[plot]'); "
                    "report.md is written without them")
        return []
    from .. import plots

    return plots.make_all(out.path, only=names, claim=lambda path: out.claim([Path(path).name]))
