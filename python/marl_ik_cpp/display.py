"""How numbers and solvers are shown: the one home of the number formats and solver labels
that the report, the figures, the command line and the benchmarks print.

- :func:`fmt` and :func:`pm`: a number that may be missing (None) in a format spec, and a
  mean ± sd.
- :data:`CARRYOVER_SOLVERS`, :data:`MISCALIBRATION_SOLVERS` and :data:`NOISE_SOLVERS`: the solvers of the rows
  (by their ``solver`` label) with their names in tables and legends and their colours.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["CARRYOVER_SOLVERS", "MISCALIBRATION_SOLVERS", "NOISE_SOLVERS", "SolverLabel", "fmt", "pm", "solver_order"]


def fmt(value, spec: str = ".2f", none: str = "-") -> str:
    """`value` in the format `spec`, or `none` when it is None (a statistic of no rows)."""
    return none if value is None else format(value, spec)


def pm(mean, sd, unit: str = " mm") -> str:
    """"mean ± sd unit" to two decimals, or "-" without a mean."""
    return "-" if mean is None else f"{mean:.2f} ± {sd:.2f}{unit}"


@dataclass(frozen=True)
class SolverLabel:
    """How one solver of a row is named: in a report table, in a figure's legend, and its
    colour (and marker) in the figures."""

    table: str
    legend: str
    color: str
    marker: str = "o"


#: The solvers of the carry-over experiments (trajectory, many_targets, many_joints), in the
#: order their tables list them.
CARRYOVER_SOLVERS = {
    "marl_ik_sequence": SolverLabel("ours, in sequence", "ours, in sequence", "#225ea8"),
    "marl_ik": SolverLabel("ours, per target (paper's mode)", "ours, per target (paper)", "#7fcdbb"),
    "marl_ik_precise": SolverLabel("ours, per target (precise pipeline)", "ours, per target (precise)", "#41b6c4"),
    "broyden_sequence": SolverLabel("Broyden controller with a memory of solved poses, in sequence",
                                    "Broyden, in sequence (memory)", "#e7298a"),
    "broyden": SolverLabel("Broyden controller with restarts (each target alone)", "Broyden", "#a6761d"),
    "least_squares": SolverLabel("scipy least_squares with restarts (each target alone)", "least squares", "#666666"),
    "cmaes": SolverLabel("CMA-ES (each target alone)", "CMA-ES", "#d95f0e"),
    "nelder_mead": SolverLabel("Nelder-Mead (each target alone)", "Nelder-Mead", "#756bb1"),
}

#: The solvers of the miscalibration experiment.
MISCALIBRATION_SOLVERS = {
    "marl_ik": SolverLabel("ours", "ours (model-free, learns on the true arm)", "#1a9850", "o"),
    "model_based": SolverLabel("model-based", "model-based (nominal model, applied blind)", "#d73027", "s"),
    "model_based_corrected": SolverLabel("model-based, corrected", "model-based, corrected on the observed tip",
                                         "#fc8d59", "^"),
    "broyden": SolverLabel("Broyden", "Broyden controller (model-free)", "#7b3294", "v"),
    "least_squares": SolverLabel("least squares", "scipy least_squares (model-free)", "#666666", "P"),
    "cmaes": SolverLabel("CMA-ES", "CMA-ES (model-free)", "#4575b4", "D"),
}

#: The solvers of the noise experiment.
NOISE_SOLVERS = {
    "ours": SolverLabel("ours", "ours", "#1a9850", "o"),
    "broyden": SolverLabel("Broyden", "Broyden controller with restarts", "#7b3294", "v"),
    "cmaes": SolverLabel("CMA-ES", "CMA-ES", "#4575b4", "D"),
}


def solver_order(labels: dict, name: str) -> int:
    """The position of solver `name` in a label table (unknown solvers last)."""
    return list(labels).index(name) if name in labels else 9
