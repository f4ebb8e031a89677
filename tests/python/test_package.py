"""Tests of the package as installed: one version source, the public names,
docstrings, the typing stub and the marl_ik executable."""

from __future__ import annotations

import inspect
import subprocess
import sys
from pathlib import Path

import pytest

import marl_ik_cpp as mik

from _cli import marl_ik_executable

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
    exe = marl_ik_executable()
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
            assert f"class {name}" in text or f"def {name}(" in text, name  # classes and functions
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


# --------------------------------------------------------------------------- extras and the generated stub


def test_pip_install_needs_only_numpy_and_each_feature_is_an_extra() -> None:
    with PYPROJECT.open("rb") as f:
        project = tomllib.load(f)["project"]
    assert project["dependencies"] == ["numpy>=1.22"]
    extras = project["optional-dependencies"]
    assert extras["plot"] == ["matplotlib>=3.5"] and extras["progress"] == ["tqdm>=4.60"]
    assert extras["ray"] == ["ray[default]>=2.9"] and extras["all"] == ["marl_ik_cpp[plot,progress,ray,peers]"]
    assert extras["peers"] == ["cmaes>=0.10", "scipy>=1.7"]
    assert extras["sim"] == ["mujoco>=3"] and "sim" in extras["test"][-1]  # CI runs tests/python/test_sim.py
    assert any(r.startswith("pybind11-stubgen") for r in extras["test"])


# Blocks the optional packages in the child: importing them raises ImportError.
_WITHOUT_EXTRAS = """
import sys
for name in ("matplotlib", "tqdm", "ray"):
    sys.modules[name] = None
import marl_ik_cpp, marl_ik_cpp.experiment, marl_ik_cpp.report
from marl_ik_cpp.__main__ import main
from marl_ik_cpp.backends import Task, run_tasks
from marl_ik_cpp.specs import robot_spec
spec, cfg = robot_spec("planar"), marl_ik_cpp.SolverConfig.paper_planar().replace(episodes=5).to_dict()
rows = run_tasks([Task(spec, cfg, [0.4, 0.2, 0.0], 1)], progress=True)  # no tqdm: no bar, no error
assert rows[0]["seed"] == 1
def code(argv):
    try:
        return main(argv)
    except SystemExit as e:  # an argument error: exit code 2
        return e.code
out = sys.argv[1]
assert code(["experiment", "sweep", "--n", "3", "--set", "episodes=5", "--out", out]) == 0
print("plot:", code(["plot", out]))
print("ray:", code(["experiment", "sweep", "--n", "3", "--backend", "ray", "--out", out]))
assert "matplotlib" not in sys.modules or sys.modules["matplotlib"] is None
"""


def test_the_package_works_without_its_extras_and_names_the_extra_a_command_needs(tmp_path) -> None:
    r = subprocess.run([sys.executable, "-c", _WITHOUT_EXTRAS, str(tmp_path)], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    assert "plot: 2" in r.stdout and "pip install 'marl_ik_cpp[plot]'" in r.stderr, (r.stdout, r.stderr)
    assert "ray: 2" in r.stdout and "pip install 'marl_ik_cpp[ray]'" in r.stderr, (r.stdout, r.stderr)
    assert (tmp_path / "workspace_sweep.json").is_file()
    assert "Traceback" not in r.stderr


def test_the_committed_stub_is_what_the_generator_gives() -> None:
    pytest.importorskip("pybind11_stubgen", reason="the stub generator is in the [test] extra")
    script = PYPROJECT.parent / "scripts" / "generate_stub.py"
    r = subprocess.run([sys.executable, str(script), "--check"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, f"run python scripts/generate_stub.py\n{r.stdout[-4000:]}{r.stderr}"


def test_the_stub_carries_every_config_fields_type_and_doc() -> None:
    text = (PYPROJECT.parent / "python" / "marl_ik_cpp" / "_core.pyi").read_text()
    cls = text[text.index("class SolverConfig"):]
    cfg = mik.SolverConfig()
    python_type = {bool: "bool", int: "int", float: "float"}
    for name in mik.SolverConfig.field_names():
        doc = getattr(mik.SolverConfig, name).__doc__.strip()
        value = getattr(cfg, name)
        at = cls.index(f"    def {name}(self) -> ")
        signature = cls[at: cls.index(":\n", at)]
        if type(value) in python_type:
            assert signature.endswith(f"-> {python_type[type(value)]}"), signature
        else:
            assert type(value).__name__ in signature, signature
        assert doc and doc in cls[at: at + len(signature) + 40 + len(doc)], name
