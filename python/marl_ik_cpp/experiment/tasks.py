"""The solves of an experiment, generated on demand: a :class:`TaskList` of
:class:`TaskBlock` s (one robot, one config, a target array, `runs` seeds each), so
that a run of a million targets holds its targets array and not a million task objects.

Seeds. Every solve has an explicit seed::

    seed(run r, target i) = seed + r * SEED_STRIDE + i        (SEED_STRIDE = 1_000_000)

It depends on neither the backend nor the batching, so the thread and the Ray
backends give identical rows. The grid cells and the ablation variants share
these seeds (common random numbers), so they differ only by their config.

A block may name its own unit of work (``work``: another solver than ``solve_many``)
and be a sequence (``sequence=True``: each run's targets are solved in order by one
call, target i after targets 0..i-1, so a run is never split into batches and a
resumed experiment never starts within one).
"""

from __future__ import annotations

import bisect
import hashlib
import json
from dataclasses import dataclass, field
from typing import Callable, Iterator, Sequence

import numpy as np

from ..backends import Task
from ..rows import SOLVER_ROWS, RowSchema
from ..specs import robot_from_spec

__all__ = ["SEED_STRIDE", "TaskBlock", "TaskList", "row_seed"]

SEED_STRIDE = 1_000_000


def row_seed(seed: int, run: int, index: int) -> int:
    """The seed of target `index` in run `run`: seed + run * SEED_STRIDE + index."""
    if index >= SEED_STRIDE:
        raise ValueError(f"at most {SEED_STRIDE} targets per run, got index {index}")
    return int(seed) + int(run) * SEED_STRIDE + int(index)


@dataclass
class TaskBlock:
    """`runs` x len(targets) solves of one robot spec and config dict: task k is target
    k % len(targets) [m] of run k // len(targets), with the labels
    {"experiment": name, **labels, "run": r, "target_index": i} (the place labels of
    `schema`: :meth:`RowSchema.place_labels`). `work`: the block's unit of work (None: the
    run's); `sequence`: each run is one unit (see the module docstring)."""

    name: str
    robot: dict
    config: dict
    targets: np.ndarray
    runs: int
    seed: int
    labels: dict = field(default_factory=dict)
    schema: RowSchema = SOLVER_ROWS
    work: Callable[..., list] | None = None
    sequence: bool = False

    def __post_init__(self) -> None:
        if self.runs < 1:
            raise ValueError(f"runs must be >= 1, got {self.runs}")
        self.targets = np.ascontiguousarray(self.targets, dtype=float)
        if len(self.targets) > SEED_STRIDE:
            raise ValueError(f"at most {SEED_STRIDE} targets per run, got {len(self.targets)}")

    def __len__(self) -> int:
        return self.runs * len(self.targets)

    def task(self, k: int) -> Task:
        r, i = divmod(k, len(self.targets))
        labels = {"experiment": self.name, **self.labels, **self.schema.place_labels(r, i)}
        return Task(self.robot, self.config, self.targets[i].tolist(), row_seed(self.seed, r, i), labels, self.work,
                    (id(self), r) if self.sequence else None)

    def unit_start(self, k: int) -> int:
        """The first task of the unit that task k belongs to (k itself unless a sequence)."""
        return k - k % len(self.targets) if self.sequence else k

    def digest(self, h) -> None:
        """Feeds what identifies every task of the block to the hash `h`."""
        h.update(json.dumps([self.name, self.labels, self.robot, self.config, self.runs, self.seed,
                             list(self.targets.shape)], sort_keys=True).encode("utf-8", "surrogateescape"))
        h.update(self.targets.tobytes())


class TaskList(Sequence):
    """The tasks of some blocks, one after the other (a read-only sequence of :class:`Task`)."""

    def __init__(self, blocks: Sequence[TaskBlock], schema: RowSchema | None = None) -> None:
        self.blocks = [b for b in blocks if len(b)]
        self.schema = schema or (self.blocks[0].schema if self.blocks else SOLVER_ROWS)
        if any(b.schema != self.schema for b in self.blocks):
            raise ValueError("the task blocks of one experiment must share its row schema")  # a bug
        self._starts = [0]
        for b in self.blocks:
            self._starts.append(self._starts[-1] + len(b))

    def __len__(self) -> int:
        return self._starts[-1]

    def __getitem__(self, k):
        if isinstance(k, slice):
            return [self[i] for i in range(*k.indices(len(self)))]
        if k < 0:
            k += len(self)
        if not 0 <= k < len(self):
            raise IndexError(f"task index {k} out of range")
        b = bisect.bisect_right(self._starts, k) - 1
        return self.blocks[b].task(k - self._starts[b])

    def unit_start(self, k: int) -> int:
        """The first task of the unit of task k (k unless it is within a sequence); len(self) for k = len(self)."""
        if k >= len(self):
            return len(self)
        b = bisect.bisect_right(self._starts, k) - 1
        return self._starts[b] + self.blocks[b].unit_start(k - self._starts[b])

    def __iter__(self) -> Iterator[Task]:
        for b in self.blocks:
            for k in range(len(b)):
                yield b.task(k)

    def after(self, done: int) -> "TaskList":
        """The tasks from index `done` on."""
        rest = []
        for b, start in zip(self.blocks, self._starts):
            if start + len(b) <= done:
                continue
            skip = max(0, done - start)
            rest.append(_Tail(b, skip) if skip else b)
        return TaskList(rest, self.schema)

    def sample_rows(self, fields: dict) -> list[dict]:
        """The row of each block's first task with `fields` (to find the columns)."""
        return [self.schema.row(b.task(0), fields) for b in self.blocks]

    def robot_fingerprints(self) -> list[str]:
        """The content fingerprint of every distinct robot (Robot.fingerprint; the spec
        itself for a robot without content), in block order."""
        out: list[str] = []
        seen: set[str] = set()
        for b in self.blocks:
            key = json.dumps(b.robot, sort_keys=True)
            if key in seen:
                continue
            seen.add(key)
            fp = robot_from_spec(b.robot).fingerprint
            out.append(fp or hashlib.sha256(key.encode("utf-8", "surrogateescape")).hexdigest()[:16])
        return out


class _Tail:
    """The tasks of a block from index `skip` on (what a resumed run still has to solve)."""

    def __init__(self, block: TaskBlock, skip: int) -> None:
        self.block, self.skip = block, skip
        self.schema = block.schema

    def __len__(self) -> int:
        return len(self.block) - self.skip

    def task(self, k: int) -> Task:
        return self.block.task(self.skip + k)
