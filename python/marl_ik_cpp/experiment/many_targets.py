"""Many targets in sequence (``experiment sequence``): random reachable targets solved in
order by one ``solve_sequence``, samples per target against its index (a learning curve);
CMA-ES and Nelder-Mead solve each target alone (they have no memory), their medians are
flat lines (:mod:`.carryover`).
"""

from __future__ import annotations

from typing import Callable, Sequence

from ..specs import config_dict, robot_from_spec, robot_spec, solver_config
from ..targets import random_reachable
from .carryover import (ALL_PEERS, ROWS, Cases, CarryOverResult, add_arguments, peer_blocks, peers_arg,
                        reproduction_peers, run_carryover, say_solves, sequence_block)
from .registry import Command, Experiment, Figure, Plan, Step, register
from .run import RunOptions, wrote_line

__all__ = ["EXPERIMENT", "many_targets"]


def many_targets(
    robot: str | dict = "baxter",
    *,
    n: int = 300,
    radius: float = 0.008,
    peers: Sequence[str] = ALL_PEERS,
    config=None,
    seed: int = 0,
    target_seed: int | None = None,
    name: str = "many_targets",
    say: Callable[[str], None] | None = None,
    options: RunOptions | None = None,
    **run,
) -> CarryOverResult:
    """`n` random reachable targets (``random_reachable(robot, n, seed=target_seed)``,
    target_seed defaulting to seed) solved in sequence by ours, and one by one by each
    peer. The summary gives the medians over all targets and over the last third. `run`:
    the fields of :class:`RunOptions`, or `options`."""
    opts = RunOptions.build(options, run, "many_targets")
    spec = robot_spec(robot)
    arm = robot_from_spec(spec)
    cfg = solver_config(arm, config, radius=radius)
    c = config_dict(cfg)
    targets = random_reachable(arm, n, seed=seed if target_seed is None else target_seed)
    blocks = [sequence_block(name, {}, spec, c, targets, seed), *peer_blocks(name, {}, spec, c, targets, seed, peers)]
    every, last = Cases(()), Cases((), skip=n - n // 3)

    def add(r: dict) -> None:
        every.add(r)
        last.add(r)

    def summary() -> dict:
        return {"robot": spec, "config": c, "seed": seed, "n": n, "all": every.result(), "last_third": last.result()}

    r = run_carryover(name, "many_targets", blocks, add, summary, opts)
    if say:
        for s in r.summary["last_third"]:
            say(f"{name} {s['solver']}: reached {s['reached']}/{s['n']}, median samples over the last "
                f"{n // 3}: {s['median_samples']}")
    return r


# --------------------------------------------------------------------------- the command line


def _arguments(p) -> None:
    add_arguments(p, robot=True, peers=True, n=300)
    p.add_argument("--name", default=None, help="base name of the output files")


def _command(args, cli) -> CarryOverResult:
    return many_targets(args.robot, n=args.n, radius=args.radius, peers=peers_arg(args, cli), seed=args.seed,
                        name=args.name or "many_targets", say=cli.say, options=cli.options)


def _lines(r: CarryOverResult, args) -> list[str]:
    return [wrote_line(r)]


# --------------------------------------------------------------------------- the reproduction


def _step(robot: str, name: str, radius: float = 0.008):
    def run(plan: Plan) -> CarryOverResult:
        full, quick = reproduction_peers(plan)
        return say_solves(plan, many_targets(robot, n=30 if plan.quick else 300, radius=radius,
                                             peers=quick if plan.quick else full, seed=plan.seed, name=name,
                                             options=plan.options))
    return run


EXPERIMENT = register(Experiment(
    name="many_targets",
    kind="many_targets",
    rows=ROWS,
    section="carry-over",
    figures=(Figure("", "many_targets"),),
    commands=(Command("sequence", "random reachable targets in sequence, against CMA-ES and Nelder-Mead on each "
                      "alone", _arguments, _command, _lines),),
    steps=(Step("baxter_sequence", _step("baxter", "baxter_sequence"), order=101),
           Step("planar_sequence", _step("planar", "planar_sequence"), order=102),
           Step("baxter_sequence_1mm", _step("baxter", "baxter_sequence_1mm", 0.001), order=104, full_only=True)),
    order=51,
))
