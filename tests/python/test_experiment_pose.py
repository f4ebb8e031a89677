"""The pose experiment (``experiment pose``, issue 19 item 6): its rows hold poses that the arm
truly reaches within both tolerances, and its report section and figures render from the files."""

from __future__ import annotations

import json
from importlib import metadata

import numpy as np
import pytest

from marl_ik_cpp.__main__ import main
from marl_ik_cpp.arms import DISTRIBUTION
from marl_ik_cpp.experiment import pose
from marl_ik_cpp.specs import robot_from_spec


def _angle(frame: np.ndarray, target, tool_axis) -> tuple[float, float]:
    """Position error [m] and angle [rad] of a tip frame against a row's target (16 or 6 values)."""
    t, kw = pose.unflatten(target)
    if kw:
        axis = frame[:3, :3] @ tool_axis
        d = kw["direction"] / np.linalg.norm(kw["direction"])
        return float(np.linalg.norm(t - frame[:3, 3])), float(np.arccos(np.clip(axis @ d, -1.0, 1.0)))
    rel = frame[:3, :3].T @ t[:3, :3]
    return (float(np.linalg.norm(t[:3, 3] - frame[:3, 3])),
            float(np.arccos(np.clip((np.trace(rel) - 1.0) / 2.0, -1.0, 1.0))))


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("pose")
    assert main(["experiment", "pose", "--n", "3", "--arms", "baxter7,continuum_3x40", "--solvers", "ours,broyden",
                 "--out", str(out), "--threads", "2", "--quiet"]) == 0
    return out


def test_the_rows_hold_poses_whose_forward_kinematics_are_within_1_mm_and_the_angle(run_dir):
    doc = json.loads((run_dir / "pose.json").read_text())
    rows = doc["rows"]
    assert doc["kind"] == "pose" and len(rows) == 2 * 2 * 3
    assert {(r["arm"], r["solver"]) for r in rows} == {(a, s) for a in ("baxter7", "continuum_3x40")
                                                       for s in ("ours", "broyden")}
    for r in rows:
        robot = robot_from_spec(r["robot"]).with_locked([])
        assert len(r["q"]) == robot.n_joints
        if r["arm"] == "baxter7":
            assert robot.n_joints == 7 and not any(robot.locked) and len(r["target"]) == 16
        else:
            assert len(r["target"]) == 6
        error, angle = _angle(robot.fk_pose(np.asarray(r["q"])), r["target"], robot.tool_axis)
        assert error == pytest.approx(r["error"], abs=1e-9)
        assert angle == pytest.approx(r["angle_error"], abs=1e-6)
        tolerance = np.radians(0.5 if r["target_kind"] == "pose" else 1.0)
        assert r["reached"] == (error <= 1e-3 and angle <= tolerance + 1e-12)
    ours = [r for r in rows if r["solver"] == "ours"]
    assert all(r["reached"] for r in ours)  # 200 of 200 per arm in docs/pose.md
    cells = {(c["arm"], c["solver"]): c for c in doc["summary"]["cells"]}
    assert cells["baxter7", "ours"]["reached"] == 3
    assert cells["baxter7", "ours"]["median_samples"] == np.median([r["fk_evaluations"] for r in ours
                                                                     if r["arm"] == "baxter7"])


def test_the_same_seed_gives_the_same_rows_on_another_thread_count(run_dir, tmp_path):
    again = pose.pose_experiment(("continuum_3x40",), n=3, solvers=("ours", "broyden"), seed=0, threads=1)
    old = [r for r in json.loads((run_dir / "pose.json").read_text())["rows"] if r["arm"] == "continuum_3x40"]
    assert len(again.rows) == len(old)
    for a, b in zip(again.rows, old):
        assert {k: a[k] for k in pose.ROWS.compare} == {k: b[k] for k in pose.ROWS.compare}


def test_the_report_section_and_the_figures_render_from_the_files(run_dir):
    pytest.importorskip("matplotlib")
    assert main(["plot", str(run_dir), "--quiet"]) == 0
    assert (run_dir / "pose_frames.png").is_file() and (run_dir / "pose_samples.png").is_file()
    report = (run_dir / "report.md").read_text()
    assert "## Pose targets: position and orientation (issue 19)" in report
    assert "| baxter7 | pose, 1 mm / 0.5 deg | ours | 3/3 |" in report
    assert "| continuum_3x40 | direction, 1 mm / 1 deg | broyden |" in report
    assert "![solved poses with tool axes](pose_frames.png)" in report


def test_an_unknown_arm_or_solver_is_a_usage_error_naming_it(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        main(["experiment", "pose", "--arms", "baxter9", "--out", str(tmp_path / "a")])
    assert e.value.code == 2 and "unknown arm 'baxter9'" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        main(["experiment", "pose", "--solvers", "ours,trac", "--n", "1", "--out", str(tmp_path / "b")])
    assert e.value.code == 2 and "unknown solver 'trac'" in capsys.readouterr().err
    with pytest.raises(ValueError, match=r"16 \(a frame\) or 6"):
        pose.unflatten([0.1, 0.2, 0.3])


def _has_robots() -> bool:
    try:
        metadata.distribution(DISTRIBUTION)
    except metadata.PackageNotFoundError:
        return False
    return True


@pytest.mark.skipif(not _has_robots(), reason="needs the robots extra (example-robot-data)")
def test_panda_and_ur5_solve_pose_targets_within_both_tolerances():
    r = pose.pose_experiment(("panda", "ur5"), n=2, solvers=("ours",), seed=3)
    assert [c["arm"] for c in r.summary["cells"]] == ["panda", "ur5"]
    for row in r.rows:
        robot = robot_from_spec(row["robot"]).with_locked([])
        error, angle = _angle(robot.fk_pose(np.asarray(row["q"])), row["target"], robot.tool_axis)
        assert row["reached"] and error <= 1e-3 and angle <= np.radians(0.5) + 1e-12


@pytest.mark.skipif(_has_robots(), reason="the robots extra is installed: Panda and UR5 run")
def test_panda_and_ur5_are_left_out_with_a_note_without_the_robots_extra():
    said = []
    r = pose.pose_experiment(("baxter7", "panda", "ur5"), n=1, solvers=("ours",), say=said.append)
    assert [c["arm"] for c in r.summary["cells"]] == ["baxter7"]
    assert any("left out panda" in s and "robots extra" in s for s in said)
    assert any("left out ur5" in s for s in said)
