"""The report's section "carry-over": learning carried over (beyond the paper;
:mod:`marl_ik_cpp.experiment.trajectory`, :mod:`~marl_ik_cpp.experiment.many_targets` and
:mod:`~marl_ik_cpp.experiment.many_joints`): every result file of those kinds in the directory."""

from __future__ import annotations

from typing import Mapping

from ..display import CARRYOVER_SOLVERS, fmt, solver_order
from ..experiment.many_joints import EXPERIMENT as MANY_JOINTS
from ..experiment.many_targets import EXPERIMENT as MANY_TARGETS
from ..experiment.trajectory import EXPERIMENT as TRAJECTORY
from .source import Source

__all__ = ["carryover_section", "lines"]

_INTRO = ("`Solver.solve_sequence` solves targets in order as one arm would: each starts where the last left the "
          "arm, may first go to the pose of the nearest target solved before, keeps the finish's estimate of how "
          "the tip moves per joint and the learners' weights, and runs the precise pipeline (docs/algorithm.md). "
          "CMA-ES and Nelder-Mead solve each target alone from the rest pose: they have no memory. Samples are FK "
          "evaluations (on a real arm a motion and a measurement each); travel is the sum of |dq|_1 over every "
          "motion [rad]. Medians.")


def _name(solver: str) -> str:
    label = CARRYOVER_SOLVERS.get(solver)
    return label.table if label else solver


def _figures(src: Source, docs: list[dict], kind: str) -> list[str]:
    return [src.figure(doc["experiment"], kind, "", doc["experiment"]) for doc in docs] + [""]


def _trajectories(src: Source, docs: list[dict]) -> list[str]:
    L = ["### Trajectories", "",
         "| robot | radius | path | targets | reached | median samples after the 10th | median travel | "
         "largest error |", "|---|---|---|---|---|---|---|---|"]
    for doc in docs:
        spec, radius = doc["summary"]["robot"], 1000 * doc["summary"]["config"]["target_radius"]
        for c in doc["summary"]["cases"]:
            L.append(f"| {spec.get('kind')} | {radius:g} mm | {c['shape']}, {1000 * c['spacing']:g} mm apart | "
                     f"{c['n']} | {c['reached']} | {fmt(c['median_samples'], '.1f')} | "
                     f"{fmt(c['median_travel'], '.3f')} | {c['max_error_mm']:.2f} mm |")
    return L + [""] + _figures(src, docs, TRAJECTORY.kind)


def _many_targets(src: Source, docs: list[dict]) -> list[str]:
    L = ["### Many targets in sequence", "",
         "| robot | radius | solver | targets | reached | median samples | median samples, last third | "
         "median travel, last third |", "|---|---|---|---|---|---|---|---|"]
    for doc in docs:
        s = doc["summary"]
        last = {c["solver"]: c for c in s["last_third"]}
        for c in s["all"]:
            t = last[c["solver"]]
            L.append(f"| {s['robot'].get('kind')} | {1000 * s['config']['target_radius']:g} mm | "
                     f"{_name(c['solver'])} | {c['n']} | {c['reached']} | "
                     f"{fmt(c['median_samples'], '.0f')} | {fmt(t['median_samples'], '.0f')} | "
                     f"{fmt(t['median_travel'], '.1f')} |")
    return L + [""] + _figures(src, docs, MANY_TARGETS.kind)


def _many_joints(src: Source, docs: list[dict]) -> list[str]:
    L = ["### Many joints", "",
         "Planar arms of 1 m with 6 to 96 joints, 8 mm, the same random reachable targets for every solver.", "",
         "| joints | solver | reached | median samples (reached) | median travel |", "|---|---|---|---|---|"]
    for doc in docs:
        for c in sorted(doc["summary"]["cases"], key=lambda c: (c["joints"],
                                                                solver_order(CARRYOVER_SOLVERS, c["solver"]))):
            L.append(f"| {c['joints']} | {_name(c['solver'])} | {c['reached']}/{c['n']} | "
                     f"{fmt(c['median_samples_reached'], '.0f')} | {fmt(c['median_travel'], '.1f')} |")
    return L + [""] + _figures(src, docs, MANY_JOINTS.kind)


def carryover_section(src, timings: Mapping | None = None) -> list[str]:
    """The report's section on learning carried over: trajectories, many targets in sequence,
    many joints. [] if none ran."""
    src = Source.of(src, timings)
    traj, many, joints = (src.docs_of_kind(e.kind) for e in (TRAJECTORY, MANY_TARGETS, MANY_JOINTS))
    if not (traj or many or joints):
        return []
    L = ["## Beyond the paper: learning carried over", "", _INTRO, ""]
    if traj:
        L += _trajectories(src, traj)
    if many:
        L += _many_targets(src, many)
    if joints:
        L += _many_joints(src, joints)
    return L


def lines(src: Source) -> list[str]:
    return carryover_section(src)
