"""The report's section "why model-free": miscalibrated arms against model-based IK
(:mod:`marl_ik_cpp.experiment.miscalibration`), and the soft rod of :mod:`marl_ik_cpp.soft`.

:func:`miscalibration_section` reads only the miscalibration experiment's result file (and
the figure beside it), as every section does. The soft-rod numbers are measurements quoted
with their command (:data:`SOFT_ROD`, from report/data/soft_rod.json): a PyElastica solve
takes minutes, so no reproduction runs one.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from ..display import MISCALIBRATION_SOLVERS, fmt
from ..experiment.miscalibration import STEP
from .source import Source, load_data

__all__ = ["SOFT_ROD", "leaves_radius", "lines", "miscalibration_section", "soft_rod_section"]

#: The PyElastica soft rod (marl_ik_cpp.soft.ElasticaArm: 20 cm, 2 segments, 4 bending-moment
#: actuators) solved by ours, as measured (report/data/soft_rod.json: the commands, the setting,
#: one solve per goal and target).
SOFT_ROD = load_data("soft_rod")

_NAMES = {name: label.table for name, label in MISCALIBRATION_SOLVERS.items()}
_ARMS = {"baxter": "the Baxter", "continuum": "the continuum arm"}
_MODEL = {"baxter": "the Baxter left arm; model-based: KDL LMA on the nominal chain",
          "continuum": "the STIFF-FLOP-like arm, 3 x 50 mm, 9 chamber lengths; model-based: damped least squares "
                       "on the nominal constant-curvature model"}


def _case(cases: Sequence[Mapping], arm: str, e: float, solver: str) -> Mapping | None:
    for c in cases:
        if c["arm"] == arm and c["perturbation"] == e and c["solver"] == solver:
            return c
    return None


def leaves_radius(cases: Sequence[Mapping], arm: str, perturbations: Sequence[float], key: str) -> float | None:
    """The smallest e at which fewer than half of the model-based answers are within the
    radius (`key`: "within_8mm" or "within_1mm"), or None if none."""
    for e in perturbations:
        c = _case(cases, arm, e, "model_based")
        if c is not None and 2 * c[key] < c["n"]:
            return e
    return None


def _share(c: Mapping | None, key: str) -> str:
    return "-" if c is None else f"{c[key]}/{c['n']}"


def _cost(c: Mapping | None) -> str:
    if c is None:
        return "-"
    return (f"{_share(c, 'within_1mm')} within 1 mm in a median of {fmt(c['samples_median'], '.0f')} samples "
            f"(joint travel {fmt(c['travel_median'], '.3g')})")


def _sentence(cases, arm: str, es: Sequence[float], key: str, radius_text: str) -> str:
    e = leaves_radius(cases, arm, es, key)
    if e is None:
        return (f"On {_ARMS.get(arm, arm)} the model-based answer keeps at least half of the targets within "
                f"{radius_text} at every e up to {es[-1]:g}.")
    mb = _case(cases, arm, e, "model_based")
    k = list(es).index(e)
    before = _case(cases, arm, es[k - 1], "model_based") if k else None
    where = "already at the smallest e, e =" if k == 0 else "at e ="
    text = (f"On {_ARMS.get(arm, arm)} the model-based answer leaves the {radius_text} radius {where} {e:g} "
            f"({_share(mb, key)} within it, median {fmt(mb['error_mm_median'], '.2f')} mm"
            + (f"; at e = {es[k - 1]:g} {_share(before, key)}" if before else "")
            + f"); there ours reaches {_cost(_case(cases, arm, e, 'marl_ik'))}")
    extra = [f"{_NAMES[s]} {_cost(_case(cases, arm, e, s))}" for s in ("model_based_corrected", "broyden", "least_squares",
                                                                          "cmaes") if _case(cases, arm, e, s) is not None]
    return text + ("; " + "; ".join(extra) if extra else "") + "."


def _range(cases, arm: str, es: Sequence[float], solver: str, key: str, spec: str) -> str:
    vals = [c[key] for e in es if (c := _case(cases, arm, e, solver)) is not None and c[key] is not None]
    if not vals:
        return "-"
    lo, hi = min(vals), max(vals)
    return format(lo, spec) if format(lo, spec) == format(hi, spec) else f"{format(lo, spec)} to {format(hi, spec)}"


def _closing(cases, arms, es: Sequence[float], solvers: Sequence[str]) -> str:
    """What the table says, per arm, from the cases: how the open-loop error grows, and the
    cost of each solver that reaches the goal."""
    parts = []
    for arm in arms:
        text = f"On {_ARMS.get(arm, arm)}"
        if "model_based" in solvers:
            first, last = _case(cases, arm, es[0], "model_based"), _case(cases, arm, es[-1], "model_based")
            text += (f" the open-loop model-based error grows from a median {fmt(first['error_mm_median'], '.2f')} mm "
                     f"at e = {es[0]:g} to {fmt(last['error_mm_median'], '.1f')} mm at e = {es[-1]:g}, while")
        n_ours = sum(c["within_1mm"] for e in es if (c := _case(cases, arm, e, "marl_ik")) is not None)
        n_all = sum(c["n"] for e in es if (c := _case(cases, arm, e, "marl_ik")) is not None)
        if n_all:
            text += (f" ours reaches {n_ours}/{n_all} targets within 1 mm over all e, in a median of "
                     f"{_range(cases, arm, es, 'marl_ik', 'samples_median', '.0f')} samples per e")
        others = [f"{_NAMES[x]} {_range(cases, arm, es, x, 'samples_median', '.0f')}"
                  for x in ("broyden", "least_squares", "cmaes", "model_based_corrected") if x in solvers]
        parts.append(text + ("; " + ", ".join(others) + " samples" if others else "") + ".")
    return (" ".join(parts) + " Ours never uses the model: e changes only the arm it learns on. A model-based solver "
            "that may observe the tip and correct needs far fewer samples while its model is roughly right: where "
            "a model exists and the tip can be measured, that is the solver to beat; ours is for the arm without "
            "one, such as the soft rod below.")


def miscalibration_section(src, timings: Mapping | None = None) -> list[str]:
    """The section on the reproduction's miscalibration result file in `src` (a directory, with
    these timings, or a :class:`Source`) and the soft rod; [] if the experiment did not run."""
    src = Source.of(src, timings)
    name = STEP.name
    doc = src.doc(name)
    if doc is None:
        return []
    s, cases = doc["summary"], doc["summary"]["cases"]
    es, solvers = s["perturbations"], s["solvers"]
    radius_mm = 1000 * s["radius"]
    wall = (src.timings.get(name) or {}).get("wall_s")
    L = ["## Beyond the paper: why model-free (miscalibrated arms, a soft rod)", "",
         "A model-based solver is exact on its model; a real arm is not its model. Each *true* arm here is the "
         "nominal arm with its geometry off by a relative error e (`marl_ik_cpp.perturbed_robot`; every error is e "
         "times a uniform draw in [-1, 1)): on the Baxter the joint origins (link lengths and offsets, x (1 + e u) "
         "per component), the axis directions (tilted by e u rad) and the joint zero offsets (e u rad); on the "
         "STIFF-FLOP-like continuum arm the section lengths (x (1 + e u)), the tendon radius and the offset of each "
         "bending plane (e u rad). Targets: random reachable targets of the true arm (uniform actuator values "
         f"within the limits -> its FK), {s['n']} per true arm, {s['draws']} true arm(s) per arm and e (seeds "
         f"{s['seed']} .. {s['seed'] + s['draws'] - 1}, the same draws at every e). Solvers: **ours** learns on the "
         f"true arm, seeing only its tip (`SolverConfig.for_robot(nominal)`, goal {radius_mm:g} mm: the precise "
         "pipeline; the tile coder's ranges come from the nominal model); **model-based** solves on the nominal "
         "model (KDL LMA, position only, for the Baxter; damped least squares on the constant-curvature model for "
         "the continuum arm; 20 random restarts on the model) and its answer is sent to the true arm without "
         "looking, 0 samples; **model-based, corrected** is the strongest fair peer: the same answer, then it "
         f"observes the true tip and steps with the nominal Jacobian until within {radius_mm:g} mm; the model-free "
         "peers search the true arm: **Broyden**, the model-less Broyden controller with restarts (the strongest), "
         "scipy's **least squares** with restarts and **CMA-ES** (PyPI `cmaes`). Samples are tip observations of the true arm; joint "
         "travel is the sum of |dq|_1 of its motions (rad on the Baxter, m of tendon length on the continuum arm). "
         f"We aim at {radius_mm:g} mm because a precise answer is also an 8 mm one, so one run gives both shares "
         "(at the paper's 8 mm the 1 mm share would need a second run)." + (f" [{wall:.1f} s]" if wall else ""),
         ""]
    for arm in s["arms"]:
        L.append(f"**{arm}** ({_MODEL.get(arm, arm)}). Each cell: median tip error on the true arm [mm] "
                 "(90th percentile) · targets within 8 mm · within 1 mm · median samples of the true arm "
                 "(median joint travel)")
        L.append("")
        head = ["e"] + [_NAMES.get(x, x) for x in solvers]
        L.append("| " + " | ".join(head) + " |")
        L.append("|" + "---|" * len(head))
        for e in es:
            cells = [f"{e:g}"]
            for x in solvers:
                c = _case(cases, arm, e, x)
                cells.append("-" if c is None else
                             f"{fmt(c['error_mm_median'], '.2f')} ({fmt(c['error_mm_p90'], '.2f')}) · "
                             f"{_share(c, 'within_8mm')} · {_share(c, 'within_1mm')} · "
                             f"{fmt(c['samples_median'], '.0f')} ({fmt(c['travel_median'], '.3g')})")
            L.append("| " + " | ".join(cells) + " |")
        L.append("")
        if "model_based" in solvers:
            L.append(_sentence(cases, arm, es, "within_8mm", "8 mm"))
            L.append("")
            L.append(_sentence(cases, arm, es, "within_1mm", "1 mm"))
            L.append("")
    L.append(src.figure(name, "miscalibration", "error", "tip error and samples against e"))
    L.append("")
    L.append(_closing(cases, s["arms"], es, solvers))
    L.append("")
    L.extend(soft_rod_section())
    return L


def soft_rod_section() -> list[str]:
    """The PyElastica soft rod: what ours reaches, in how many samples and how long (quoted, see SOFT_ROD)."""
    commands = "; ".join(f"{goal}: `{cmd}`" for goal, cmd in SOFT_ROD["commands"].items())
    L = ["### A soft rod without a model: PyElastica", "",
         "`marl_ik_cpp.soft.ElasticaArm` is a Cosserat rod simulated by PyElastica (20 cm, radius 1 cm, 1 MPa, two "
         "segments with two bending-moment actuators each; docs/arms.md), driven through `Robot.from_function`: "
         "there is no kinematic model to give a model-based solver, and every sample integrates the rod until it "
         f"settles (30 to 50 ms). Measured with {commands} ({SOFT_ROD['setting']}); the reproduction does not "
         "run it. At 8 mm the solver runs the paper's mode, at 1 mm the precise pipeline (docs/algorithm.md):", "",
         "| goal | target [m] | status | error | episodes | samples (fk calls) | rod steps | joint travel | "
         "wall time |",
         "|---|---|---|---|---|---|---|---|---|"]
    for goal, solves in SOFT_ROD["solves"].items():
        for x in solves:
            where = f"| {goal} | ({', '.join(f'{v:.3f}' for v in x['target'])}) |"
            if x["status"] is None:
                L.append(f"{where} fk raised: the rod did not settle (below) | - | - | - | - | - | - |")
                continue
            L.append(f"{where} {x['status']} | {x['error_mm']:.1f} mm | {x['episodes']} | {x['fk_calls']} | "
                     f"{x['rod_steps']} | {x['joint_travel_Nm']:.2f} N m | {x['wall_s']:.1f} s |")

    def medians(goal: str) -> str:
        done = [x for x in SOFT_ROD["solves"][goal] if x["status"] is not None]
        return (f"{len(done)}/{len(SOFT_ROD['solves'][goal])} reached, median "
                f"{np.median([x['fk_calls'] for x in done]):g} samples and "
                f"{np.median([x['wall_s'] for x in done]):.1f} s")

    L += ["", f"At 1 mm: {medians('1 mm')} per target; at 8 mm in the paper's mode: {medians('8 mm')}. "
          "One 1 mm solve ended on the simulator's error: the solve moved the moments to a corner of their limits where the rod, under follower moments, has no rest state (it keeps moving at any time "
          "step), and `fk` raises instead of returning a tip that is not settled; the error ends the solve "
          "(`Robot.from_function`).", ""]
    return L


def lines(src: Source) -> list[str]:
    """The section "miscalibration" of the report."""
    return miscalibration_section(src)
