"""`python -m marl_ik_cpp`: exit code 0 on success, 2 with a clear message on bad arguments."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

import marl_ik_cpp as mik

from _cli import marl_ik_executable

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


# --------------------------------------------------------------------------- errors of the solver: "error: ..." and 2


def _bad_input(tmp_path, kind: str) -> tuple:
    """(command line, expected message) of a bad input of the given kind."""
    if kind == "missing_urdf":
        return (("--robot", tmp_path / "no_such_arm.urdf", "--base-link", "base", "--tip-link", "tool0"),
                f"URDF file not found: '{tmp_path / 'no_such_arm.urdf'}'")
    if kind == "malformed_urdf":
        (tmp_path / "broken.urdf").write_text("<robot name='x'><link name=")
        return (("--robot", tmp_path / "broken.urdf", "--base-link", "base", "--tip-link", "tip"),
                f"failed to parse URDF '{tmp_path / 'broken.urdf'}'")
    if kind == "unknown_tip":
        (tmp_path / "baxter.urdf").write_text(mik.Robot.baxter_left_arm_urdf())
        return (("--robot", tmp_path / "baxter.urdf", "--base-link", "base", "--tip-link", "tool0"),
                "tip_link 'tool0' is not a link of")
    if kind == "unknown_base":
        (tmp_path / "baxter.urdf").write_text(mik.Robot.baxter_left_arm_urdf())
        return (("--robot", tmp_path / "baxter.urdf", "--base-link", "world", "--tip-link", "left_wrist"),
                "links: base, left_arm_mount")
    if kind == "targets_bad_row":
        (tmp_path / "bad.csv").write_text("x,y\n0.1,0.2\n0.3,oops\n")
        return ("--targets", tmp_path / "bad.csv"), "bad.csv:3: column 'y': 'oops' is not a number"
    if kind == "targets_bad_shape":
        (tmp_path / "wide.csv").write_text("0.1,0.2,0.3,0.4\n")
        return ("--targets", tmp_path / "wide.csv"), ("wide.csv:1: a target has 2 (x,y), 3 (x,y,z) or 7 "
                                                      "(x,y,z,qw,qx,qy,qz) values, got 4")
    if kind == "targets_poses":
        (tmp_path / "poses.csv").write_text("x,y,z,qw,qx,qy,qz\n0.5,0.3,0,1,0,0,0\n")
        return ("--targets", tmp_path / "poses.csv"), "poses.csv holds poses (x,y,z,qw,qx,qy,qz)"
    if kind == "targets_bad_quaternion":
        (tmp_path / "q.csv").write_text("x,y,z,qw,qx,qy,qz\n0.5,0.3,0,1,0,0,0\n0.5,0.3,0,1,1,0,0\n")
        return ("--targets", tmp_path / "q.csv"), "q.csv:3: quaternion (w, x, y, z) must be a unit quaternion"
    if kind == "targets_not_finite":
        (tmp_path / "nan.csv").write_text("0.1,nan\n")
        return ("--targets", tmp_path / "nan.csv"), "nan.csv:1: value 2: 'nan' is not a finite number"
    if kind == "targets_bad_json":
        (tmp_path / "t.json").write_text("[[0.1, 0.2],")
        return ("--targets", tmp_path / "t.json"), "--targets:"
    if kind == "targets_empty":
        (tmp_path / "empty.csv").write_text("x,y\n")
        return ("--targets", tmp_path / "empty.csv"), "empty.csv: no targets after the header"
    raise AssertionError(kind)


@pytest.mark.parametrize("kind", ["missing_urdf", "malformed_urdf", "unknown_tip", "unknown_base", "targets_bad_row",
                                  "targets_bad_shape", "targets_poses", "targets_bad_quaternion",
                                  "targets_not_finite", "targets_bad_json", "targets_empty"])
def test_bad_inputs_print_the_error_and_exit_two(tmp_path, kind):
    args, message = _bad_input(tmp_path, kind)
    r = run("experiment", "sweep", *args, "--out", tmp_path / "out", *FAST, cwd=tmp_path)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert r.stderr.startswith("error: ") and message in r.stderr, r.stderr
    assert "Traceback" not in r.stderr and "usage:" not in r.stderr
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


@pytest.mark.parametrize(
    "setting, message",
    [
        ("episodes=0", "episodes must be >= 1, got 0"),
        ("steps=0", "steps must be >= 1"),
        ("tilings=0", "tilings must be >= 1"),
        ("alpha=0", "alpha"),
        ("alpha=1.5", "alpha"),
        ("epsilon=1.5", "epsilon"),
        ("gamma=-0.1", "gamma"),
        ("lambda_=2", "lambda"),
        ("target_radius=0", "target_radius"),
        ("tiles=[0,6,20]", "tile"),
        ("actions=[]", "action"),
        ("trace_mode=sticky", "trace_mode must be one of"),
    ],
)
def test_out_of_range_config_overrides_exit_two(tmp_path, setting, message):
    r = run("experiment", "sweep", "--n", "2", "--set", setting, "--quiet", "--out", tmp_path, cwd=tmp_path)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert r.stderr.startswith(f"error: --set {setting}: ") and message in r.stderr, r.stderr
    assert "Traceback" not in r.stderr


@pytest.mark.parametrize("exc", [ValueError("bad value from the core"), RuntimeError("the core failed"),
                                 FileNotFoundError("URDF file not found: 'x.urdf'")])
def test_errors_raised_while_running_print_error_and_exit_two(monkeypatch, capsys, tmp_path, exc):
    from marl_ik_cpp import __main__ as cli
    from marl_ik_cpp.experiment import sweep as ex

    def fail(*a, **k):
        raise exc

    monkeypatch.setattr(ex, "workspace_sweep", fail)
    assert cli.main(["experiment", "sweep", "--quiet", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err == f"error: {exc}\n"


def test_ctrl_c_exits_130_with_a_resume_hint(monkeypatch, capsys, tmp_path):
    from marl_ik_cpp import __main__ as cli
    from marl_ik_cpp.experiment import sweep as ex

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(ex, "workspace_sweep", interrupted)
    argv = ["experiment", "sweep", "--n", "5", "--quiet", "--out", str(tmp_path / "my out")]
    assert cli.main(argv) == 130
    err = capsys.readouterr().err
    assert "interrupted: the rows done so far are kept in" in err
    assert f"python -m marl_ik_cpp experiment sweep --n 5 --quiet --out '{tmp_path / 'my out'}' --resume" in err


def test_resume_is_an_option_of_reproduce_and_experiment():
    for sub in (("reproduce", "--help"), ("experiment", "sweep", "--help"), ("experiment", "grid", "--help")):
        r = run(*sub)
        assert r.returncode == 0 and "--resume" in r.stdout


# --------------------------------------------------------------------------- the same robot, config and flags as marl_ik


def _marl_ik(*args, cwd=None):
    exe = marl_ik_executable()
    return subprocess.run([exe, *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=120)


def _python_config(tmp_path, *robot_args) -> dict:
    r = run("experiment", "sweep", *robot_args, "--targets", "random:1", "--set", "episodes=1", "--quiet", "--threads",
            "1", "--out", tmp_path / "py", "--name", "c", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    return json.loads((tmp_path / "py" / "c.json").read_text())["rows"][0]["config"]


def _cpp_config(tmp_path, target, *robot_args) -> dict:
    r = _marl_ik("solve", *robot_args, "--target", *target, "--set", "episodes=1", "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)["config"]


def test_a_urdf_arm_gets_the_same_config_from_both_command_lines(tmp_path):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(mik.Robot.baxter_left_arm_urdf())
    robot = ("--robot", urdf, "--base-link", "base", "--tip-link", "left_wrist")
    py = _python_config(tmp_path, *robot)
    assert py == _cpp_config(tmp_path, (0.6, 0.5, 0.2), *robot)
    for_robot = mik.SolverConfig.for_robot(mik.Robot.from_urdf(str(urdf), base_link="base", tip_link="left_wrist"))
    assert py == json.loads(for_robot.replace(episodes=1).to_json())


def test_planar_6_2_gets_r_max_2_from_both_command_lines(tmp_path):
    py = _python_config(tmp_path, "--robot", "planar:6:2.0")
    assert py == _cpp_config(tmp_path, (0.5, 0.3), "--robot", "planar:6:2.0")
    assert py["r_max"] == mik.Robot.planar(n_joints=6, length=2.0).reach and abs(py["r_max"] - 2.0) < 1e-12
    assert _python_config(tmp_path, "--robot", "planar", "--joints", "6", "--length", "2") == py  # the aliases


def test_set_r_min_above_the_presets_r_max_then_r_max_works_in_both(tmp_path):
    args = ("--robot", "planar", "--set", "r_min=1.5", "--set", "r_max=2")
    r = run("experiment", "sweep", *args, "--n", "2", "--set", "episodes=2", "--quiet", "--threads", "1", "--out",
            tmp_path / "py", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    c = _marl_ik("solve", *args, "--target", "0.5", "0.3", "--episodes", "2", "--json", cwd=tmp_path)
    assert c.returncode == 0, c.stderr
    assert (json.loads(c.stdout)["config"]["r_min"], json.loads(c.stdout)["config"]["r_max"]) == (1.5, 2.0)


def test_both_command_lines_read_the_same_target_files(tmp_path):
    (tmp_path / "t.txt").write_text("\ufeff# no header\n0.3 0.2\n-0.4 0.1\n")
    r = run("experiment", "sweep", "--targets", tmp_path / "t.txt", "--out", tmp_path, "--name", "f", *FAST)
    assert r.returncode == 0, r.stderr
    rows = json.loads((tmp_path / "f.json").read_text())["rows"]
    c = _marl_ik("sweep", "--robot", "planar", "--targets", tmp_path / "t.txt", "--out", tmp_path / "c.csv",
                 "--set", "episodes=40")
    assert c.returncode == 0, c.stderr
    cpp_rows = (tmp_path / "c.csv").read_text().splitlines()[1:]
    assert [r["target"] for r in rows] == [[float(v) for v in line.split(",")[1:4]] for line in cpp_rows]
    (tmp_path / "bad.csv").write_text("0.1,0.2,0.3\n0.4,0.5\n")
    py_bad = run("experiment", "sweep", "--targets", tmp_path / "bad.csv", "--out", tmp_path / "o", *FAST)
    cpp_bad = _marl_ik("sweep", "--robot", "planar", "--targets", tmp_path / "bad.csv", "--out", tmp_path / "o.csv")
    message = f"{tmp_path / 'bad.csv'}:2: expected 3 values like line 1, got 2"
    assert py_bad.returncode == cpp_bad.returncode == 2
    assert message in py_bad.stderr and message in cpp_bad.stderr


def test_marl_ik_sweeps_a_pose_file_as_the_solver_solves_each_pose(tmp_path):
    import csv

    from marl_ik_cpp.targets import load_targets, poses_from_rows, random_reachable_poses, save_targets

    arm = mik.Robot.baxter_left_arm()  # the command line's "baxter": left_w2 locked
    save_targets(tmp_path / "poses.csv", random_reachable_poses(arm, 3, seed=4))
    c = _marl_ik("sweep", "--robot", "baxter", "--targets", tmp_path / "poses.csv", "--out", tmp_path / "o.csv",
                 "--radius", "0.001", "--seed", "2")
    assert c.returncode == 0, c.stderr
    assert " deg, wrote " in c.stdout
    with open(tmp_path / "o.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0])[:13] == ["index", "x", "y", "z", "qw", "qx", "qy", "qz", "seed", "status", "reached",
                                  "error", "angle_error"]
    config = mik.SolverConfig.for_robot(arm).replace(target_radius=0.001)
    solver = mik.Solver(arm, config)
    poses = poses_from_rows(load_targets(tmp_path / "poses.csv"))
    for i, row in enumerate(rows):
        r = solver.solve(poses[i], seed=2 + i)
        assert (row["reached"] == "true") == r.reached
        assert float(row["error"]) == r.error and float(row["angle_error"]) == r.angle_error
    first = rows[0]
    c = _marl_ik("solve", "--robot", "baxter", "--target", first["x"], first["y"], first["z"], "--orientation",
                 first["qw"], first["qx"], first["qy"], first["qz"], "--radius", "0.001", "--seed", "2", "--json")
    assert c.returncode == 0, c.stderr
    assert json.loads(c.stdout)["angle_error"] == float(rows[0]["angle_error"])


def test_lock_and_the_old_link_flags_work_in_the_python_command_line(tmp_path):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(mik.Robot.baxter_left_arm_urdf())
    r = run("experiment", "sweep", "--robot", urdf, "--base", "base", "--tip", "left_wrist", "--lock", "left_e0",
            "--targets", "random:1", "--out", tmp_path, "--name", "l", *FAST)
    assert r.returncode == 0, r.stderr
    robot = json.loads((tmp_path / "l.json").read_text())["rows"][0]["robot"]
    assert robot["locked"] == ["left_e0"] and robot["tip_link"] == "left_wrist" and len(robot["fingerprint"]) == 16
    r = run("experiment", "sweep", "--robot", "planar", "--lock", "elbow", "--out", tmp_path, *FAST)
    assert r.returncode == 2 and "locked joint 'elbow' is not a movable joint" in r.stderr


def test_verbose_prints_the_urdf_warnings_and_quiet_does_not(tmp_path):
    from conftest import DATA_DIR

    args = ("--robot", DATA_DIR / "root_inertia.urdf", "--base-link", "base", "--tip-link", "tip", "--targets",
            "random:1", "--out", tmp_path, *FAST)
    quiet = run("experiment", "sweep", *args)
    assert quiet.returncode == 0 and "root link" not in quiet.stderr, quiet.stderr
    loud = run("experiment", "sweep", *args, "--verbose")
    assert loud.returncode == 0 and "marl_ik_cpp: WARNING: The root link base has an inertia" in loud.stderr
    c = _marl_ik("solve", *args[:6], "--target", "0.2", "0", "0.1", "--episodes", "1")
    assert c.returncode == 0 and c.stderr == "", c.stderr
    c = _marl_ik("solve", *args[:6], "--target", "0.2", "0", "0.1", "--episodes", "1", "--verbose")
    assert "marl_ik: warning: The root link base has an inertia" in c.stderr
