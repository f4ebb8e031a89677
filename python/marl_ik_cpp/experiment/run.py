"""How every experiment runs: one set of run options, one execution, one result object.

- :class:`RunOptions`: where and how the solves run and where the rows go (backend,
  threads, Ray address, progress bar, output directory, resume, rows kept in memory).
  Every experiment function takes them as keywords (``**run``) or as ``options=``.
- :class:`Execution`: solves an experiment's :class:`~.tasks.TaskList` on the backends
  (:func:`marl_ik_cpp.backends.run_tasks`), feeds every row, in task order, to the
  experiment's statistics, and with an output directory writes the result files as the
  rows come (:class:`~.resultfile.ResultFile`; ``resume=True`` carries on an interrupted
  run). :meth:`Execution.finish` completes the experiment's :class:`ExperimentResult`.
- :func:`rerun_row` and :func:`rows_match`: re-solve one row of a solver experiment alone,
  and compare two rows' results.
"""

from __future__ import annotations

import os
import time
from dataclasses import asdict, dataclass, field, fields
from typing import Any, Callable, Mapping

import numpy as np

from ..backends import cached_solver, check_run_arguments, run_tasks
from ..display import fmt
from ..rows import RESULT_KEYS, parse_value, result_fields
from ..specs import robot_from_spec
from ..targets import load_targets, planar_workspace, random_reachable
from .output import OutputDir
from .resultfile import ResultFile
from .tasks import TaskList

__all__ = ["Execution", "ExperimentResult", "RunOptions", "experiment_targets", "goal_targets", "rerun_row",
           "resumed_note", "rows_match", "summary_line", "wrote_line"]


@dataclass(frozen=True)
class RunOptions:
    """Where the solves of an experiment run and where its rows go.

    backend: "threads" (a C++ thread pool) or "ray"; threads: C++ threads, or a local Ray
    cluster's CPUs (None: all cores); ray_address: an existing Ray cluster; progress: a
    progress bar (None: on a terminal); out_dir: write ``<name>.csv`` and ``<name>.json``
    there; resume: carry on the run that out_dir holds; keep_rows: keep every row in the
    result (False: memory does not grow with the number of solves)."""

    backend: str = "threads"
    threads: int | None = None
    ray_address: str | None = None
    progress: bool | None = None
    out_dir: Any = None
    resume: bool = False
    keep_rows: bool = True

    @classmethod
    def build(cls, options: "RunOptions | None", run: Mapping, where: str) -> "RunOptions":
        """`options` (default: the defaults) with the keywords `run` replacing its fields;
        TypeError naming `where` for a keyword that is not a run option."""
        names = [f.name for f in fields(cls)]
        unknown = [k for k in run if k not in names]
        if unknown:
            raise TypeError(f"{where}() got an unexpected keyword argument {unknown[0]!r} (the run options are "
                            f"{', '.join(names)})")
        return cls(**{**asdict(options or cls()), **run})

    def replace(self, **changes) -> "RunOptions":
        return RunOptions.build(self, changes, "RunOptions.replace")

    def check(self) -> None:
        """ValueError for a backend, thread count or Ray address that the backends refuse, or
        resume without an output directory."""
        check_run_arguments(self.backend, self.threads, self.ray_address)
        if self.out_dir is None and self.resume:
            raise ValueError("resume=True needs out_dir (the directory of the run to carry on)")


@dataclass
class ExperimentResult:
    """Rows (one per task; None with keep_rows=False), a JSON-able summary, the files
    written, wall time [s] (of this call), how many rows were taken from an earlier run
    (resume=True), and the number of solves."""

    name: str
    kind: str
    rows: list[dict] | None
    summary: dict
    paths: dict[str, str] = field(default_factory=dict)
    wall_time: float = 0.0
    resumed: int = 0
    solves: int = 0


class Execution:
    """Solves an experiment's tasks: feeds every row, in task order, to `add` (and keeps
    it if opts.keep_rows); with opts.out_dir, the result files are written as the rows
    come (a resumed run first feeds the rows an earlier run left), and the directory
    stays locked until finish(). `work`: the unit of work of the tasks that name none (by
    default the solver's, :func:`marl_ik_cpp.backends.solve_batch`)."""

    def __init__(self, tasks: TaskList, opts: RunOptions, name: str, kind: str, history: bool = True,
                 work: Callable[..., list] | None = None):
        opts.check()
        if not name or os.sep in name or "\n" in name or name in (".", ".."):
            raise ValueError(f"name must be a file name (no path separator), got {name!r}")
        self.tasks, self.opts, self.name, self.kind, self.history = tasks, opts, name, kind, history
        self.work = work
        self.rows: list[dict] | None = [] if opts.keep_rows else None
        self.resumed = 0
        self.wall = 0.0
        self._out: OutputDir | None = None
        self._file: ResultFile | None = None

    def run(self, add: Callable[[dict], None]) -> None:
        def take(row: dict) -> None:
            add(row)
            if self.rows is not None:
                self.rows.append(row)

        t0 = time.perf_counter()
        opts = self.opts
        kw: dict[str, Any] = {"backend": opts.backend, "threads": opts.threads, "ray_address": opts.ray_address,
                              "progress": opts.progress, "desc": self.name, "history": self.history,
                              "keep_rows": False, "work": self.work, "schema": self.tasks.schema}
        if opts.out_dir is None:
            run_tasks(self.tasks, on_row=lambda i, row: take(row), **kw)
            self.wall = time.perf_counter() - t0
            return
        self._out = OutputDir(opts.out_dir).__enter__()
        try:
            self._out.check(["timings.json"])  # a user's timings.json is refused before anything runs
            self._file = ResultFile(self._out, self.name, self.kind, self.tasks, self.history, opts.resume, take)
            self.resumed = self._file.done
            if self.resumed < len(self.tasks):
                def write(i: int, row: dict) -> None:
                    self._file.append(row)
                    take(row)

                run_tasks(self.tasks.after(self.resumed), on_row=write, **kw)
        except BaseException:
            self.close()
            raise
        self.wall = time.perf_counter() - t0

    def finish(self, result: ExperimentResult) -> ExperimentResult:
        result.rows, result.wall_time, result.resumed, result.solves = (self.rows, self.wall, self.resumed,
                                                                       len(self.tasks))
        if self._file is None:
            return result
        try:
            result.paths = self._file.finish(result.summary)
            out = self._out
            if self.resumed < len(self.tasks) or not out.has_time(self.name):
                extra = {"resumed_rows": self.resumed} if self.resumed else {}
                out.record_time(self.name, self.wall, solves=len(self.tasks), **extra)
        finally:
            self.close()
        return result

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
        if self._out is not None:
            self._out.__exit__()
            self._out = None


# --------------------------------------------------------------------------- targets


def experiment_targets(spec: dict, targets, n: int | None, target_seed: int, default_n_random: int) -> np.ndarray:
    """The targets [m] (N, 3) of a sweep: `targets` (an array (N, 2|3) or a target file), or
    by default the planar workspace (n or 142 points) of a planar arm, else
    ``random_reachable(robot, n or default_n_random, seed=target_seed)``."""
    if targets is None:
        if spec.get("kind") == "planar":
            return planar_workspace(n or 142, length=float(spec.get("length", 1.0)))
        return random_reachable(robot_from_spec(spec), n or default_n_random, seed=target_seed)
    if isinstance(targets, (str, os.PathLike)):
        t = load_targets(targets)
        if t.shape[1] == 7:
            raise ValueError(f"targets: {os.fspath(targets)} holds poses (7 columns); the experiments take positions")
        return t
    t = np.asarray(targets, dtype=float)
    if t.ndim != 2 or t.shape[1] not in (2, 3) or len(t) == 0:
        raise ValueError(f"targets must have shape (N, 2) or (N, 3) with N >= 1, got {t.shape}")
    if t.shape[1] == 2:
        t = np.column_stack([t, np.zeros(len(t))])
    return t


def goal_targets(spec: dict, goals: int, targets, goal_seed: int) -> np.ndarray:
    """The goals [m] of a grid or an ablation: `targets` if given, else
    ``random_reachable(robot, goals, seed=goal_seed)``."""
    if targets is not None:
        return experiment_targets(spec, targets, None, goal_seed, goals)
    if goals < 1:
        raise ValueError(f"goals must be >= 1, got {goals}")
    return random_reachable(robot_from_spec(spec), goals, seed=goal_seed)


# --------------------------------------------------------------------------- re-running one row


def _as_obj(v):
    return parse_value(v) if isinstance(v, str) else v


def rerun_row(row: Mapping) -> dict:
    """Re-solves one row of a solver experiment (from the rows of a result, or read from its
    CSV or JSON) with its robot, config, target and seed; returns the new row."""
    robot = _as_obj(row["robot"])
    config = _as_obj(row["config"])
    target = [float(v) for v in _as_obj(row["target"])]
    seed = int(_as_obj(row["seed"]))
    res = cached_solver(robot, config).solve(np.asarray(target), seed=seed)  # as the backends build it
    out = {k: _as_obj(v) for k, v in row.items() if k not in RESULT_KEYS}
    out.update(result_fields(res))
    return out


def rows_match(a: Mapping, b: Mapping, *, history: bool = True) -> bool:
    """Whether two rows hold the same results (exactly; history too, if both have it)."""
    for k in RESULT_KEYS:
        if k == "history" and (not history or k not in a or k not in b):
            continue
        if _as_obj(a[k]) != _as_obj(b[k]):
            return False
    return True


# --------------------------------------------------------------------------- what the command lines print


def resumed_note(r: ExperimentResult) -> str:
    """" (resumed: k/n rows were done)" for a resumed experiment, else ""."""
    return f" (resumed: {r.resumed}/{r.solves} rows were done)" if r.resumed else ""


def wrote_line(r: ExperimentResult, *, timed: bool = True) -> str:
    """The last line of an experiment command: the files written (and the wall time)."""
    line = f"wrote {r.paths['csv']} and {r.paths['json']}"
    return line + (f"  [{r.wall_time:.1f} s]{resumed_note(r)}" if timed else "")


def summary_line(name: str, s: Mapping) -> str:
    """One line of counts and means of an experiment's summary (:class:`~.stats.Summary`)."""
    return (f"{name}: reached {s['reached']}/{s['n']} within radius, converged {s['converged']}, "
            f"error {fmt(s['error_mm_mean'])} +- {fmt(s['error_mm_sd'])} mm, "
            f"mean episodes {fmt(s['episodes_mean'], '.1f')}")
