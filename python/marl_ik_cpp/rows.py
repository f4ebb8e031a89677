"""What a row of a result file holds: one schema for every experiment.

A row is one solve (one task): its labels (``experiment``, the experiment's own labels,
then its place: ``run`` and ``target_index``, or ``index``), its ``seed``, ``target``
[m], ``robot`` spec and ``config`` dict, and the result fields of the solver that ran
it. A :class:`RowSchema` declares an experiment's result fields and place labels; the
CSV columns and the key order of a row follow from it. :data:`SOLVER_ROWS` is the schema
of the experiments that run the solver (:func:`result_fields` of a ``SolveResult``,
with the per-episode ``history`` in the JSON files only).

The readers of result files are here too (:func:`read_rows`, :func:`parse_value`,
:func:`example_row`), so that the report and the figures need nothing above this layer.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

from ._core import SolveResult, status_name

__all__ = ["RESULT_FIELDS", "RESULT_KEYS", "RowSchema", "SOLVER_ROWS", "example_row", "parse_value", "read_rows",
           "result_fields"]

#: The result fields of a solver row, in the order :func:`result_fields` gives them
#: ("history" follows them when the row has it).
RESULT_FIELDS = ("status", "reached", "converged", "error", "episodes", "actions", "fk_evaluations", "goal_hits",
                 "accumulated_abs_reward", "joint_travel", "stages", "q", "position")
#: The fields of a solver row that a re-run must reproduce exactly.
RESULT_KEYS = ("status", "reached", "converged", "error", "episodes", "actions", "fk_evaluations",
               "goal_hits", "accumulated_abs_reward", "q", "position", "history")


@dataclass(frozen=True)
class RowSchema:
    """The rows of one kind of experiment.

    fields: its result fields, in CSV order ("status" is a string, the others JSON values).
    compare: the fields a re-run must reproduce (default: all of `fields`).
    place: the labels that name a row's place in its task block: (run, target index); None
    leaves one out (a block of one run labels only its index).
    fields_before_robot: the key order of a row (and so of its JSON): labels, seed, target,
    then robot and config before the result fields (False) or after them (True). The CSV
    always has the result fields before the robot and config.
    """

    fields: tuple[str, ...]
    compare: tuple[str, ...] | None = None
    place: tuple[str | None, str | None] = ("run", "target_index")
    fields_before_robot: bool = False

    def place_labels(self, run: int, index: int) -> dict:
        """The place labels of target `index` of run `run`."""
        return {key: value for key, value in zip(self.place, (run, index)) if key}

    def row(self, task, fields: Mapping) -> dict:
        """The row of a task (labels, seed, target [m], robot spec, config dict) with its result fields."""
        row = dict(task.labels)
        row["seed"] = int(task.seed)
        row["target"] = [float(v) for v in task.target]
        if self.fields_before_robot:
            row.update(fields)
            row["robot"], row["config"] = task.robot, task.config
        else:
            row["robot"], row["config"] = task.robot, task.config
            row.update(fields)
        return row

    def columns(self, rows: Sequence[Mapping]) -> list[str]:
        """The CSV columns of rows like these: "experiment", the experiment's own labels in
        the order they come, the place labels, seed, target, the result fields, robot, config
        (the history is left out)."""
        last = (*[p for p in self.place if p], "seed", "target", *self.fields, "robot", "config")
        keys: list[str] = []
        for r in rows:
            for k in r:
                if k not in keys and k != "history":
                    keys.append(k)
        middle = [k for k in keys if k != "experiment" and k not in last]
        return [k for k in ("experiment",) if k in keys] + middle + [k for k in last if k in keys]


#: The rows of the experiments that run the solver (model selection, sweeps, repeatability, ablation).
SOLVER_ROWS = RowSchema(RESULT_FIELDS, compare=RESULT_KEYS)


def _num(v: float) -> float | int:
    """A float, or an int when it is integral (rewards are whole levels): shorter JSON, equal value."""
    f = float(v)
    return int(f) if f.is_integer() and abs(f) < 2**53 else f


def _float(v) -> float:
    """A float, NaN for a non-finite one (the core's JSON writes null for those)."""
    f = float(v)
    return f if math.isfinite(f) else float("nan")


def result_fields(res: SolveResult, history: bool = True) -> dict:
    """The plain-value fields of a solver row, read from the result's attributes with the
    values of the core's JSON (``SolveResult.to_json``: non-finite numbers as NaN); the
    per-episode history too unless history=False (its lists of the core's JSON but "attempt")."""
    h = res.history
    hist = {
        "accumulated_reward": [_num(v) for v in h["accumulated_reward"].tolist()],
        "best_reward": [_num(v) for v in h["best_reward"].tolist()],
        "steps": [int(v) for v in h["steps"].tolist()],
        "epsilon": [_float(v) for v in h["epsilon"].tolist()],
        "reached_goal": [bool(v) for v in h["reached_goal"].tolist()],
    }
    status = status_name(res.status)
    out = {
        "status": status,
        "reached": bool(res.reached),
        "converged": status == "converged",
        "error": _float(res.error),
        "episodes": int(res.episodes),
        "actions": int(res.actions),
        "fk_evaluations": int(res.fk_evaluations),
        "goal_hits": int(res.goal_hits),
        "accumulated_abs_reward": float(sum(abs(v) for v in hist["accumulated_reward"])),
        "joint_travel": _float(res.joint_travel),
        "stages": int(res.stages),
        "q": [_float(v) for v in res.q.tolist()],
        "position": [_float(v) for v in res.position.tolist()],
    }
    if history:
        out["history"] = hist
    return out


def parse_value(s: str) -> Any:
    """The value of a CSV cell (JSON where it parses, else the string)."""
    try:
        return json.loads(s)
    except (json.JSONDecodeError, TypeError):
        return s


def read_rows(path) -> list[dict]:
    """The rows of a result file written by an experiment (.csv or .json)."""
    p = Path(path)
    if p.suffix == ".json":
        return json.loads(p.read_text())["rows"]
    with open(p, newline="") as f:
        return [{k: parse_value(v) for k, v in r.items()} for r in csv.DictReader(f)]


def example_row(rows: Sequence[Mapping]) -> Mapping:
    """A typical solve: among the converged rows of run 0, the one with the median
    number of episodes (ties: the lowest target index); else the first row."""
    cand = [r for r in rows if r.get("run", 0) == 0 and r["converged"]] or list(rows)
    cand = sorted(cand, key=lambda r: (r["episodes"], r["target_index"]))
    return cand[len(cand) // 2]
