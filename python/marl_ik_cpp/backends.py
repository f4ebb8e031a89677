"""Where the solves of an experiment run: on local threads or as Ray tasks.

An experiment is a list of :class:`Task` s, each one solve with its own explicit
seed. A solve depends on nothing but (robot, config, target, seed), so the rows
are the same whatever backend, thread count or chunking runs them:

- ``"threads"`` (default): consecutive tasks that share robot and config and have
  consecutive seeds are grouped into batches (of max(32, 4 x threads) tasks)
  and handed, one batch after the other, to ``Solver.solve_many`` (which solves
  row i with seed + i on a C++ thread pool, the GIL released).
- ``"ray"``: the same batches become Ray tasks (one CPU each, ``solve_many``
  with one thread inside). By default a local Ray cluster is started; pass
  ``ray_address`` (e.g. ``"auto"`` or ``"ray://head:10001"``) to use an existing
  one. Every node needs ``marl_ik_cpp`` installed.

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
from typing import Any, Callable, Iterable, Iterator, Sequence

import numpy as np

from ._core import Robot, RobotSpec, SolveResult, Solver, SolverConfig

__all__ = [
    "BACKENDS",
    "RESULT_FIELDS",
    "Task",
    "check_run_arguments",
    "config_dict",
    "config_from_dict",
    "make_progress",
    "make_row",
    "robot_from_spec",
    "robot_spec",
    "run_tasks",
    "solve_batch",
]

BACKENDS = ("threads", "ray")

# --------------------------------------------------------------------------- robots, configs


def robot_spec(robot: str | dict, *, base_link: str | None = None, tip_link: str | None = None,
               n_joints: int | None = None, length: float | None = None, locked: Sequence[str] = ()) -> dict:
    """A plain, JSON-able description of a robot, from which :func:`robot_from_spec` rebuilds it.

    The core's robot spec (``robot_spec.hpp``), the same as ``marl_ik --robot``:
    a string ``"planar"`` (6 joints, 1 m), ``"planar:N"`` or ``"planar:N:LENGTH"``
    (or ``n_joints`` / ``length``), ``"baxter"`` (the shipped left arm), or the path
    of a URDF file (then ``base_link`` and ``tip_link`` are needed); ``locked``
    joints are held at rest besides the robot's own. A URDF spec records the file's
    content fingerprint, so a file changed since is refused when rebuilt. A spec
    dict is returned in its canonical form (pinned, if it was not).
    """
    if isinstance(robot, Robot):
        raise TypeError("pass a robot spec (a string or dict, see robot_spec), not a Robot: rows must "
                        "record how to rebuild the robot")
    if isinstance(robot, dict):
        if base_link or tip_link or n_joints is not None or length is not None or locked:
            raise ValueError("robot_spec: a spec dict takes no base_link, tip_link, n_joints, length or locked")
        spec = RobotSpec.from_json(json.dumps(robot))
    elif isinstance(robot, (str, os.PathLike)) and os.fspath(robot):
        spec = RobotSpec.parse(os.fspath(robot), base_link=base_link, tip_link=tip_link, n_joints=n_joints,
                               length=length, locked=list(locked))
    else:
        raise ValueError(f"robot must be 'planar[:N[:LENGTH]]', 'baxter' or a URDF path, got {robot!r}")
    return json.loads(spec.pinned().to_json())


def robot_from_spec(spec: dict) -> Robot:
    """The robot a :func:`robot_spec` dict describes (ValueError if its URDF file changed since)."""
    return RobotSpec.from_json(json.dumps(spec)).build()


def config_from_dict(d: dict) -> SolverConfig:
    """The SolverConfig of a ``SolverConfig.to_dict()`` dict (enum fields may be names): every
    field is set first, then the whole config is validated once."""
    return SolverConfig.from_dict(dict(d))


def config_dict(config: SolverConfig) -> dict:
    """config.to_dict() with JSON types only (tuples as lists), as rows store it."""
    return json.loads(json.dumps(config.to_dict()))


def _key(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True)


# --------------------------------------------------------------------------- tasks and rows


@dataclass
class Task:
    """One solve: robot spec, config dict, target [m] (3,), its seed, and labels for the row."""

    robot: dict
    config: dict
    target: Sequence[float]
    seed: int
    labels: dict = field(default_factory=dict)


def _num(v) -> float | int:
    """A float, or an int when it is integral (rewards are whole levels): shorter JSON, equal value."""
    f = float(v)
    return int(f) if f.is_integer() and abs(f) < 2**53 else f


#: The result fields of a row, in the order :func:`result_fields` gives them
#: ("history" follows them when the row has it).
RESULT_FIELDS = ("status", "reached", "converged", "error", "episodes", "actions", "fk_evaluations", "goal_hits",
                 "accumulated_abs_reward", "joint_travel", "stages", "q", "position")


def _float(v) -> float:
    """A float of the core's JSON, where null stands for a non-finite number."""
    return float("nan") if v is None else float(v)


def result_fields(res: SolveResult, history: bool = True) -> dict:
    """The plain-value fields of a row, from the core's JSON of the result
    (``SolveResult.to_json``); the per-episode history too unless history=False
    (its lists of the core's JSON but "attempt")."""
    d = json.loads(res.to_json(history=True))
    h = d["history"]
    hist = {
        "accumulated_reward": [_num(v) for v in h["accumulated_reward"]],
        "best_reward": [_num(v) for v in h["best_reward"]],
        "steps": [int(v) for v in h["steps"]],
        "epsilon": [_float(v) for v in h["epsilon"]],
        "reached_goal": [bool(v) for v in h["reached_goal"]],
    }
    out = {
        "status": d["status"],
        "reached": bool(d["reached"]),
        "converged": d["status"] == "converged",
        "error": _float(d["error"]),
        "episodes": int(d["episodes"]),
        "actions": int(d["actions"]),
        "fk_evaluations": int(d["fk_evaluations"]),
        "goal_hits": int(d["goal_hits"]),
        "accumulated_abs_reward": float(sum(abs(v) for v in hist["accumulated_reward"])),
        "joint_travel": _float(d["joint_travel"]),
        "stages": int(d["stages"]),
        "q": [_float(v) for v in d["q"]],
        "position": [_float(v) for v in d["position"]],
    }
    if history:
        out["history"] = hist
    return out


_SOLVERS: dict = {}


def _solver(robot: dict, config: dict) -> Solver:
    key = (_key(robot), _key(config))
    s = _SOLVERS.get(key)
    if s is None:
        if len(_SOLVERS) > 64:
            _SOLVERS.clear()
        s = _SOLVERS[key] = Solver(robot_from_spec(robot), config_from_dict(config))
    return s


def make_row(task: Task, fields: dict) -> dict:
    """The row of a task: its labels, the seed, target, robot and config, then `fields`
    (the result fields, as :func:`result_fields` returns them)."""
    row = dict(task.labels)
    row.update({"seed": int(task.seed), "target": [float(v) for v in task.target], "robot": task.robot,
                "config": task.config})
    row.update(fields)
    return row


def solve_batch(robot: dict, config: dict, targets: list, seed: int, threads: int = 1,
                history: bool = True) -> list[dict]:
    """Solves targets[i] with seed + i; returns one result-field dict per target.

    This is the unit of work of both backends (a Ray task runs exactly this)."""
    solver = _solver(robot, config)
    results = solver.solve_many(np.asarray(targets, dtype=float), seed=int(seed), threads=int(threads))
    return [result_fields(r, history) for r in results]


def _same_solver(a: Task, b: Task) -> bool:
    return ((a.robot is b.robot or _key(a.robot) == _key(b.robot))
            and (a.config is b.config or _key(a.config) == _key(b.config)))


def _batches(tasks: Iterable[Task], max_size: int) -> Iterator[tuple[int, list[Task]]]:
    """Groups consecutive tasks that share robot and config and have consecutive seeds into
    batches of at most max_size; yields (index of the batch's first task, its tasks)."""
    batch: list[Task] = []
    start = 0
    for i, t in enumerate(tasks):
        if batch and len(batch) < max_size and t.seed == batch[-1].seed + 1 and _same_solver(t, batch[-1]):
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


def _run_threads(batches, threads, history, bar, sink: _InOrder, work=solve_batch) -> None:
    for start, batch in batches:
        t0 = batch[0]
        fields = work(t0.robot, t0.config, [list(t.target) for t in batch], t0.seed, threads, history)
        for k, (t, f) in enumerate(zip(batch, fields)):
            sink.put(start + k, make_row(t, f))
        bar.update(len(batch))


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


def _run_ray(batches, address, num_cpus, history, bar, sink: _InOrder, work=solve_batch) -> None:
    import ray

    ray_init(address, num_cpus)
    remote = ray.remote(num_cpus=1, max_retries=2)(work)
    # a bounded number of batches in flight: the driver's memory does not grow with the tasks
    window = max(4, 4 * int(ray.cluster_resources().get("CPU", 1)))
    pending: dict = {}
    todo = iter(batches)
    try:
        while True:
            for start, batch in todo:
                t0 = batch[0]
                ref = remote.remote(t0.robot, t0.config, [list(t.target) for t in batch], t0.seed, 1, history)
                pending[ref] = (start, batch)
                if len(pending) >= window:
                    break
            if not pending:
                break
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                start, batch = pending.pop(ref)
                for k, (t, f) in enumerate(zip(batch, ray.get(ref))):
                    sink.put(start + k, make_row(t, f))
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
    work: Callable[..., list[dict]] | None = None,
) -> list[dict] | None:
    """Solves every task; returns, in task order, a row per task (:func:`make_row`):
    its labels, the seed, robot, config and target, then the result fields.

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

    work(robot, config, targets, seed, threads, history) -> one result-field dict per
    target is the unit of work of a batch (default :func:`solve_batch`); an experiment
    that runs other solvers passes its own (a module-level function, for Ray).
    """
    check_run_arguments(backend, threads, ray_address)
    n_threads = threads or os.cpu_count() or 1
    if batch_size is None:  # small enough that rows land on disk as the run goes, big enough to keep threads busy
        batch_size = max(32, 4 * n_threads) if backend == "threads" else 8
    batches = _batches(tasks, max(1, batch_size))
    sink = _InOrder(on_row, keep_rows)
    with make_progress(len(tasks), desc, progress) as bar:
        if backend == "threads":
            _run_threads(batches, n_threads, history, bar, sink, work or solve_batch)
        else:
            _run_ray(batches, ray_address, threads, history, bar, sink, work or solve_batch)
    return sink.rows
