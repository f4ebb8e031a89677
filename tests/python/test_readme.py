"""The README's Python example runs as printed (but for the line that loads a user's own
URDF file, which a clone does not have) and its comments' numbers hold."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[2] / "README.md"


def python_example() -> str:
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.S)
    assert blocks, "README.md has no ```python block"
    return blocks[0]


def test_the_readme_python_example_runs_and_its_numbers_hold(tmp_path, monkeypatch, capsys) -> None:
    code = python_example()
    user_urdf = 'other = mik.Robot.from_urdf("arm.urdf", base_link="base", tip_link="tool0")\n'
    assert user_urdf in code
    monkeypatch.chdir(tmp_path)  # solver.save("baxter.solver") writes here
    scope: dict = {}
    exec(compile(code.replace(user_urdf, ""), str(README), "exec"), scope)  # noqa: S102
    out = capsys.readouterr().out
    assert out.startswith("converged 0.0052")  # the comment says converged 0.0053 [m]
    assert "status=reached" in out and "error=0.631 mm" in out  # the comment: reached, 0.631 mm
    assert scope["res"].fk_evaluations == 12 and scope["res"].stages == 0
    assert len(scope["runs"]) == 50 and sum(r.reached for r in scope["runs"]) == 50  # seed 0, deterministic
    assert (tmp_path / "baxter.solver").is_file()
    loaded = scope["mik"].Solver.load("baxter.solver")
    assert loaded.solve_sequence(scope["targets"][:3], seed=1)[0].reached


@pytest.mark.parametrize("needle", ["solve_sequence", "for_robot", "from_function", "continuum_preset"])
def test_the_readme_example_shows_each_way_in(needle: str) -> None:
    assert needle in python_example()
