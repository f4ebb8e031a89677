"""The paper's experiments, their crash-safe result files, their statistics and the
reproduction, thin over the C++ solver.

- :mod:`.experiments`: :func:`model_selection` (Table 1), :func:`workspace_sweep`
  (Fig. 2, Table 3, any target file), :func:`repeatability`, :func:`ablation`
  (Table 2), and :func:`rerun_row` to re-solve any row of their files alone.
- :mod:`.tasks`: the solves of an experiment and their seeds
  (``seed + run * SEED_STRIDE + target_index``, the same on every backend).
- :mod:`.resultfile`: ``<name>.csv`` and its journal written row by row, ``<name>.json``
  at the end, and ``resume=True`` after a crash or Ctrl-C, to byte-identical files.
- :mod:`.output`: the output directory: a lock against a second writer, the manifest of
  the files written there, atomic writes under unique temporary names.
- :mod:`.stats`: the statistics, row by row (the definitions of "reached", "converged"
  and the means are there).
- :mod:`.reproduce`: :func:`reproduce`, every experiment, the figures and report.md.
- :mod:`.miscalibration`: ``miscalibration.miscalibration()``, ours against model-based IK
  on miscalibrated ("true") arms (beyond the paper; issue 13).

With ``keep_rows=False`` an experiment holds no row in memory: memory does not grow
with the number of solves (the command line runs this way).
"""

from __future__ import annotations

import json
from pathlib import Path

from ..rows import read_rows
from .experiments import (
    BUDGETS,
    DEFAULT_VARIANTS,
    PAPER_ALPHAS,
    PAPER_TILINGS,
    RESULT_KEYS,
    AblationResult,
    ExperimentResult,
    ModelSelectionResult,
    RepeatabilityResult,
    SweepResult,
    ablation,
    default_config,
    model_selection,
    repeatability,
    rerun_row,
    rows_match,
    workspace_sweep,
)
from .output import LOCK_NAME, MANIFEST_NAME, ForeignFile, OutputBusy, OutputDir, has_time, record_time
from .reproduce import REPRODUCE_NAMES, Reproduction, reproduce
from .resultfile import FSYNC_SECONDS, JOURNAL_SUFFIX, ResumeMismatch
from .stats import budget_curve, example_row, summarize
from .tasks import SEED_STRIDE, TaskBlock, TaskList, row_seed

__all__ = [
    "AblationResult",
    "BUDGETS",
    "DEFAULT_VARIANTS",
    "ExperimentResult",
    "FSYNC_SECONDS",
    "ForeignFile",
    "JOURNAL_SUFFIX",
    "LOCK_NAME",
    "MANIFEST_NAME",
    "ModelSelectionResult",
    "OutputBusy",
    "OutputDir",
    "PAPER_ALPHAS",
    "PAPER_TILINGS",
    "REPRODUCE_NAMES",
    "RESULT_KEYS",
    "RepeatabilityResult",
    "Reproduction",
    "ResumeMismatch",
    "SEED_STRIDE",
    "SweepResult",
    "TaskBlock",
    "TaskList",
    "ablation",
    "budget_curve",
    "default_config",
    "example_row",
    "has_time",
    "load_experiment",
    "model_selection",
    "read_rows",
    "record_time",
    "repeatability",
    "reproduce",
    "rerun_row",
    "row_seed",
    "rows_match",
    "summarize",
    "workspace_sweep",
]


def load_experiment(path) -> dict:
    """A result JSON file: {"experiment", "kind", "marl_ik_cpp", "summary", "rows"}."""
    return json.loads(Path(path).read_text())
