"""Many joints (``experiment joints``): planar arms of 6 to 96 joints (1 m), per target in
the paper's mode and in the precise pipeline, in sequence, and the peers (:mod:`.carryover`).
"""

from __future__ import annotations

import time
from typing import Callable, Sequence

from ..specs import config_dict, robot_from_spec, robot_spec, solver_config
from ..targets import random_reachable
from .arguments import int_list
from .carryover import (ALL_PEERS, ROWS, Cases, CarryOverResult, add_arguments, peer_blocks, peers_arg,
                        per_target_block, reproduction_peers, run_carryover, say_solves, sequence_block)
from .registry import Command, Experiment, Figure, Plan, Step, register
from .run import RunOptions, wrote_line

__all__ = ["EXPERIMENT", "many_joints"]


def many_joints(
    joints: Sequence[int] = (6, 12, 24, 48, 96),
    *,
    n: int = 40,
    radius: float = 0.008,
    peers: Sequence[str] = ALL_PEERS,
    seed: int = 0,
    name: str = "many_joints",
    say: Callable[[str], None] | None = None,
    options: RunOptions | None = None,
    **run,
) -> CarryOverResult:
    """Planar arms of each joint count, total length 1 m, `n` random reachable targets
    each: ours per target in the paper's mode (``marl_ik``, SolverConfig.for_robot) and
    in the precise pipeline (``marl_ik_precise``, ``mode = "precise"``), ours in sequence, and
    the peers. `say`
    gets a line per arm as it is done; `run`: the fields of :class:`RunOptions`, or `options`."""
    t0 = time.perf_counter()
    opts = RunOptions.build(options, run, "many_joints")
    blocks, per_arm = [], {}
    for k in joints:
        spec = robot_spec(f"planar:{int(k)}:1.0")
        arm = robot_from_spec(spec)
        cfg = solver_config(arm, radius=radius)
        c = config_dict(cfg)
        precise = config_dict(cfg.replace(mode="precise"))
        targets = random_reachable(arm, n, seed=seed)
        labels = {"joints": int(k)}
        arm_blocks = [per_target_block(name, labels, spec, c, targets, seed, "marl_ik"),
                      per_target_block(name, labels, spec, precise, targets, seed, "marl_ik_precise"),
                      sequence_block(name, labels, spec, c, targets, seed),
                      *peer_blocks(name, labels, spec, c, targets, seed, peers)]
        blocks += arm_blocks
        per_arm[int(k)] = sum(len(b) for b in arm_blocks)
    cases = Cases(("joints",))
    done = dict.fromkeys(per_arm, 0)

    def add(r: dict) -> None:
        cases.add(r)
        done[r["joints"]] += 1
        if say and done[r["joints"]] == per_arm[r["joints"]]:
            say(f"{name} {r['joints']} joints: done [{time.perf_counter() - t0:.1f} s]")

    def summary() -> dict:
        return {"seed": seed, "n": n, "joints": [int(k) for k in joints], "cases": cases.result()}

    return run_carryover(name, "many_joints", blocks, add, summary, opts)


# --------------------------------------------------------------------------- the command line


def _arguments(p) -> None:
    add_arguments(p, robot=False, peers=True, n=40)
    p.add_argument("--joints", type=int_list, default=[6, 12, 24, 48, 96], help="e.g. 6,12,24,48,96")
    p.add_argument("--name", default=None, help="base name of the output files")


def _command(args, cli) -> CarryOverResult:
    return many_joints(args.joints, n=args.n, radius=args.radius, peers=peers_arg(args, cli), seed=args.seed,
                       name=args.name or "many_joints", say=cli.say, options=cli.options)


def _lines(r: CarryOverResult, args) -> list[str]:
    return [wrote_line(r)]


# --------------------------------------------------------------------------- the reproduction


def _reproduce(plan: Plan) -> CarryOverResult:
    full, _ = reproduction_peers(plan)
    return say_solves(plan, many_joints(n=20, peers=full, seed=plan.seed, name="many_joints", options=plan.options))


EXPERIMENT = register(Experiment(
    name="many_joints",
    kind="many_joints",
    rows=ROWS,
    section="carry-over",
    figures=(Figure("", "many_joints"),),
    commands=(Command("joints", "planar arms of 6 to 96 joints: per-target, precise and sequence modes against the "
                      "peers", _arguments, _command, _lines),),
    steps=(Step("many_joints", _reproduce, order=105, full_only=True),),
    order=52,
))
