"""Where the solves of an experiment run: on local threads or as Ray tasks.

An experiment is a list of :class:`Task` s, each one solve with its own explicit
seed. A solve depends on nothing but (robot, config, target, seed), so the rows
are the same whatever backend, thread count or chunking runs them:

- ``"threads"`` (default): consecutive tasks that share robot, config and unit of
  work and have consecutive seeds are grouped into batches (of max(32, 4 x threads)
  tasks) and handed, one batch after the other, to the unit of work: by default
  ``Solver.solve_many`` (which solves row i with seed + i on a C++ thread pool, the
  GIL released).
- ``"ray"``: the same batches become Ray tasks (one CPU each, the unit of work with
  one thread inside); the results come back as the pickled objects. By default a
  local Ray cluster is started; pass ``ray_address`` (e.g. ``"auto"`` or
  ``"ray://head:10001"``) to use an existing one. Every node needs ``marl_ik_cpp``
  installed.

A unit of work is ``work(robot, config, targets, seed, threads, history)`` returning one
result per target: a ``SolveResult`` (its row fields are :func:`~marl_ik_cpp.rows.result_fields`)
or a dict of result fields. A task names its own (``Task.work``; an experiment with other
solvers) or takes the run's; tasks of one ``Task.unit`` (a sequence) form one batch.

Both backends hand each finished row to an optional ``on_row`` callback, in
task order (a reorder buffer holds rows that finish before an earlier one), as
soon as the row and every earlier one are done: the experiments write their
result files incrementally through it.
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import dataclass, field
from typing import Any, Callable, Hashable, Iterable, Iterator, Sequence

import numpy as np

from ._core import SolveResult, Solver
from .rows import SOLVER_ROWS, RowSchema, result_fields
from .specs import config_from_dict, robot_from_spec

__all__ = [
    "BACKENDS",
    "Task",
    "cached_solver",
    "check_run_arguments",
    "make_progress",
    "make_row",
    "ray_init",
    "ray_shutdown",
    "run_tasks",
    "solve_batch",
]

BACKENDS = ("threads", "ray")

# --------------------------------------------------------------------------- tasks and rows


@dataclass
class Task:
    """One solve: robot spec, config dict, target [m] (3,), its seed, and labels for the row.

    work: the unit of work that solves it (None: the run's, by default :func:`solve_batch`);
    unit: tasks with the same unit (not None) are one unit of work, solved in one call in
    order (a sequence, where target i depends on the targets before it)."""

    robot: dict
    config: dict
    target: Sequence[float]
    seed: int
    labels: dict = field(default_factory=dict)
    work: Callable[..., list] | None = None
    unit: Hashable | None = None


def make_row(task: Task, fields: dict, schema: RowSchema = SOLVER_ROWS) -> dict:
    """The row of a task (:meth:`RowSchema.row`): its labels, the seed, target, robot and
    config, and `fields` (the result fields)."""
    return schema.row(task, fields)


_SOLVERS: dict = {}


def _key(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True)


def cached_solver(robot: dict, config: dict) -> Solver:
    """The Solver of a robot spec and config dict, built once per process (per worker on Ray).
    For solves that keep no experience (``solve``, ``solve_many``), not ``solve_sequence``."""
    key = (_key(robot), _key(config))
    s = _SOLVERS.get(key)
    if s is None:
        if len(_SOLVERS) > 64:
            _SOLVERS.clear()
        s = _SOLVERS[key] = Solver(robot_from_spec(robot), config_from_dict(config))
    return s


def solve_batch(robot: dict, config: dict, targets: list, seed: int, threads: int = 1,
                history: bool = True) -> list[SolveResult]:
    """Solves targets[i] with seed + i; returns one SolveResult per target.

    This is the default unit of work of both backends (a Ray task runs exactly this and
    sends the results back pickled); :func:`result_fields` makes the rows' fields of them.
    `history` is unused (the result carries it; the row takes it or not)."""
    del history
    solver = cached_solver(robot, config)
    return list(solver.solve_many(np.asarray(targets, dtype=float), seed=int(seed), threads=int(threads)))


def _fields(result, history: bool) -> dict:
    """The result fields of one result of a unit of work: a dict is taken as it is, a
    SolveResult goes through :func:`result_fields`."""
    return result if isinstance(result, dict) else result_fields(result, history)


def _same_solver(a: Task, b: Task) -> bool:
    return (a.work is b.work and a.unit == b.unit
            and (a.robot is b.robot or _key(a.robot) == _key(b.robot))
            and (a.config is b.config or _key(a.config) == _key(b.config)))


def _batches(tasks: Iterable[Task], max_size: int) -> Iterator[tuple[int, list[Task]]]:
    """Groups consecutive tasks that share robot, config and unit of work and have consecutive
    seeds into batches of at most max_size (a unit, whatever its size, is one batch); yields
    (index of the batch's first task, its tasks)."""
    batch: list[Task] = []
    start = 0
    for i, t in enumerate(tasks):
        if (batch and (t.unit is not None or len(batch) < max_size) and t.seed == batch[-1].seed + 1
                and _same_solver(t, batch[-1])):
            batch.append(t)
            continue
        if batch:
            yield start, batch
        batch, start = [t], i
    if batch:
        yield start, batch


# --------------------------------------------------------------------------- progress


class _NoProgress:
    """Stands in for a tqdm bar when there is none (disabled, or tqdm not installed)."""

    def update(self, n: int = 1) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        pass


def make_progress(total: int, desc: str, enabled: bool | None):
    """A tqdm bar over `total` solves on stderr; enabled=None shows it only on a TTY. Without
    tqdm (the ``progress`` extra: pip install 'marl_ik_cpp[progress]') there is no bar."""
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        return _NoProgress()
    try:
        from tqdm import tqdm
    except ImportError:
        return _NoProgress()
    return tqdm(total=total, desc=desc, unit="solve", leave=False, dynamic_ncols=True)


# --------------------------------------------------------------------------- backends


class _InOrder:
    """Reorder buffer: collects rows in any order, passes them on in task order.

    put(i, row) stores row i; every row whose predecessors have all arrived goes
    to `callback(i, row)` at once, in index order, and is then kept in `rows` only
    if keep=True. It holds only the rows that wait for an earlier one."""

    def __init__(self, callback: Callable[[int, dict], None] | None, keep: bool = True):
        self.rows: list[dict] | None = [] if keep else None
        self.next = 0
        self._waiting: dict[int, dict] = {}
        self._callback = callback

    def put(self, i: int, row: dict) -> None:
        self._waiting[i] = row
        while self.next in self._waiting:
            row = self._waiting.pop(self.next)
            if self._callback is not None:
                self._callback(self.next, row)
            if self.rows is not None:
                self.rows.append(row)
            self.next += 1


def _work_of(batch: list[Task], default: Callable) -> tuple[Callable, tuple]:
    """The unit of work of a batch and its arguments but threads and history."""
    t0 = batch[0]
    return t0.work or default, (t0.robot, t0.config, [list(t.target) for t in batch], t0.seed)


def _put(sink: _InOrder, start: int, batch: list[Task], results, history: bool, schema: RowSchema) -> None:
    for k, (t, r) in enumerate(zip(batch, results)):
        sink.put(start + k, schema.row(t, _fields(r, history)))


def _run_threads(batches, threads, history, bar, sink: _InOrder, work, schema: RowSchema) -> None:
    for start, batch in batches:
        fn, args = _work_of(batch, work)
        _put(sink, start, batch, fn(*args, threads, history), history, schema)
        bar.update(len(batch))


def _call(work: Callable, robot: dict, config: dict, targets: list, seed: int, threads: int, history: bool) -> list:
    """What a Ray task runs: one batch of a unit of work (itself pickled with its arguments)."""
    return work(robot, config, targets, seed, threads, history)


_RAY_STARTED_HERE = False


def ray_init(address: str | None = None, num_cpus: int | None = None) -> None:
    """Connects to Ray once per process: to `address` if given, else starts a local
    cluster with `num_cpus` CPUs. An already initialised Ray is used as it is."""
    global _RAY_STARTED_HERE
    try:
        import ray
    except ImportError as e:  # pragma: no cover - depends on the extra
        raise RuntimeError("the ray backend needs Ray: pip install 'marl_ik_cpp[ray]'") from e
    if ray.is_initialized():
        return
    import logging

    kwargs: dict = {"logging_level": logging.WARNING, "log_to_driver": True}
    if address:
        ray.init(address=address, **kwargs)
    else:
        ray.init(address="local", num_cpus=num_cpus, include_dashboard=False, **kwargs)
        _RAY_STARTED_HERE = True


def ray_shutdown() -> None:
    """Shuts Ray down if this process started the local cluster (ray_init without address)."""
    global _RAY_STARTED_HERE
    if _RAY_STARTED_HERE:
        import ray

        ray.shutdown()
        _RAY_STARTED_HERE = False


def _run_ray(batches, address, num_cpus, history, bar, sink: _InOrder, work, schema: RowSchema) -> None:
    import ray

    ray_init(address, num_cpus)
    remote = ray.remote(num_cpus=1, max_retries=2)(_call)
    # a bounded number of batches in flight: the driver's memory does not grow with the tasks
    window = max(4, 4 * int(ray.cluster_resources().get("CPU", 1)))
    pending: dict = {}
    todo = iter(batches)
    try:
        while True:
            for start, batch in todo:
                fn, args = _work_of(batch, work)
                pending[remote.remote(fn, *args, 1, history)] = (start, batch)
                if len(pending) >= window:
                    break
            if not pending:
                break
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                start, batch = pending.pop(ref)
                _put(sink, start, batch, ray.get(ref), history, schema)
                bar.update(len(batch))
    except BaseException:  # Ctrl-C or a failed task: drop the tasks not yet done
        for ref in pending:
            try:
                ray.cancel(ref, force=True)
            except Exception:  # noqa: BLE001 - best effort; the task may have finished
                pass
        raise


def check_run_arguments(backend: str, threads: int | None, ray_address: str | None) -> None:
    """Raises ValueError for a backend, thread count or Ray address that run_tasks refuses."""
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
    if threads is not None and threads < 1:
        raise ValueError(f"threads must be >= 1, got {threads}")
    if ray_address and backend != "ray":
        raise ValueError("ray_address is only used with backend='ray'")


def run_tasks(
    tasks: Sequence[Task],
    *,
    backend: str = "threads",
    threads: int | None = None,
    ray_address: str | None = None,
    progress: bool | None = None,
    desc: str = "solving",
    batch_size: int | None = None,
    history: bool = True,
    on_row: Callable[[int, dict], None] | None = None,
    keep_rows: bool = True,
    work: Callable[..., list] | None = None,
    schema: RowSchema = SOLVER_ROWS,
) -> list[dict] | None:
    """Solves every task; returns, in task order, a row per task (``schema.row``):
    its labels, the seed, target, robot and config, and the result fields.

    threads: C++ threads for the thread backend (None: all cores); for a local
    Ray cluster, its CPU count. The rows do not depend on backend, threads or
    batch_size. history=False leaves the per-episode history out of the rows.

    on_row(i, row), if given, receives each row in task order as soon as it and
    every earlier row are done (the thread backend solves batches of
    `batch_size` tasks one after the other; Ray batches may finish in any order).
    An exception (e.g. KeyboardInterrupt) stops the run; the rows passed to
    on_row before it are complete.

    keep_rows=False returns None instead of the rows: with on_row, the memory of a
    run then does not grow with the number of tasks (`tasks` may be a lazy sequence).

    work(robot, config, targets, seed, threads, history) -> one result per target is
    the unit of work of the tasks that name none (default :func:`solve_batch`); an
    experiment that runs other solvers passes its own or gives its tasks theirs
    (module-level functions or partials of them, for Ray). schema: the rows' layout.
    """
    check_run_arguments(backend, threads, ray_address)
    n_threads = threads or os.cpu_count() or 1
    if batch_size is None:  # small enough that rows land on disk as the run goes, big enough to keep threads busy
        batch_size = max(32, 4 * n_threads) if backend == "threads" else 8
    batches = _batches(tasks, max(1, batch_size))
    sink = _InOrder(on_row, keep_rows)
    with make_progress(len(tasks), desc, progress) as bar:
        if backend == "threads":
            _run_threads(batches, n_threads, history, bar, sink, work or solve_batch, schema)
        else:
            _run_ray(batches, ray_address, threads, history, bar, sink, work or solve_batch, schema)
    return sink.rows
