"""``report.md``: the paper's numbers and figures beside ours, what differs and why, and the
experiments beyond the paper.

:func:`write_report` reads only the result files of a directory (:class:`Source`: the
``<name>.json`` files of :mod:`marl_ik_cpp.experiment`, ``timings.json`` and the PNGs of
:mod:`marl_ik_cpp.plots`), so ``python -m marl_ik_cpp plot DIR`` rewrites it from the files
alone. Every number of ours is computed from the rows; the paper's numbers are quoted from
its text and tables (report/data/paper.json).

The report is a frame (a header, the summary table, the run times) around sections. Each
registered experiment names its section (:class:`~marl_ik_cpp.experiment.registry.Experiment`):
one of :data:`SECTIONS`, in their order ("paper", "arms", "carry-over", "miscalibration", "noise"),
or a function of its own, which comes after them. A section module has ``lines(src)`` and
may have ``summary_rows(src)`` (rows of the summary table) and ``differences(src)`` (items
of "What differs, and why").
"""

from __future__ import annotations

from pathlib import Path
from types import ModuleType
from typing import Callable, Union

from .. import __version__
from ..experiment import registry
from . import arms, carryover, miscalibration, noise, paper
from .arms import continuum_section, continuum_summary_rows
from .carryover import carryover_section
from .miscalibration import miscalibration_section
from .paper import PAPER
from .source import Source

__all__ = ["PAPER", "SECTIONS", "Source", "build_report", "carryover_section", "continuum_section",
           "continuum_summary_rows", "miscalibration_section", "write_report"]

#: The sections of the report by the names experiments give them, in the report's order.
SECTIONS: dict[str, ModuleType] = {"paper": paper, "arms": arms, "carry-over": carryover,
                                   "miscalibration": miscalibration, "noise": noise}

Section = Union[ModuleType, Callable[[Source], list]]


def _sections() -> list[Section]:
    """The sections of the registered experiments: the named ones in the order of SECTIONS,
    then the experiments' own functions in the experiments' order."""
    declared = [e.section for e in registry.experiments()]
    named = [SECTIONS[name] for name in SECTIONS if name in declared]
    unknown = [s for s in declared if isinstance(s, str) and s not in SECTIONS]
    if unknown:
        raise ValueError(f"an experiment names the report section {unknown[0]!r}; sections: {', '.join(SECTIONS)}")
    own = []
    for s in declared:
        if callable(s) and s not in own:
            own.append(s)
    return named + own


def _part(section: Section, what: str, src: Source) -> list[str]:
    if isinstance(section, ModuleType):
        f = getattr(section, what, None)
        return f(src) if f else []
    return section(src) if what == "lines" else []


def _header(src: Source) -> list[str]:
    total = src.timings.get("experiments_total") or {}
    mode, backend, threads = total.get("mode", "?"), total.get("backend", "?"), total.get("threads", "?")
    cmd = "python -m marl_ik_cpp reproduce" + (" --quick" if mode == "quick" else "")
    L = ["# Reproduction of Ansari et al., BioRob 2016", "",
         "*A Multiagent Reinforcement Learning Approach for Inverse Kinematics of High Dimensional Manipulators "
         "with Precision Positioning*: the paper's numbers beside ours, for every table and figure.", "",
         f"Written by `{cmd}` (marl_ik_cpp {__version__}, {mode} mode, backend {backend}, {threads} threads). "
         "Every number of ours is computed from the rows of the result files beside this report "
         "(`<experiment>.csv` and `.json`, one row per (target, run), each with its robot, full config and seed; "
         "`marl_ik_cpp.experiment.rerun_row(row)` re-solves one row alone and gives it back exactly). "
         "`python -m marl_ik_cpp plot DIR` redraws the figures and this report from those files.", "",
         "Definitions. *Reached*: the closest pose the solve found is within the target radius (8 mm). "
         "*Converged*: a greedy episode (epsilon = 0) reached the goal, the paper's convergence. Errors are the "
         "mean ± sample sd over the reached solves; episodes are the mean over the converged solves."]
    if mode == "quick":
        L += ["", "**Quick mode**: fewer runs (grid 1 run per cell, repeatability and ablation 2 runs, 50 Baxter "
              "targets, no Baxter grid or repeatability). Run without `--quick` for the full set."]
    return L + [""]


def build_report(results_dir) -> str:
    """The text of report.md for a results directory."""
    src = Source(results_dir)
    sections = _sections()
    L = _header(src)
    L += ["## Summary", "", "| experiment | paper | ours |", "|---|---|---|"]
    for s in sections:
        L += _part(s, "summary_rows", src)
    tot = src.timings.get("reproduce_total") or src.timings.get("experiments_total")
    if tot:
        L.append(f"| run time of the whole reproduction | - | {tot['wall_s']:.1f} s on {tot.get('threads', '?')} "
                 f"threads ({tot.get('backend', '?')}) |")
    L.append("")
    for s in sections:
        L += _part(s, "lines", src)
    L += ["## What differs, and why", ""]
    L += [f"- {item}" for s in sections for item in _part(s, "differences", src)]
    L += ["", "## Run times", "", "| experiment | solves | wall time |", "|---|---|---|"]
    L += [f"| {name} | {v.get('solves', '-')} | {v['wall_s']:.2f} s |" for name, v in sorted(src.timings.items())]
    L.append("")
    return "\n".join(L)


def write_report(results_dir, path=None) -> str:
    """Writes <results_dir>/report.md (or `path`); returns its path."""
    text = build_report(results_dir)
    p = Path(path) if path is not None else Path(results_dir) / "report.md"
    p.write_text(text + "\n")
    return str(p)
