"""The report's section "real sensing" (issue 18): noisy, glitching and drifting tip
measurements (:mod:`marl_ik_cpp.experiment.noise`), from its result files alone."""

from __future__ import annotations

from typing import Mapping

from ..display import NOISE_SOLVERS, fmt
from .source import Source

__all__ = ["lines", "noise_section", "summary_rows"]

_INTRO = ("Each arm's real fk is wrapped in `Robot.from_function` with seeded Gaussian noise of sigma per measured "
          "coordinate (`marl_ik_cpp.experiment.noise.NoisyArm`); glitches: with probability 2 %, half of the "
          "observations off by +{glitch:g} mm on one coordinate, half NaN (lost). Every solver is told "
          "`sensor_noise` = sigma and stops by the same confirmation rule (docs/sensing.md): **ours** "
          "(`SolverConfig.for_robot`), the **Broyden** controller with restarts and **CMA-ES** (`marl_ik_cpp.peers`, "
          "{budget} samples a target). Targets: `random_reachable(arm, n, seed={seed})`, {n} per arm (CMA-ES on the "
          "first {cmaes_n}, being slow), each solved alone from the rest pose. *Truly within*: the noise-free fk of "
          "the returned pose is within the goal; *false reached*: reported reached but truly outside it; samples are "
          "fk calls (lost ones included). Checks: the issue's acceptance thresholds (at sigma 0.5 mm: truly within "
          ">= 97 %, false reached <= 1 %, samples <= 3 x the noise-free median; at 1 mm: >= 90 %, <= 1 %; glitches: "
          ">= 97 %, <= 1 %; 0.1 mm goal: <= 1 % false reached); on a few targets a percentage check means little.")


def _check(doc: Mapping, c: Mapping) -> str:
    for x in doc["summary"]["checks"]:
        if (x["arm"], x["case"], x["solver"]) == (c["arm"], c["case"], c["solver"]):
            return x["check"]
    return ""


def _name(solver: str) -> str:
    label = NOISE_SOLVERS.get(solver)
    return label.table if label else solver


def _table(doc: Mapping) -> list[str]:
    L = ["| arm | sigma [mm] | glitch | goal [mm] | solver | reported reached | truly within | false reached | "
         "true error median / max [mm] | median samples | check |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in doc["summary"]["cells"]:
        if c["drift"] > 0:
            continue
        n = c["n"]
        L.append(f"| {c['arm']} | {1e3 * c['sigma']:g} | {c['glitch']:g} | {1e3 * c['radius']:g} | {_name(c['solver'])} "
                 f"| {c['reported_reached']}/{n} | {c['truly_within']}/{n} | {c['false_reached']}/{n} | "
                 f"{fmt(c['true_median_mm'])} / {fmt(c['true_max_mm'])} | {c['median_samples']:g} | "
                 f"{_check(doc, c)} |")
    return L


def _drift(doc: Mapping) -> list[str]:
    cells = [c for c in doc["summary"]["cells"] if c["drift"] > 0]
    if not cells:
        return []
    L = [f"**Drift.** Ours solves a sequence of the first {doc['summary']['drift_n']} targets "
         "(`solve_sequence`), the tip then shifts by "
         f"{1e3 * cells[0]['drift']:g} mm in x, and the same sequence is solved again with what was learnt; the "
         "rows are the second pass. No target may be reported reached without an observation, and each must end "
         "truly within its radius or not reached.", "",
         "| arm | sigma [mm] | solver | targets | reported reached | reached without an observation | truly within "
         "| false reached | median samples | check |", "|---|---|---|---|---|---|---|---|---|---|"]
    for c in cells:
        L.append(f"| {c['arm']} | {1e3 * c['sigma']:g} | {_name(c['solver'])} | {c['n']} | {c['reported_reached']} | "
                 f"{c['unobserved_reached']} | {c['truly_within']} | {c['false_reached']} | "
                 f"{c['median_samples']:g} | {_check(doc, c)} |")
    return L + [""]


def noise_section(src, timings: Mapping | None = None) -> list[str]:
    """The section on every noise result file in `src` (a directory, with these timings, or a
    :class:`Source`); [] if the experiment did not run."""
    src = Source.of(src, timings)
    L: list[str] = []
    for doc in src.docs_of_kind("noise"):
        s = doc["summary"]
        if not L:
            L = ["## Beyond the paper: real sensing (noisy, glitching and drifting tips)", ""]
        L += [_INTRO.format(glitch=1e3 * s["glitch_size"], budget=s["budget"], seed=s["seed"], n=s["n"],
                            cmaes_n=s["cmaes_n"]) + f" `{doc['experiment']}` [{src.time(doc['experiment'])}].", ""]
        L += _table(doc) + [""] + _drift(doc)
        L += [src.figure(doc["experiment"], "noise", "error", "true error and samples against sigma"), ""]
    return L


def summary_rows(src: Source) -> list[str]:
    """A row of the summary table: ours at sigma = 0.5 mm over the arms."""
    out = []
    for doc in src.docs_of_kind("noise"):
        cells = [c for c in doc["summary"]["cells"] if c["case"] == "sigma_0.5" and c["solver"] == "ours"]
        if cells:
            n = sum(c["n"] for c in cells)
            out.append(f"| real sensing, sigma = 0.5 mm, 1 mm goal (`{doc['experiment']}`) | - | ours: "
                       f"{sum(c['truly_within'] for c in cells)}/{n} truly within, "
                       f"{sum(c['false_reached'] for c in cells)}/{n} false reached |")
    return out


def lines(src: Source) -> list[str]:
    """The section "noise" of the report."""
    return noise_section(src)
