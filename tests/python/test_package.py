"""Tests of the package as installed: one version source, the public names,
docstrings, the typing stub and the marl_ik executable."""

from __future__ import annotations

import inspect
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import marl_ik_cpp as mik

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.9 and 3.10
    tomllib = pytest.importorskip("tomli")

PYPROJECT = Path(__file__).resolve().parents[2] / "pyproject.toml"


def pyproject_version() -> str:
    with PYPROJECT.open("rb") as f:
        return str(tomllib.load(f)["project"]["version"])


def test_version_equals_pyproject() -> None:
    assert mik.__version__ == pyproject_version()
    assert mik._core.__version__ == mik.__version__


def test_marl_ik_executable_reports_the_same_version() -> None:
    exe = shutil.which("marl_ik")
    if exe is None:
        pytest.skip("the marl_ik executable is not on PATH")
    out = subprocess.run([exe, "--version"], capture_output=True, text=True, timeout=30, check=True)
    assert out.stdout.strip() == f"marl_ik {mik.__version__}"


def test_python_module_command_line_reports_the_same_version() -> None:
    out = subprocess.run([sys.executable, "-m", "marl_ik_cpp", "--version"], capture_output=True, text=True,
                         timeout=60, check=True)
    assert out.stdout.strip() == mik.__version__


def test_all_names_are_importable() -> None:
    assert len(mik.__all__) == len(set(mik.__all__))
    for name in mik.__all__:
        assert hasattr(mik, name), name
    namespace: dict[str, object] = {}
    exec("from marl_ik_cpp import *", namespace)
    assert set(mik.__all__) <= set(namespace)


def test_all_lists_every_public_class_of_the_core() -> None:
    public = {name for name, obj in vars(mik._core).items() if inspect.isclass(obj) and not name.startswith("_")}
    assert public <= set(mik.__all__)


def test_every_public_class_has_a_docstring() -> None:
    for name in mik.__all__:
        obj = getattr(mik, name)
        if inspect.isclass(obj):
            assert obj.__doc__ and obj.__doc__.strip(), name


def test_module_and_targets_have_docstrings() -> None:
    from marl_ik_cpp import targets

    assert mik.__doc__ and mik.__doc__.strip()
    assert mik._core.__doc__ and mik._core.__doc__.strip()
    assert targets.random_reachable.__doc__


def test_package_ships_a_typing_stub_and_py_typed() -> None:
    package = Path(mik.__file__).parent
    assert (package / "py.typed").is_file()
    stub = package / "_core.pyi"
    assert stub.is_file()
    text = stub.read_text()
    for name in mik.__all__:
        if name not in ("__version__", "targets"):  # targets is a Python module, not in _core
            assert f"class {name}" in text, name
    assert "def status_name" in text


def test_random_reachable_targets_are_reproducible_and_reachable(
    planar_robot: mik.Robot, baxter_robot: mik.Robot
) -> None:
    import numpy as np

    from marl_ik_cpp.targets import random_reachable

    a = random_reachable(baxter_robot, 4, seed=3)
    assert a.shape == (4, 3)
    assert np.array_equal(a, random_reachable(baxter_robot, 4, seed=3))
    assert not np.array_equal(a, random_reachable(baxter_robot, 4, seed=4))
    planar = random_reachable(planar_robot, 5, seed=0)
    assert planar.shape == (5, 3)
    assert np.all(planar[:, 2] == 0.0)
    assert np.all(np.linalg.norm(planar, axis=1) <= 1.0 + 1e-12)
    assert random_reachable(planar_robot, 0).shape == (0, 3)
    with pytest.raises(ValueError, match=r"^n must be >= 0, got -1"):
        random_reachable(planar_robot, -1)
