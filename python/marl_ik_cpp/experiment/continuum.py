"""The continuum-arm experiment of the reproduction (beyond the paper; issue 10).

:func:`continuum_sweep` solves random reachable targets (uniform actuator values
within the limits -> FK, :func:`marl_ik_cpp.targets.random_reachable`) on the
continuum presets with ``SolverConfig.for_robot(arm)`` and the paper's 8 mm goal,
through :func:`~.sweep.workspace_sweep`: the rows, files, resume and seeds are those of
every other experiment, and so are its figures (those of a sweep, with the arm's shapes).
The reproduction runs one sweep per preset (``continuum_<preset>``) and times a typical
solve of each; the report's section "arms" shows them.
"""

from __future__ import annotations

from typing import Sequence

from ..rows import SOLVER_ROWS
from .registry import Experiment, Plan, Step, register
from .run import RunOptions
from .sweep import FIGURES, SweepResult, workspace_sweep

__all__ = ["CONTINUUM_ARMS", "EXPERIMENT", "continuum_name", "continuum_sweep"]

#: The presets of the experiment: the STIFF-FLOP-like 3 x 50 mm arm (9 chamber lengths)
#: and the 3-section arm of 40 mm sections bent by (theta, phi).
CONTINUUM_ARMS = ("stiff_flop", "3x40")


def continuum_name(preset: str) -> str:
    """The experiment name (and file stem) of a preset's sweep: continuum_<preset>."""
    return f"continuum_{preset}"


def continuum_sweep(arms: Sequence[str] = CONTINUUM_ARMS, *, n: int = 200, seed: int = 0,
                    options: RunOptions | None = None, **run) -> dict[str, SweepResult]:
    """One :func:`~.sweep.workspace_sweep` per preset on ``n`` random reachable targets
    (``random_reachable(arm, n, seed=seed)``) with ``SolverConfig.for_robot(arm)``; `run`:
    the fields of :class:`RunOptions` (backend, threads, progress, out_dir, resume, ...), or
    `options`. Returns {preset: result}."""
    opts = RunOptions.build(options, run, "continuum_sweep")
    return {preset: workspace_sweep({"kind": "continuum", "preset": preset}, n=n, seed=seed,
                                    name=continuum_name(preset), options=opts)
            for preset in arms}


def _step(preset: str):
    def run(plan: Plan) -> SweepResult:
        res = continuum_sweep((preset,), n=50 if plan.quick else 200, seed=plan.seed, options=plan.options)[preset]
        s = res.summary
        plan.say(f"{res.name}: reached {s['reached']}/{s['n']} within {1000 * s['config']['target_radius']:g} mm, "
                 f"converged {s['converged']}, mean episodes {s['episodes_mean'] or 0:.1f}  [{res.wall_time:.1f} s]")
        return res
    return run


EXPERIMENT = register(Experiment(
    name="continuum",
    kind="workspace_sweep",
    rows=SOLVER_ROWS,
    section="arms",
    figures=FIGURES,
    steps=tuple(Step(continuum_name(p), _step(p), order=80 + k, example=True) for k, p in enumerate(CONTINUUM_ARMS)),
    order=70,
))
