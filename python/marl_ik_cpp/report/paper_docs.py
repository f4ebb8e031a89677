"""What the paper's sections of the report read: the result files of the reproduction's steps
of :mod:`~marl_ik_cpp.experiment.model_selection`, :mod:`~marl_ik_cpp.experiment.sweep`,
:mod:`~marl_ik_cpp.experiment.repeatability` and :mod:`~marl_ik_cpp.experiment.ablation`, by the
names those steps declare, and the paper's own numbers (:data:`PAPER`, quoted from its text and
tables in report/data/paper.json)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

from ..experiment.ablation import PLANAR as PLANAR_ABLATION
from ..experiment.model_selection import BAXTER as BAXTER_GRID
from ..experiment.model_selection import PLANAR as PLANAR_GRID
from ..experiment.repeatability import BAXTER as BAXTER_REPEAT
from ..experiment.repeatability import PLANAR as PLANAR_REPEAT
from ..experiment.sweep import BAXTER as BAXTER_SWEEP
from ..experiment.sweep import PLANAR as PLANAR_SWEEP
from .source import Source, load_data

__all__ = ["PAPER", "Docs", "cell", "docs", "per_run"]

#: The paper's numbers (Ansari et al., BioRob 2016), as printed.
PAPER = load_data("paper")


@dataclass
class Docs:
    """The result files of the paper's experiments in a directory (None: not run)."""

    grid: dict | None
    sweep: dict | None
    rep: dict | None
    abl: dict | None
    bgrid: dict | None
    bsweep: dict | None
    brep: dict | None


def docs(src: Source) -> Docs:
    """The paper's result files of `src`, by the names of the reproduction's steps."""
    return Docs(*(src.doc(step.name) for step in (PLANAR_GRID, PLANAR_SWEEP, PLANAR_REPEAT, PLANAR_ABLATION,
                                                 BAXTER_GRID, BAXTER_SWEEP, BAXTER_REPEAT)))


def cell(summary: Mapping, t, a):
    """The grid cell (tilings t, alpha a) of a model selection's summary, or None."""
    for c in summary["cells"]:
        if c["tilings"] == t and c["alpha"] == a:
            return c
    return None


def per_run(counts) -> str:
    """Counts per run: "k/20" when every run has the same, else "a/b/c (per run)"."""
    if len(set(counts)) == 1:
        return f"{counts[0]}/20" if counts else "-"
    return "/".join(str(c) for c in counts) + " (per run)"
