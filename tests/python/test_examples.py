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
ARGS = {SOFT: ["--targets", "1", "--episodes", "1"]}
EXPECT = {SOFT: "fk calls"}


def test_there_are_python_examples() -> None:
    assert [p.name for p in EXAMPLES] == ["01_solve_planar.py", "02_solve_many_baxter.py", "03_continuum_arm.py",
                                          SOFT, ENVS]


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.name)
def test_example_runs_and_reports_a_status(script: Path) -> None:
    if script.name == SOFT and importlib.util.find_spec("elastica") is None:
        pytest.skip("needs the soft extra: pip install 'marl_ik_cpp[soft]'")
    if script.name == ENVS and importlib.util.find_spec("pettingzoo") is None:
        pytest.skip("needs the envs extra: pip install 'marl_ik_cpp[envs]'")
    done = subprocess.run([sys.executable, str(script), *ARGS.get(script.name, [])], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert EXPECT.get(script.name, "converged") in done.stdout
