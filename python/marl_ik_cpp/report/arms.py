"""The report's section "arms": the constant-curvature continuum arms (beyond the paper;
:mod:`marl_ik_cpp.experiment.continuum`): a row of the summary table per arm, a reaching
table, the arm's shapes at its solutions, a typical solve."""

from __future__ import annotations

from typing import Mapping

from ..display import fmt, pm
from ..experiment.continuum import CONTINUUM_ARMS, continuum_name
from ..rows import example_row
from .source import Source, cfg_line

__all__ = ["continuum_section", "continuum_summary_rows", "lines", "summary_rows"]

#: What the presets of the continuum experiment are, for the report.
_CONTINUUM_TEXT = {
    "stiff_flop": "STIFF-FLOP-like arm: 3 modules of 50 mm, each bent by 3 chamber lengths at 10 mm from its axis, "
                  "lengths in 40-60 mm (9 agents; lengths in metres)",
    "3x40": "3 sections of 40 mm, each bent by theta in [0, pi/2] in the plane at phi in [-pi, pi] (6 agents)",
}


def _docs(src: Source) -> list[tuple[str, dict]]:
    return [(preset, doc) for preset in CONTINUUM_ARMS if (doc := src.doc(continuum_name(preset)))]


def continuum_summary_rows(src, timings: Mapping | None = None) -> list[str]:
    """Rows of the summary table for the continuum sweeps found in `src` (none: no rows)."""
    out = []
    for preset, doc in _docs(Source.of(src, timings)):
        s = doc["summary"]
        out.append(f"| (ours) continuum arm {preset}, {s['n']} random reachable targets | - | {s['reached']}/{s['n']} "
                   f"reached ({100 * s['reached'] / s['n']:.1f} %), {s['converged']} converged, "
                   f"{pm(s['error_mm_mean'], s['error_mm_sd'])}, {fmt(s['episodes_mean'], '.1f')} episodes |")
    return out


def continuum_section(src, timings: Mapping | None = None) -> list[str]:
    """The report's section on the continuum sweeps in `src` (a directory, with these timings,
    or a :class:`Source`): a reaching table, the workspace with the arm's shapes, a typical
    solve. [] if none ran."""
    src = Source.of(src, timings)
    docs = _docs(src)
    if not docs:
        return []
    L = ["## Beyond the paper: constant-curvature continuum arms", "",
         "The paper's case for a model-free learner is the arm without a good model. These arms are "
         "constant-curvature continuum arms (Webster & Jones 2010, twist-free sections; docs/arms.md), solved with "
         "`SolverConfig.for_robot(arm)`: Table 3's learner and tiles, the ranges estimated, and the action set "
         "scaled to the actuators (largest increment 0.175 / pi of the narrowest actuator range). Targets: "
         "`random_reachable(arm, n, seed)`, the tips at uniform random actuator values within the limits, so every "
         "target is reachable; goal radius 8 mm, position only, as in the paper.", "",
         "| arm | actuators | targets | reached | converged | error (reached) | mean episodes | mean actions | "
         "typical solve |", "|---|---|---|---|---|---|---|---|---|"]
    for preset, doc in docs:
        s = doc["summary"]
        row = example_row(doc["rows"])
        ex = src.timings.get(f"{continuum_name(preset)}_example") or {}
        typical = (f"{row['episodes']} episodes, {row['actions']} actions, {1000 * row['error']:.1f} mm, "
                   f"{fmt(ex.get('wall_s', None) and 1000 * ex['wall_s'], '.1f')} ms")
        L.append(f"| {preset} | {_CONTINUUM_TEXT.get(preset, '-')} | {s['n']} | {s['reached']} "
                 f"({100 * s['reached'] / s['n']:.1f} %) | {s['converged']} | "
                 f"{pm(s['error_mm_mean'], s['error_mm_sd'])} | {fmt(s['episodes_mean'], '.1f')} | {fmt(s['actions_mean'], '.0f')} | {typical} |")
    L.append("")
    L.append("The typical solve is the converged one with the median episodes, re-solved alone on one thread "
             "(`marl_ik_cpp.experiment.rerun_row`). Config: " + cfg_line(docs[0][1]["summary"]["config"])
             + f" ({docs[0][0]}; the other arm differs only in its increments).")
    L.append("")
    L.append("| arm | the arm's shape at solutions | a typical solve | targets |")
    L.append("|---|---|---|---|")
    for preset, _ in docs:
        n = continuum_name(preset)
        L.append(f"| {preset} | " + src.figure(n, "workspace_sweep", "shapes", f"{preset} shapes") + " | "
                 + src.figure(n, "workspace_sweep", "example", f"{preset} example") + " | "
                 + src.figure(n, "workspace_sweep", "workspace", f"{preset} targets") + " |")
    L.append("")
    return L


def summary_rows(src: Source) -> list[str]:
    return continuum_summary_rows(src)


def lines(src: Source) -> list[str]:
    return continuum_section(src)
