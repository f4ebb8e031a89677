"""The paper's mode stays bit-identical: solves pinned before the forward-model refactor.

tests/data/paper_regression.json holds, for a few seeds and targets, what the
paper presets returned before the solver gained forward-model interfaces,
precision stages and carried-over learning. Every float is stored as
float.hex(), so the comparison is exact.
"""

import json
from pathlib import Path

import numpy as np
import pytest

import marl_ik_cpp as mik

DATA = json.loads((Path(__file__).parents[1] / "data" / "paper_regression.json").read_text())


def _case(name):
    planar = mik.Robot.planar(n_joints=6, length=1.0)
    if name == "planar":
        return planar, mik.SolverConfig.paper_planar()
    if name == "baxter":
        return mik.Robot.baxter_left_arm(), mik.SolverConfig.paper_baxter()
    cfg = mik.SolverConfig.paper_planar().replace(trace_mode=mik.TraceMode.accumulating, reward_guided=False,
                                                  episodes=60)
    return planar, cfg


@pytest.mark.parametrize("name", [k for k in DATA if not k.startswith("_")])
def test_paper_presets_give_the_pinned_results_bit_for_bit(name):
    robot, cfg = _case(name)
    solver = mik.Solver(robot, cfg)
    for row in DATA[name]:
        target = np.array([float.fromhex(v) for v in row["target"]])
        res = solver.solve(target, seed=row["seed"])
        assert res.status.name == row["status"]
        assert [float(v).hex() for v in res.q] == row["q"]
        assert float(res.error).hex() == row["error"]
        assert (res.episodes, res.actions, res.fk_evaluations, res.goal_hits) == (
            row["episodes"], row["actions"], row["fk_evaluations"], row["goal_hits"])
        assert float(res.history["accumulated_reward"].sum()).hex() == row["accumulated_reward_sum"]
