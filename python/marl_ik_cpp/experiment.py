"""The paper's experiments, thin over the C++ solver.

Each function returns a result object and, given ``out_dir``, writes
``<out_dir>/<name>.csv`` and ``<out_dir>/<name>.json`` with one row per
(target, run). A row holds the robot spec, the full config dict, the target and
the seed, so :func:`rerun_row` can re-solve any row alone and get it back
exactly.

Seeds. Every solve has an explicit seed::

    seed(run r, target i) = seed + r * SEED_STRIDE + i        (SEED_STRIDE = 1_000_000)

It depends on neither the backend nor the batching, so the thread and the Ray
backends give identical rows. The grid cells and the ablation variants share
these seeds (common random numbers), so they differ only by their config.

- :func:`model_selection`: Table 1, the T x alpha grid on 20 random goals.
- :func:`workspace_sweep`: the 142 planar workspace points, 150 Baxter targets,
  or any target file.
- :func:`repeatability`: the same targets over 5 seeds.
- :func:`ablation`: with and without the reward-guided mechanism (Table 2).

Files, written as the run goes. The CSV gets each row as soon as it and every
earlier row are done (a reorder buffer keeps the file in task order whatever
order the backend finishes them in), flushed at once and fsync'ed at least once
a second, so that a crash or Ctrl-C loses only the solves in progress. The
per-episode histories, which the CSV leaves out, go the same way to a journal,
``<name>.partial.jsonl``, whose first line identifies the experiment (kind,
version, number of solves, a fingerprint of every task's labels, seed, target,
robot and config). The JSON (with the summary) is written at the end, and the
journal removed. With ``resume=True`` an experiment reads what an earlier,
interrupted run left in ``out_dir``, checks that it belongs to this experiment
(else :class:`ResumeMismatch`, a ValueError), drops a truncated last line,
solves only the rest and appends: the final files are byte-identical to an
uninterrupted run's.

Test hook: the environment variable ``MARL_IK_FAIL_AFTER_ROWS=N`` makes the
process kill itself with SIGKILL (a crash, no clean-up) once N rows of a result
file have been written and fsync'ed by it. It exists only for the tests of
resuming (tests/python/test_resume.py).

Statistics: "reached" is error <= target_radius (the closest pose the solve
found is within the radius); "converged" is the solver's status (a greedy
episode reached the goal). Errors are in mm; means and standard deviations
(sample, ddof = 1) of the error are over the reached rows, as the paper reports
its accuracy of the reached points. Episodes are averaged over converged rows.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
import signal
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from . import __version__
from ._core import SolverConfig
from .backends import (
    RESULT_FIELDS,
    Task,
    check_run_arguments,
    config_dict,
    config_from_dict,
    make_row,
    result_fields,
    robot_from_spec,
    robot_spec,
    run_tasks,
)
from .targets import load_targets, planar_workspace, random_reachable

__all__ = [
    "AblationResult",
    "ExperimentResult",
    "ModelSelectionResult",
    "PAPER_ALPHAS",
    "PAPER_TILINGS",
    "RepeatabilityResult",
    "ResumeMismatch",
    "SEED_STRIDE",
    "SweepResult",
    "ablation",
    "default_config",
    "load_experiment",
    "model_selection",
    "read_rows",
    "repeatability",
    "rerun_row",
    "row_seed",
    "rows_match",
    "summarize",
    "workspace_sweep",
]

SEED_STRIDE = 1_000_000
PAPER_TILINGS = (2, 4, 8, 16, 32)
PAPER_ALPHAS = (0.25, 0.16, 0.08, 0.05, 0.025)

#: Row fields that a re-run must reproduce exactly.
RESULT_KEYS = ("status", "reached", "converged", "error", "episodes", "actions", "fk_evaluations",
               "goal_hits", "accumulated_abs_reward", "q", "position", "history")
#: CSV column order (labels first); other label columns go after "experiment".
_CSV_FIRST = ("experiment",)
_CSV_LAST = ("run", "target_index", "seed", "target", "status", "reached", "converged", "error",
             "episodes", "actions", "fk_evaluations", "goal_hits", "accumulated_abs_reward", "q",
             "position", "robot", "config")


def row_seed(seed: int, run: int, index: int) -> int:
    """The seed of target `index` in run `run`: seed + run * SEED_STRIDE + index."""
    if index >= SEED_STRIDE:
        raise ValueError(f"at most {SEED_STRIDE} targets per run, got index {index}")
    return int(seed) + int(run) * SEED_STRIDE + int(index)


def default_config(spec: dict) -> SolverConfig:
    """The paper's preset for a robot spec: paper_baxter for the Baxter, for_robot for a
    continuum arm, else paper_planar."""
    if spec.get("kind") == "continuum":
        return SolverConfig.for_robot(robot_from_spec(spec))
    return SolverConfig.paper_baxter() if spec.get("kind") == "baxter_left_arm" else SolverConfig.paper_planar()


# --------------------------------------------------------------------------- results


@dataclass
class ExperimentResult:
    """Rows (one per (target, run)), a JSON-able summary, the files written, wall time [s]
    (of this call), and how many rows were taken from an earlier run (resume=True)."""

    name: str
    kind: str
    rows: list[dict]
    summary: dict
    paths: dict[str, str] = field(default_factory=dict)
    wall_time: float = 0.0
    resumed: int = 0


@dataclass
class ModelSelectionResult(ExperimentResult):
    """Table 1: one entry per (tilings, alpha) cell and the best cell."""

    cells: list[dict] = field(default_factory=list)
    best: dict = field(default_factory=dict)


@dataclass
class SweepResult(ExperimentResult):
    """One run over a target set."""

    targets: np.ndarray | None = None


@dataclass
class RepeatabilityResult(ExperimentResult):
    """The same targets over several seeds: per-target reached counts."""

    per_target: list[dict] = field(default_factory=list)
    per_run: list[dict] = field(default_factory=list)


@dataclass
class AblationResult(ExperimentResult):
    """Table 2: one summary per variant (e.g. with and without the reward-guided mechanism)."""

    variants: dict[str, dict] = field(default_factory=dict)


# --------------------------------------------------------------------------- statistics


def _mean_sd(values) -> tuple[float | None, float | None]:
    v = np.asarray(list(values), dtype=float)
    if v.size == 0:
        return None, None
    return float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else 0.0


def summarize(rows: Sequence[Mapping]) -> dict:
    """Counts and means of a set of rows (see the module docstring for the definitions)."""
    n = len(rows)
    reached = [r for r in rows if r["reached"]]
    converged = [r for r in rows if r["converged"]]
    err_mean, err_sd = _mean_sd(1000.0 * r["error"] for r in reached)
    all_mean, all_sd = _mean_sd(1000.0 * r["error"] for r in rows)
    ep_mean, ep_sd = _mean_sd(r["episodes"] for r in converged)
    return {
        "n": n,
        "reached": len(reached),
        "converged": len(converged),
        "statuses": {s: sum(r["status"] == s for r in rows) for s in ("converged", "reached", "not_reached",
                                                                       "diverged")},
        "error_mm_mean": err_mean,
        "error_mm_sd": err_sd,
        "error_mm_mean_all": all_mean,
        "error_mm_sd_all": all_sd,
        "error_mm_max_reached": max((1000.0 * r["error"] for r in reached), default=None),
        "episodes_mean": ep_mean,
        "episodes_sd": ep_sd,
        "episodes_mean_all": float(np.mean([r["episodes"] for r in rows])) if rows else None,
        "actions_mean": float(np.mean([r["actions"] for r in rows])) if rows else None,
        "accumulated_abs_reward_mean": float(np.mean([r["accumulated_abs_reward"] for r in rows])) if rows else None,
    }


def _first_goal_episode(row: Mapping) -> int | None:
    """1-based episode in which the goal was first reached, or None (0 if the rest pose is inside)."""
    if "history" not in row:
        raise ValueError("budget_curve needs rows with their history")
    hits = row["history"]["reached_goal"]
    for k, hit in enumerate(hits):
        if hit:
            return k + 1
    return 0 if row["reached"] and not hits else None


def budget_curve(rows: Sequence[Mapping], budgets: Sequence[int]) -> dict:
    """Goals converged / reached within each episode budget.

    A solve with a smaller episode budget is the same solve cut short (same
    seed, same random stream), so these counts are exactly what runs with
    ``episodes = B`` would give."""
    conv, reach = [], []
    for b in budgets:
        conv.append(sum(1 for r in rows if r["converged"] and r["episodes"] <= b))
        reach.append(sum(1 for r in rows if (e := _first_goal_episode(r)) is not None and e <= b))
    return {"budgets": list(budgets), "converged": conv, "reached_goal": reach}


# --------------------------------------------------------------------------- files


def _csv_value(v: Any) -> str:
    if isinstance(v, str):
        return v
    return json.dumps(v, separators=(",", ":"), sort_keys=isinstance(v, dict))


def _parse_value(s: str) -> Any:
    try:
        return json.loads(s)
    except (json.JSONDecodeError, TypeError):
        return s


def _columns(rows: Sequence[Mapping]) -> list[str]:
    keys: list[str] = []
    for r in rows:
        for k in r:
            if k not in keys and k != "history":
                keys.append(k)
    middle = [k for k in keys if k not in _CSV_FIRST and k not in _CSV_LAST]
    return [k for k in _CSV_FIRST if k in keys] + middle + [k for k in _CSV_LAST if k in keys]


#: The journal beside a result CSV while its experiment runs: a header line (experiment,
#: kind, version, number of tasks, fingerprint of every task), then one line per row
#: written (its index, seed and per-episode history). Removed once the JSON is written.
JOURNAL_SUFFIX = ".partial.jsonl"
#: Test hook (see the module docstring): SIGKILL after this many rows of a file.
FAIL_AFTER_ENV = "MARL_IK_FAIL_AFTER_ROWS"
#: The result files are fsync'ed at least this often [s] while rows come in (and at the end).
FSYNC_SECONDS = 1.0


class ResumeMismatch(ValueError):
    """resume=True found result files in out_dir that belong to another experiment."""


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:  # pragma: no cover - e.g. Windows
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(fd)


def _replace_atomically(path: Path, write) -> None:
    """Writes `path` through write(f) into a temporary file, fsyncs it, renames it over `path`."""
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", newline="") as f:
        write(f)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    _fsync_dir(path.parent)


def _complete_lines(path: Path) -> str:
    """The text of `path` up to its last newline (a truncated last line is left out)."""
    with open(path, newline="", errors="surrogateescape") as f:  # newline="": a lone "\r" is no line end
        text = f.read()
    return text[: text.rfind("\n") + 1]


def _short(v: Any, width: int = 60) -> str:
    t = v if isinstance(v, str) else json.dumps(v)
    return t if len(t) <= width else t[: width - 3] + "..."


class _ResultFile:
    """The CSV (and journal) of one experiment, written row by row.

    Opened fresh, it deletes the experiment's old files and writes the headers.
    Opened with resume=True, it keeps the rows an earlier run left (as
    `self.rows`) after checking them against the tasks, and rewrites both files
    to hold exactly those rows; append() then adds the next row."""

    def __init__(self, out_dir, name: str, kind: str, tasks: Sequence[Task], history: bool, resume: bool):
        self.dir = Path(out_dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.name, self.kind = name, kind
        self.csv_path = self.dir / f"{name}.csv"
        self.json_path = self.dir / f"{name}.json"
        self.journal_path = self.dir / f"{name}{JOURNAL_SUFFIX}"
        self.tasks = tasks
        self.history = history
        self.columns = _columns([make_row(t, dict.fromkeys(RESULT_FIELDS)) for t in tasks])
        self._ident = [c for c in self.columns if c not in RESULT_FIELDS]
        self._cells = [[_csv_value(v) for v in self._identity(t)] for t in tasks]
        digest = hashlib.sha256(json.dumps([kind, self.columns, self._cells]).encode("utf-8", "surrogateescape"))
        self.header = {"experiment": name, "kind": kind, "marl_ik_cpp": __version__, "tasks": len(tasks),
                       "fingerprint": digest.hexdigest()}
        self.rows: list[dict] = self._recover() if resume else []
        if len(self.rows) < len(tasks):
            self.json_path.unlink(missing_ok=True)  # a JSON file means: the experiment is complete
        # the journal first: a CSV row always has its journal line
        _replace_atomically(self.journal_path, lambda f: f.writelines(
            [json.dumps(self.header, separators=(",", ":")) + "\n"]
            + [self._journal_line(i, r) for i, r in enumerate(self.rows)]))
        _replace_atomically(self.csv_path, lambda f: self._write_csv(f, self.rows))
        self._journal = open(self.journal_path, "a")
        self._csv = open(self.csv_path, "a", newline="")
        self._writer = csv.writer(self._csv)
        self._synced = time.monotonic()
        self._written = 0
        self._fail_after = int(os.environ.get(FAIL_AFTER_ENV) or 0)

    def _identity(self, task: Task) -> list:
        row = make_row(task, {})
        return [row.get(c, "") for c in self._ident]

    # -- writing

    def _write_csv(self, f, rows) -> None:
        w = csv.writer(f)
        w.writerow(self.columns)
        for r in rows:
            w.writerow([_csv_value(r.get(c, "")) for c in self.columns])

    def _journal_line(self, i: int, row: Mapping) -> str:
        rec = {"index": i, "seed": row["seed"]}
        if self.history:
            rec["history"] = row["history"]
        return json.dumps(rec, separators=(",", ":")) + "\n"

    def append(self, row: dict) -> None:
        """Writes the next row (the one of task len(self.rows)) and flushes it."""
        self._journal.write(self._journal_line(len(self.rows), row))
        self._journal.flush()
        self._writer.writerow([_csv_value(row.get(c, "")) for c in self.columns])
        self._csv.flush()
        self.rows.append(row)
        self._written += 1
        if time.monotonic() - self._synced >= FSYNC_SECONDS:
            self.sync()
        if self._fail_after and self._written >= self._fail_after:  # the test hook: crash right here
            self.sync()
            os.kill(os.getpid(), getattr(signal, "SIGKILL", signal.SIGTERM))
            time.sleep(10)  # pragma: no cover - the signal ends the process

    def sync(self) -> None:
        for f in (self._journal, self._csv):
            if not f.closed:
                f.flush()
                os.fsync(f.fileno())
        self._synced = time.monotonic()

    def close(self) -> None:
        try:
            self.sync()
        finally:
            self._journal.close()
            self._csv.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- resuming

    def _refuse(self, what: str) -> ResumeMismatch:
        return ResumeMismatch(f"cannot resume: {self.csv_path} holds the results of a different experiment: "
                              f"{what}. Run without resume to start over, or write to another directory")

    def _check_identity(self, k: int, cells: dict) -> None:
        for c, expected, want in zip(self._ident, self._cells[k], self._identity(self.tasks[k])):
            if cells[c] == expected:
                continue
            labels = ", ".join(f"{key} {v}" for key, v in self.tasks[k].labels.items() if key != "experiment")
            where = f"row {k + 1}" + (f" ({labels})" if labels else "")
            got = _parse_value(cells[c])
            if isinstance(got, dict) and isinstance(want, dict):
                keys = sorted(set(got) | set(want), key=str)
                diffs = [f"{key}: {_short(got.get(key, '(none)'), 30)} in the file, "
                         f"{_short(want.get(key, '(none)'), 30)} now" for key in keys
                         if got.get(key, None) != want.get(key, None)]
                raise self._refuse(f"{where} has another {c} ({'; '.join(diffs[:4])})")
            raise self._refuse(f"{where} has {c} {_short(cells[c])}, this experiment {_short(expected)}")

    def _check_header(self, found: Mapping, source: str) -> None:
        """The journal's header (or a complete JSON's) against this experiment's."""
        if found.get("kind") != self.kind:
            raise self._refuse(f"{source} is of a {found.get('kind')} experiment, this is a {self.kind}")
        if found.get("marl_ik_cpp") != __version__:
            raise self._refuse(f"{source} was written by marl_ik_cpp {found.get('marl_ik_cpp')}, this is "
                               f"{__version__} (its results may differ)")
        if found.get("tasks") != len(self.tasks):
            raise self._refuse(f"{source} is of a run of {found.get('tasks')} solves, this experiment has "
                               f"{len(self.tasks)}")
        if "fingerprint" in found and found["fingerprint"] != self.header["fingerprint"]:
            raise self._refuse(f"the rows written match, but the solves still to do differ ({source} has "
                               "another fingerprint of the targets, seeds and configs)")

    def _recover(self) -> list[dict]:
        if not self.csv_path.is_file():
            return []
        records = list(csv.reader(io.StringIO(_complete_lines(self.csv_path), newline="")))
        if len(records) < 2:  # no row yet (at most the header)
            return []
        header, body = records[0], records[1:]
        if header != self.columns:
            raise self._refuse(f"its columns are {','.join(header)}, this experiment writes "
                               f"{','.join(self.columns)}")
        rows: list[dict] = []
        for k, rec in enumerate(body):
            if len(rec) != len(self.columns):
                break  # a damaged line: it and everything after are redone
            if k >= len(self.tasks):
                raise self._refuse(f"it holds {len(body)} rows, this experiment has {len(self.tasks)}")
            cells = dict(zip(self.columns, rec))
            self._check_identity(k, cells)
            try:
                fields = {c: cells[c] if c == "status" else json.loads(cells[c]) for c in RESULT_FIELDS}
            except json.JSONDecodeError:
                break
            row = make_row(self.tasks[k], fields)
            if [_csv_value(row.get(c, "")) for c in self.columns] != rec:
                break  # would not be written back the same
            rows.append(row)
        extra = self._recover_journal(rows)
        if extra is None:
            extra = self._recover_json(rows)
        if extra is None:
            raise self._refuse(f"it has rows, but neither {self.journal_path.name} nor {self.json_path.name} "
                               "is beside it to check them against")
        rows = rows[: len(extra)]
        if self.history:
            for row, h in zip(rows, extra):
                row["history"] = h
        return rows  # the rows after them in the file (a truncated or unreadable tail) are solved again

    def _recover_journal(self, rows: list[dict]) -> list | None:
        """One entry (the history, or None) per row that the journal confirms; None without a journal."""
        if not self.journal_path.is_file():
            return None
        lines = _complete_lines(self.journal_path).split("\n")[:-1]
        try:
            head = json.loads(lines[0]) if lines else None
        except json.JSONDecodeError:
            head = None
        if not isinstance(head, dict):
            return None if self.json_path.is_file() else []
        self._check_header(head, self.journal_path.name)
        out: list = []
        for j, line in enumerate(lines[1: len(rows) + 1]):
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                break
            if not isinstance(rec, dict) or rec.get("index") != j or rec.get("seed") != rows[j]["seed"]:
                break
            if self.history and not isinstance(rec.get("history"), dict):
                break
            out.append(rec.get("history"))
        return out

    def _recover_json(self, rows: list[dict]) -> list | None:
        """The same from a complete JSON file (the journal is removed once it is written)."""
        if not self.json_path.is_file():
            return None
        try:
            doc = json.loads(self.json_path.read_text())
            json_rows = doc["rows"]
            self._check_header({**doc, "tasks": len(json_rows)}, self.json_path.name)
        except (json.JSONDecodeError, UnicodeDecodeError, KeyError, TypeError):
            return None
        out: list = []
        for row, jr in zip(rows, json_rows):
            if not isinstance(jr, dict) or (self.history and "history" not in jr):
                break
            if {k: v for k, v in jr.items() if k != "history"} != row:
                break
            out.append(jr.get("history"))
        return out


def _write(out_dir, name: str, kind: str, rows: list[dict], summary: dict) -> dict[str, str]:
    """Writes <name>.json (atomically; the CSV was written row by row) and removes the
    journal, whose histories the JSON now holds."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    csv_path, json_path = out / f"{name}.csv", out / f"{name}.json"
    doc = {"experiment": name, "kind": kind, "marl_ik_cpp": __version__, "summary": summary, "rows": rows}
    _replace_atomically(json_path, lambda f: json.dump(doc, f, separators=(",", ":")))
    (out / f"{name}{JOURNAL_SUFFIX}").unlink(missing_ok=True)
    return {"csv": str(csv_path), "json": str(json_path)}


def record_time(out_dir, name: str, seconds: float, **extra) -> None:
    """Adds the wall time of `name` to <out_dir>/timings.json (kept apart from the
    rows, so the result files are identical between runs and backends)."""
    path = Path(out_dir) / "timings.json"
    data = json.loads(path.read_text()) if path.is_file() else {}
    data[name] = {"wall_s": round(float(seconds), 3), **extra}
    _replace_atomically(path, lambda f: f.write(json.dumps(data, indent=1, sort_keys=True)))


def _has_time(out_dir, name: str) -> bool:
    path = Path(out_dir) / "timings.json"
    try:
        return name in json.loads(path.read_text())
    except (OSError, ValueError):
        return False


def read_rows(path) -> list[dict]:
    """The rows of a result file written by an experiment (.csv or .json)."""
    p = Path(path)
    if p.suffix == ".json":
        return json.loads(p.read_text())["rows"]
    with open(p, newline="") as f:
        return [{k: _parse_value(v) for k, v in r.items()} for r in csv.DictReader(f)]


def load_experiment(path) -> dict:
    """A result JSON file: {"experiment", "kind", "marl_ik_cpp", "summary", "rows"}."""
    return json.loads(Path(path).read_text())


# --------------------------------------------------------------------------- re-running


def _as_obj(v):
    return _parse_value(v) if isinstance(v, str) else v


def rerun_row(row: Mapping) -> dict:
    """Re-solves one row (from the rows of a result, or read from its CSV or JSON)
    with its robot, config, target and seed; returns the new row."""
    robot = _as_obj(row["robot"])
    config = _as_obj(row["config"])
    target = [float(v) for v in _as_obj(row["target"])]
    seed = int(_as_obj(row["seed"]))
    from .backends import _solver  # the same cached construction the backends use

    res = _solver(robot, config).solve(np.asarray(target), seed=seed)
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


# --------------------------------------------------------------------------- helpers


@dataclass
class _Run:
    backend: str = "threads"
    threads: int | None = None
    ray_address: str | None = None
    progress: bool | None = None
    out_dir: Any = None
    resume: bool = False


def _targets_for(spec: dict, targets, n: int | None, target_seed: int, default_n_random: int) -> np.ndarray:
    if targets is None:
        if spec.get("kind") == "planar":
            return planar_workspace(n or 142, length=float(spec.get("length", 1.0)))
        return random_reachable(robot_from_spec(spec), n or default_n_random, seed=target_seed)
    if isinstance(targets, (str, os.PathLike)):
        return load_targets(targets)
    t = np.asarray(targets, dtype=float)
    if t.ndim != 2 or t.shape[1] not in (2, 3) or len(t) == 0:
        raise ValueError(f"targets must have shape (N, 2) or (N, 3) with N >= 1, got {t.shape}")
    if t.shape[1] == 2:
        t = np.column_stack([t, np.zeros(len(t))])
    return t


def _goals(spec: dict, goals: int, targets, goal_seed: int) -> np.ndarray:
    if targets is not None:
        return _targets_for(spec, targets, None, goal_seed, goals)
    if goals < 1:
        raise ValueError(f"goals must be >= 1, got {goals}")
    return random_reachable(robot_from_spec(spec), goals, seed=goal_seed)


def _base(robot, config, base_link=None, tip_link=None) -> tuple[dict, dict]:
    spec = robot_spec(robot, base_link=base_link, tip_link=tip_link)
    if config is None:
        config = default_config(spec)
    elif isinstance(config, Mapping):
        config = config_from_dict(config)
    config.validate()
    return spec, config_dict(config)


def _tasks(name: str, spec: dict, cfg: dict, targets: np.ndarray, runs: int, seed: int,
           labels: dict | None = None) -> list[Task]:
    if runs < 1:
        raise ValueError(f"runs must be >= 1, got {runs}")
    tasks = []
    for r in range(runs):
        for i, t in enumerate(targets):
            lab = {"experiment": name, **(labels or {}), "run": r, "target_index": i}
            tasks.append(Task(spec, cfg, [float(v) for v in t], row_seed(seed, r, i), lab))
    return tasks


def _execute(tasks, opts: _Run, name: str, kind: str, history: bool = True) -> tuple[list[dict], float, int]:
    """Solves the tasks; with opts.out_dir, writes <name>.csv row by row (and, with
    opts.resume, first takes the rows an earlier run left there). Returns the rows,
    the wall time and how many rows came from the earlier run."""
    check_run_arguments(opts.backend, opts.threads, opts.ray_address)
    kw: dict[str, Any] = {"backend": opts.backend, "threads": opts.threads, "ray_address": opts.ray_address,
                          "progress": opts.progress, "desc": name, "history": history}
    t0 = time.perf_counter()
    if opts.out_dir is None:
        if opts.resume:
            raise ValueError("resume=True needs out_dir (the directory of the run to carry on)")
        return run_tasks(tasks, **kw), time.perf_counter() - t0, 0
    with _ResultFile(opts.out_dir, name, kind, tasks, history, opts.resume) as out:
        done = len(out.rows)
        if done < len(tasks):
            run_tasks(tasks[done:], on_row=lambda i, row: out.append(row), **kw)
        rows = list(out.rows)
    return rows, time.perf_counter() - t0, done


def _finish(result: ExperimentResult, out_dir) -> ExperimentResult:
    if out_dir is not None:
        result.paths = _write(out_dir, result.name, result.kind, result.rows, result.summary)
        if result.resumed < len(result.rows) or not _has_time(out_dir, result.name):
            extra = {"resumed_rows": result.resumed} if result.resumed else {}
            record_time(out_dir, result.name, result.wall_time, solves=len(result.rows), **extra)
    return result


# --------------------------------------------------------------------------- experiments


def model_selection(
    robot: str | dict = "planar",
    *,
    config: SolverConfig | Mapping | None = None,
    tilings: Sequence[int] = PAPER_TILINGS,
    alphas: Sequence[float] = PAPER_ALPHAS,
    goals: int = 20,
    targets=None,
    runs: int = 1,
    seed: int = 0,
    goal_seed: int | None = None,
    base_link: str | None = None,
    tip_link: str | None = None,
    backend: str = "threads",
    threads: int | None = None,
    ray_address: str | None = None,
    progress: bool | None = None,
    out_dir=None,
    name: str = "model_selection",
    history: bool = True,
    resume: bool = False,
) -> ModelSelectionResult:
    """Table 1: every (T, alpha) of the grid on `goals` random reachable goals
    (``random_reachable(robot, goals, seed=goal_seed)``, goal_seed defaults to
    seed + 1), `runs` seeds each, the other fields from `config` (default: the
    robot's paper preset).

    The best cell has the most goals reached, then the most converged, then the
    fewest mean episodes, then the lowest mean error (the paper's two criteria,
    error and episodes, once every goal is reached). history=False leaves the
    per-episode histories out of the rows (the grid's figure does not need them)."""
    spec, cfg = _base(robot, config, base_link, tip_link)
    tilings, alphas = [int(t) for t in tilings], [float(a) for a in alphas]
    if not tilings or not alphas:
        raise ValueError("tilings and alphas must not be empty")
    g = _goals(spec, goals, targets, seed + 1 if goal_seed is None else goal_seed)
    tasks = []
    for t in tilings:
        for a in alphas:
            cell_cfg = config_dict(config_from_dict({**cfg, "tilings": t, "alpha": a}))
            tasks += _tasks(name, spec, cell_cfg, g, runs, seed, {"tilings": t, "alpha": a})
    rows, wall, done = _execute(tasks, _Run(backend, threads, ray_address, progress, out_dir, resume), name,
                                "model_selection", history)
    cells = []
    for t in tilings:
        for a in alphas:
            sub = [r for r in rows if r["tilings"] == t and r["alpha"] == a]
            cells.append({"tilings": t, "alpha": a, **summarize(sub)})

    def rank(c):
        ep = c["episodes_mean"] if c["episodes_mean"] is not None else float("inf")
        err = c["error_mm_mean"] if c["error_mm_mean"] is not None else float("inf")
        return (-c["reached"], -c["converged"], ep, err)

    best = dict(min(cells, key=rank))
    summary = {
        "robot": spec, "config": cfg, "tilings": tilings, "alphas": alphas, "goals": len(g), "runs": runs,
        "seed": seed, "goal_targets": g.tolist(), "cells": cells, "best": best,
        "selection_rule": "most reached, then most converged, then fewest mean episodes, then lowest mean error",
    }
    res = ModelSelectionResult(name, "model_selection", rows, summary, wall_time=wall, resumed=done, cells=cells,
                               best=best)
    return _finish(res, out_dir)


def workspace_sweep(
    robot: str | dict = "planar",
    *,
    targets=None,
    n: int | None = None,
    config: SolverConfig | Mapping | None = None,
    seed: int = 0,
    target_seed: int | None = None,
    base_link: str | None = None,
    tip_link: str | None = None,
    backend: str = "threads",
    threads: int | None = None,
    ray_address: str | None = None,
    progress: bool | None = None,
    out_dir=None,
    name: str = "workspace_sweep",
    resume: bool = False,
) -> SweepResult:
    """One run over a target set.

    targets: None (a planar arm: ``planar_workspace(n or 142)``, the sunflower
    spiral over the reachable disk; any other robot:
    ``random_reachable(robot, n or 150, seed=target_seed)``, target_seed
    defaulting to seed), an array (N, 2|3) [m], or the path of a target file
    (see :func:`marl_ik_cpp.targets.load_targets`)."""
    spec, cfg = _base(robot, config, base_link, tip_link)
    t = _targets_for(spec, targets, n, seed if target_seed is None else target_seed, 150)
    rows, wall, done = _execute(_tasks(name, spec, cfg, t, 1, seed),
                                _Run(backend, threads, ray_address, progress, out_dir, resume), name, "workspace_sweep")
    summary = {"robot": spec, "config": cfg, "seed": seed, **summarize(rows)}
    return _finish(SweepResult(name, "workspace_sweep", rows, summary, wall_time=wall, resumed=done, targets=t),
                   out_dir)


def repeatability(
    robot: str | dict = "planar",
    *,
    targets=None,
    n: int | None = None,
    runs: int = 5,
    config: SolverConfig | Mapping | None = None,
    seed: int = 0,
    target_seed: int | None = None,
    base_link: str | None = None,
    tip_link: str | None = None,
    backend: str = "threads",
    threads: int | None = None,
    ray_address: str | None = None,
    progress: bool | None = None,
    out_dir=None,
    name: str = "repeatability",
    resume: bool = False,
) -> RepeatabilityResult:
    """The targets of :func:`workspace_sweep` over `runs` seeds (run 0 is the sweep
    itself). Reports the targets reached in every run, whether every run reached
    the same set, and the mean +- sd error over all reached rows."""
    spec, cfg = _base(robot, config, base_link, tip_link)
    t = _targets_for(spec, targets, n, seed if target_seed is None else target_seed, 150)
    rows, wall, done = _execute(_tasks(name, spec, cfg, t, runs, seed),
                                _Run(backend, threads, ray_address, progress, out_dir, resume), name, "repeatability")
    per_target = []
    for i in range(len(t)):
        sub = [r for r in rows if r["target_index"] == i]
        e_mean, e_sd = _mean_sd(1000.0 * r["error"] for r in sub if r["reached"])
        per_target.append({"target_index": i, "reached_runs": sum(r["reached"] for r in sub),
                           "converged_runs": sum(r["converged"] for r in sub),
                           "error_mm_mean": e_mean, "error_mm_sd": e_sd})
    per_run = [{"run": k, **summarize([r for r in rows if r["run"] == k])} for k in range(runs)]
    sets = [frozenset(r["target_index"] for r in rows if r["run"] == k and r["reached"]) for k in range(runs)]
    summary = {
        "robot": spec, "config": cfg, "seed": seed, "runs": runs, "targets": len(t),
        "reached_all_runs": sum(p["reached_runs"] == runs for p in per_target),
        "reached_some_run": sum(p["reached_runs"] > 0 for p in per_target),
        "same_targets_every_run": all(s == sets[0] for s in sets),
        "reached_per_run": [p["reached"] for p in per_run],
        **summarize(rows),
    }
    res = RepeatabilityResult(name, "repeatability", rows, summary, wall_time=wall, resumed=done,
                              per_target=per_target, per_run=per_run)
    return _finish(res, out_dir)


DEFAULT_VARIANTS = {"reward_guided": {"reward_guided": True}, "no_reward_guided": {"reward_guided": False}}
BUDGETS = (10, 25, 50, 75, 100, 150, 200, 250, 300)


def ablation(
    robot: str | dict = "planar",
    *,
    goals: int = 20,
    targets=None,
    runs: int = 5,
    variants: Mapping[str, Mapping] | None = None,
    config: SolverConfig | Mapping | None = None,
    seed: int = 0,
    goal_seed: int | None = None,
    base_link: str | None = None,
    tip_link: str | None = None,
    backend: str = "threads",
    threads: int | None = None,
    ray_address: str | None = None,
    progress: bool | None = None,
    out_dir=None,
    name: str = "ablation",
    resume: bool = False,
) -> AblationResult:
    """Table 2: each variant (a dict of config overrides; default: reward_guided
    True and False) on the same goals (as :func:`model_selection`: goal_seed
    defaults to seed + 1) and the same seeds, `runs` times.

    Per variant: goals reached in each run, goals reached in every run,
    repeatable (every run reached the same goals), error of the reached, mean
    episodes, the accumulated |reward| per goal (sum over the episodes of
    |sum of the rewards of the episode|, mean over the runs), and the goals
    converged / reached within each episode budget (:func:`budget_curve`)."""
    spec, cfg = _base(robot, config, base_link, tip_link)
    variants = dict(DEFAULT_VARIANTS if variants is None else variants)
    if not variants:
        raise ValueError("variants must not be empty")
    g = _goals(spec, goals, targets, seed + 1 if goal_seed is None else goal_seed)
    tasks = []
    for vname, over in variants.items():
        vcfg = config_dict(config_from_dict({**cfg, **dict(over)}))
        tasks += _tasks(name, spec, vcfg, g, runs, seed, {"variant": vname})
    rows, wall, done = _execute(tasks, _Run(backend, threads, ray_address, progress, out_dir, resume), name,
                                "ablation")
    out: dict[str, dict] = {}
    budgets = [b for b in BUDGETS if b < cfg["episodes"]] + [cfg["episodes"]]
    for vname, over in variants.items():
        sub = [r for r in rows if r["variant"] == vname]
        per_run = [[r for r in sub if r["run"] == k] for k in range(runs)]
        sets = [frozenset(r["target_index"] for r in pr if r["reached"]) for pr in per_run]
        csets = [frozenset(r["target_index"] for r in pr if r["converged"]) for pr in per_run]
        acc = [float(np.mean([r["accumulated_abs_reward"] for r in sub if r["target_index"] == i]))
               for i in range(len(g))]
        curves = [budget_curve(pr, budgets) for pr in per_run]
        out[vname] = {
            "overrides": dict(over),
            "reached_per_run": [len(s) for s in sets],
            "converged_per_run": [len(s) for s in csets],
            "reached_all_runs": len(frozenset.intersection(*sets)),
            "converged_all_runs": len(frozenset.intersection(*csets)),
            "repeatable": all(s == sets[0] for s in sets),
            "repeatable_converged": all(s == csets[0] for s in csets),
            "accumulated_abs_reward_per_goal": acc,
            "accumulated_abs_reward_min": min(acc),
            "accumulated_abs_reward_median": float(np.median(acc)),
            "accumulated_abs_reward_max": max(acc),
            "budget_curve": {"budgets": budgets,
                             "converged_mean": [float(np.mean([c["converged"][k] for c in curves]))
                                                for k in range(len(budgets))],
                             "reached_goal_mean": [float(np.mean([c["reached_goal"][k] for c in curves]))
                                                   for k in range(len(budgets))]},
            **summarize(sub),
        }
    summary = {"robot": spec, "config": cfg, "goals": len(g), "runs": runs, "seed": seed,
               "goal_targets": g.tolist(), "variants": out}
    return _finish(AblationResult(name, "ablation", rows, summary, wall_time=wall, resumed=done, variants=out),
                   out_dir)
