"""The numbered Python examples run and print their results."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).parents[2] / "examples").glob("*.py"))
#: Example 4 drives a PyElastica rod (the soft extra, ~50 ms per fk call): one episode of one
#: target only, so it reports a status without waiting for convergence
#: (tests/python/test_soft.py checks that a solve on the rod reaches its target).
SOFT = "04_soft_rod_pyelastica.py"
#: Example 5 trains agents through marl_ik_cpp.envs (the envs extra).
ENVS = "05_agents_in_pettingzoo_env.py"
#: Example 6 drives a MuJoCo arm (the sim extra): 3 of its 20 targets
#: (tests/python/test_sim.py solves all 20 and checks how many are reached).
MUJOCO = "06_mujoco_arm.py"
ARGS = {SOFT: ["--targets", "1", "--episodes", "1"], MUJOCO: ["--targets", "3"]}
EXPECT = {SOFT: "fk calls", MUJOCO: "misses the simulated arm by a median"}


def test_there_are_python_examples() -> None:
    assert [p.name for p in EXAMPLES] == ["01_solve_planar.py", "02_solve_many_baxter.py", "03_continuum_arm.py",
                                          SOFT, ENVS, MUJOCO]


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.name)
def test_example_runs_and_reports_a_status(script: Path) -> None:
    if script.name == SOFT and importlib.util.find_spec("elastica") is None:
        pytest.skip("needs the soft extra: pip install 'marl_ik_cpp[soft]'")
    if script.name == ENVS and importlib.util.find_spec("pettingzoo") is None:
        pytest.skip("needs the envs extra: pip install 'marl_ik_cpp[envs]'")
    if script.name == MUJOCO and importlib.util.find_spec("mujoco") is None:
        pytest.skip("needs the sim extra: pip install 'marl_ik_cpp[sim]'")
    done = subprocess.run([sys.executable, str(script), *ARGS.get(script.name, [])], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert EXPECT.get(script.name, "converged") in done.stdout
