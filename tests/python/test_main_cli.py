"""`python -m marl_ik_cpp`: exit code 0 on success, 2 with a clear message on bad arguments."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

FAST = ["--set", "episodes=40", "--quiet", "--threads", "2"]


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "marl_ik_cpp", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=120)


def test_help_and_version_exit_zero():
    assert run("--help").returncode == 0
    out = run("--version")
    assert out.returncode == 0 and out.stdout.strip()
    for sub in (("reproduce", "--help"), ("experiment", "grid", "--help"), ("plot", "--help")):
        assert run(*sub).returncode == 0


def test_experiments_then_plot(tmp_path):
    out = tmp_path / "res"
    r = run("experiment", "grid", "--tilings", "2,4", "--alphas", "0.16", "--goals", "2", "--out", out, *FAST)
    assert r.returncode == 0, r.stderr
    r = run("experiment", "sweep", "--n", "4", "--out", out, "--name", "planar_sweep", *FAST)
    assert r.returncode == 0, r.stderr
    r = run("experiment", "repeat", "--n", "3", "--runs", "2", "--out", out, *FAST)
    assert r.returncode == 0, r.stderr
    r = run("experiment", "ablation", "--goals", "2", "--runs", "1", "--out", out, *FAST)
    assert r.returncode == 0, r.stderr
    for name in ("model_selection", "planar_sweep", "repeatability", "ablation"):
        assert (out / f"{name}.csv").is_file() and (out / f"{name}.json").is_file()
    doc = json.loads((out / "planar_sweep.json").read_text())
    assert len(doc["rows"]) == 4 and doc["rows"][0]["config"]["episodes"] == 40
    r = run("plot", out, "--quiet")
    assert r.returncode == 0, r.stderr
    assert (out / "report.md").is_file() and (out / "planar_sweep_workspace.png").is_file()


def test_sweep_over_a_target_file_and_a_baxter(tmp_path):
    targets = tmp_path / "t.csv"
    targets.write_text("x,y\n0.3,0.2\n-0.4,0.1\n")
    r = run("experiment", "sweep", "--targets", targets, "--out", tmp_path, "--name", "f", *FAST)
    assert r.returncode == 0, r.stderr
    assert len(json.loads((tmp_path / "f.json").read_text())["rows"]) == 2
    r = run("experiment", "sweep", "--robot", "baxter", "--targets", "random:2", "--out", tmp_path, "--name", "b",
            *FAST)
    assert r.returncode == 0, r.stderr


@pytest.mark.parametrize(
    "args, message",
    [
        (("reproduce", "--backend", "mpi"), "invalid choice"),
        (("reproduce", "--threads", "0"), "must be >= 1"),
        (("reproduce", "--ray-address", "auto"), "--ray-address needs --backend ray"),
        (("reproduce", "--seed", "-1"), "--seed must be >= 0"),
        (("experiment", "sweep", "--set", "alpha=5"), "alpha"),
        (("experiment", "sweep", "--set", "no_such_field=1"), "no_such_field"),
        (("experiment", "sweep", "--set", "alpha"), "KEY=VALUE"),
        (("experiment", "sweep", "--robot", "no-such-robot"), "--robot"),
        (("experiment", "sweep", "--targets", "missing.csv"), "target file not found"),
        (("experiment", "sweep", "--robot", "baxter", "--targets", "workspace"), "only for planar"),
        (("experiment", "sweep", "--targets", "random:x"), "random:N"),
        (("experiment", "grid", "--tilings", "a,b"), "integers"),
        (("experiment", "grid", "--alphas", ""), "numbers"),
        (("experiment", "repeat", "--runs", "0"), "must be >= 1"),
        (("experiment", "teleport"), "invalid choice"),
        (("plot", "/no/such/dir"), "not a directory"),
        (("frobnicate",), "invalid choice"),
        ((), "required"),
    ],
)
def test_bad_arguments_exit_two_with_a_message(tmp_path, args, message):
    r = run(*args, cwd=tmp_path)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert message in r.stderr


def test_plot_of_an_empty_directory_exits_two(tmp_path):
    r = run("plot", tmp_path)
    assert r.returncode == 2 and "no result .json" in r.stderr


def test_out_that_is_a_file_exits_two(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    r = run("experiment", "sweep", "--out", f)
    assert r.returncode == 2 and "not a directory" in r.stderr
