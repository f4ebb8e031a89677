"""The record of every experiment: what each experiment module declares, and the registry
that the reproduction, the report, the figures and the command line read.

An experiment module (one under ``marl_ik_cpp.experiment``, found and imported by
:func:`discover`) ends with ``EXPERIMENT = register(Experiment(...))``, declaring:

- ``name`` and ``kind``: its name, and the kind its result files record (``doc["kind"]``);
- ``rows``: the :class:`~marl_ik_cpp.rows.RowSchema` of the rows it writes;
- ``section``: its part of ``report.md``: the name of a section of :mod:`marl_ik_cpp.report`
  ("paper", "arms", "carry-over", "miscalibration"), or its own function
  ``section(src) -> list of Markdown lines`` (``src``: a :class:`marl_ik_cpp.report.Source`);
- ``figures``: :class:`Figure` s, each ``<name>_<suffix>.png`` drawn by a drawing of
  :mod:`marl_ik_cpp.plots` (by name) or by its own function ``draw(doc, path, timings)``;
- ``commands``: :class:`Command` s, ``python -m marl_ik_cpp experiment <command>``;
- ``steps``: :class:`Step` s, its runs in ``python -m marl_ik_cpp reproduce``.

The report and the figures sit above this package and may not be imported from it, so a
built-in experiment names its section and drawings; a new one may bring its own functions
and touch no other file (docs/architecture.md, "Adding an experiment").
"""

from __future__ import annotations

import importlib
import pkgutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Union

from ..rows import RowSchema
from .run import ExperimentResult, RunOptions

__all__ = ["Command", "Experiment", "Figure", "Plan", "Step", "by_kind", "discover", "experiments", "register",
           "steps"]


@dataclass(frozen=True)
class Figure:
    """A figure of an experiment's result file, ``<name>_<suffix>.png`` (``<name>.png`` for
    the suffix ""). draw: the name of a drawing of :mod:`marl_ik_cpp.plots`, or a function
    draw(doc, path, timings) -> path; only_if(doc): drawn only for the result files it accepts."""

    suffix: str
    draw: Union[str, Callable[..., str]]
    only_if: Callable[[dict], bool] | None = None

    def file(self, name: str) -> str:
        """The file name of this figure of experiment `name`."""
        return f"{name}_{self.suffix}.png" if self.suffix else f"{name}.png"


@dataclass
class Plan:
    """What the steps of a reproduction share: the output directory, the mode, the base
    seed, the run options (out_dir set), `say` for the summary lines, the results so far
    (by name) and `memo`, a place for what several steps compute once."""

    out: Path
    quick: bool
    seed: int
    options: RunOptions
    say: Callable[[str], None]
    results: dict[str, ExperimentResult] = field(default_factory=dict)
    memo: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Step:
    """One experiment of the reproduction: run(plan) writes ``<name>.csv`` and ``<name>.json``
    into plan.out and returns the result (its summary lines go to plan.say). order: its place
    among the steps of every experiment; full_only: not in --quick; example: afterwards one
    typical solve is re-solved alone and timed (``<name>_example`` in timings.json)."""

    name: str
    run: Callable[[Plan], ExperimentResult]
    order: int
    full_only: bool = False
    example: bool = False


@dataclass(frozen=True)
class Command:
    """``python -m marl_ik_cpp experiment <name>``.

    arguments(parser) adds its own flags (after the robot flags if robot=True; the run flags
    --out, --backend, --ray-address, --threads, --seed, --quiet, --resume follow them).
    run(args, cli) runs it and returns the result; `cli` gives ``cli.options`` (the
    RunOptions of the flags, rows not kept), ``cli.robot_and_config()`` (the robot spec and
    config of the robot flags), ``cli.targets(spec)`` (of --targets) and ``cli.error(text)``
    (a usage error). lines(result, args): what it prints unless --quiet."""

    name: str
    help: str
    arguments: Callable[[Any], None]
    run: Callable[[Any, Any], ExperimentResult]
    lines: Callable[[ExperimentResult, Any], list[str]]
    robot: bool = False


@dataclass(frozen=True)
class Experiment:
    """The record of one experiment (see the module docstring); `order` places it among the
    others (in the command line's list and in the report)."""

    name: str
    kind: str
    rows: RowSchema
    section: Union[str, Callable[[Any], list[str]]]
    figures: tuple[Figure, ...] = ()
    commands: tuple[Command, ...] = ()
    steps: tuple[Step, ...] = ()
    order: int = 1000

    def figure(self, suffix: str) -> Figure:
        """The declared figure of this suffix (KeyError naming it if there is none)."""
        for f in self.figures:
            if f.suffix == suffix:
                return f
        raise KeyError(f"experiment {self.name!r} declares no figure {suffix!r}")


_EXPERIMENTS: dict[str, Experiment] = {}


def register(experiment: Experiment) -> Experiment:
    """Adds an experiment to the registry (replacing one of the same name) and returns it."""
    names = {c.name for e in _EXPERIMENTS.values() if e.name != experiment.name for c in e.commands}
    clash = [c.name for c in experiment.commands if c.name in names]
    if clash:
        raise ValueError(f"experiment {experiment.name!r}: command {clash[0]!r} belongs to another experiment")
    _EXPERIMENTS[experiment.name] = experiment
    return experiment


def experiments() -> list[Experiment]:
    """Every registered experiment, in their order."""
    return sorted(_EXPERIMENTS.values(), key=lambda e: (e.order, e.name))


def by_kind(kind: str) -> Experiment | None:
    """The first experiment (in order) whose result files are of this kind, or None."""
    return next((e for e in experiments() if e.kind == kind), None)


def steps() -> list[Step]:
    """Every step of the reproduction, in order."""
    return sorted((s for e in experiments() for s in e.steps), key=lambda s: (s.order, s.name))


def discover() -> None:
    """Imports every module of this package, so that each experiment module registers itself."""
    package = importlib.import_module(__package__)
    for info in pkgutil.iter_modules(package.__path__):
        importlib.import_module(f"{__package__}.{info.name}")
