"""The experiments, their crash-safe result files and their statistics, thin over the C++ solver.

Each experiment is one module that declares its record (:mod:`.registry`: its name, the
rows it writes, its report section, its figures, its commands and its steps in the
reproduction); the reproduction, the report, the figures and the command line read
those records. The experiments:

- :mod:`.model_selection`: :func:`model_selection` (Table 1, ``experiment grid``);
- :mod:`.sweep`: :func:`workspace_sweep` (Fig. 2, Table 3, any target file);
- :mod:`.repeatability`: :func:`repeatability` (``experiment repeat``);
- :mod:`.ablation`: :func:`ablation` (Table 2, any config variants);
- :mod:`.continuum`: :func:`continuum_sweep` (continuum arms, beyond the paper);
- :mod:`.miscalibration`: ours against model-based IK on miscalibrated arms (issue 13);
- :mod:`.trajectory`, :mod:`.many_targets`, :mod:`.many_joints`: learning carried over
  (issue 12; what they share is in :mod:`.carryover`).

What they run on:

- :mod:`.run`: :class:`RunOptions` (backend, threads, Ray, progress, output directory,
  resume, rows kept), the execution, the result object, :func:`rerun_row` to re-solve any
  row of a solver experiment alone;
- :mod:`.tasks`: the solves of an experiment and their seeds
  (``seed + run * SEED_STRIDE + target_index``, the same on every backend);
- :mod:`.resultfile`: ``<name>.csv`` and its journal written row by row, ``<name>.json``
  at the end, and ``resume=True`` after a crash or Ctrl-C, to byte-identical files;
- :mod:`.output`: the output directory: a lock against a second writer, the manifest of
  the files written there, atomic writes under unique temporary names;
- :mod:`.stats`: the statistics, row by row (the definitions of "reached", "converged"
  and the means are there).

The reproduction itself (every step, the figures and report.md) is
:func:`marl_ik_cpp.reproduce.reproduce`. With ``keep_rows=False`` an experiment holds no
row in memory: memory does not grow with the number of solves (the command line runs
this way).
"""

from __future__ import annotations

import json
from pathlib import Path

from ..rows import RESULT_KEYS, example_row, read_rows
from ..specs import default_config
from .ablation import BAXTER_CHOICES, BUDGETS, DEFAULT_VARIANTS, AblationResult, ablation
from .carryover import PATH_LENGTH, SHAPES, CarryOverResult, path_targets
from .continuum import CONTINUUM_ARMS, continuum_name, continuum_sweep
from .many_joints import many_joints
from .many_targets import many_targets
from .model_selection import PAPER_ALPHAS, PAPER_TILINGS, ModelSelectionResult, model_selection
from .output import LOCK_NAME, MANIFEST_NAME, ForeignFile, OutputBusy, OutputDir, has_time, record_time
from .registry import Command, Experiment, Figure, Plan, Step, discover, register
from .repeatability import RepeatabilityResult, repeatability
from .resultfile import FSYNC_SECONDS, JOURNAL_SUFFIX, ResumeMismatch
from .run import ExperimentResult, RunOptions, rerun_row, rows_match
from .stats import budget_curve, summarize
from .sweep import SweepResult, workspace_sweep
from .tasks import SEED_STRIDE, TaskBlock, TaskList, row_seed
from .trajectory import trajectory

discover()  # every other experiment module registers itself too

__all__ = [
    "AblationResult",
    "BAXTER_CHOICES",
    "BUDGETS",
    "CONTINUUM_ARMS",
    "CarryOverResult",
    "Command",
    "DEFAULT_VARIANTS",
    "Experiment",
    "ExperimentResult",
    "FSYNC_SECONDS",
    "Figure",
    "ForeignFile",
    "JOURNAL_SUFFIX",
    "LOCK_NAME",
    "MANIFEST_NAME",
    "ModelSelectionResult",
    "OutputBusy",
    "OutputDir",
    "PAPER_ALPHAS",
    "PAPER_TILINGS",
    "PATH_LENGTH",
    "Plan",
    "RESULT_KEYS",
    "RepeatabilityResult",
    "ResumeMismatch",
    "RunOptions",
    "SEED_STRIDE",
    "SHAPES",
    "Step",
    "SweepResult",
    "TaskBlock",
    "TaskList",
    "ablation",
    "budget_curve",
    "continuum_name",
    "continuum_sweep",
    "default_config",
    "example_row",
    "has_time",
    "load_experiment",
    "many_joints",
    "many_targets",
    "model_selection",
    "path_targets",
    "read_rows",
    "record_time",
    "register",
    "repeatability",
    "rerun_row",
    "row_seed",
    "rows_match",
    "summarize",
    "trajectory",
    "workspace_sweep",
]


def load_experiment(path) -> dict:
    """A result JSON file: {"experiment", "kind", "marl_ik_cpp", "summary", "rows"}."""
    return json.loads(Path(path).read_text())
