"""The model-based anchor of the pose experiments (bench/pose_anchor.py): KDL's LMA and NR_JL
through bench/kdl_ik.cpp --poses, and TRAC-IK through pytracik, on random reachable frames.

The KDL program is a bench program (-DMARL_IK_BUILD_BENCH=ON): the build is taken from
$MARL_IK_BENCH_BUILD, else build/bench or build/ctest of this checkout; without it, and
without pytracik, those tests are skipped."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import marl_ik_cpp as mik
from marl_ik_cpp.targets import random_reachable_poses, rows_from_poses

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))
import pose_anchor  # noqa: E402


def _build() -> Path:
    candidates = [os.environ.get("MARL_IK_BENCH_BUILD"), ROOT / "build" / "bench", ROOT / "build" / "ctest"]
    for c in candidates:
        if c and (Path(c) / "bench" / "marl_ik_kdl_ik").is_file():
            return Path(c)
    pytest.skip("marl_ik_kdl_ik is not built (-DMARL_IK_BUILD_BENCH=ON; set MARL_IK_BENCH_BUILD)")


BAXTER7 = mik.Robot.baxter_left_arm().with_locked([])


def _check_rows(rows, n: int) -> None:
    """One row per frame, finite numbers, and reached means within the limits and both tolerances."""
    assert len(rows) == n
    for r in rows:
        assert math.isfinite(r["error"]) and math.isfinite(r["angle_error"]) and r["seconds"] > 0.0
        assert r["reached"] == (r["within_limits"] and r["error"] <= pose_anchor.RADIUS
                                and r["angle_error"] <= pose_anchor.TOLERANCE)


def test_kdl_lma_solves_baxter_7_poses_to_1_mm_and_half_a_degree() -> None:
    build = _build()
    frames = random_reachable_poses(BAXTER7, 8, seed=11)
    rows = pose_anchor.kdl_pose_rows(build, "baxter7", frames, restarts=20)
    _check_rows(rows, len(frames))
    assert all(r["reached"] for r in rows), rows
    assert all(r["error"] < 1e-4 and r["angle_error"] < 1e-4 for r in rows)
    assert all(r["iterations"] >= 1 and r["starts"] >= 1 for r in rows)


def test_kdl_nr_jl_stays_within_the_limits_on_baxter_7_poses() -> None:
    build = _build()
    frames = random_reachable_poses(BAXTER7, 8, seed=11)
    rows = pose_anchor.kdl_pose_rows(build, "baxter7", frames, solver="kdl_nr_jl", restarts=20)
    _check_rows(rows, len(frames))
    assert all(r["within_limits"] for r in rows)
    assert sum(r["reached"] for r in rows) >= 1
    assert all(r["fk"] >= 1 for r in rows)


def test_the_program_refuses_position_files_and_bad_quaternions(tmp_path) -> None:
    exe = str(pose_anchor.program(_build()))
    (tmp_path / "p.csv").write_text("0.5,0.3,0.2\n")
    p = subprocess.run([exe, "--poses", "--robot", "baxter7", "--targets", str(tmp_path / "p.csv")],
                       capture_output=True, text=True)
    assert p.returncode == 2 and "--poses needs 7 values per target" in p.stderr
    (tmp_path / "q.csv").write_text("x,y,z,qw,qx,qy,qz\n0.5,0.3,0.2,1,1,0,0\n")
    p = subprocess.run([exe, "--poses", "--robot", "baxter7", "--targets", str(tmp_path / "q.csv")],
                       capture_output=True, text=True)
    assert p.returncode == 2 and "q.csv:2: quaternion (w, x, y, z) must be a unit quaternion" in p.stderr
    p = subprocess.run([exe, "--poses", "--robot", "baxter", "--targets", str(tmp_path / "q.csv")],
                       capture_output=True, text=True)
    assert p.returncode == 2


def test_the_program_reads_poses_from_stdin_like_the_file() -> None:
    exe = str(pose_anchor.program(_build()))
    rows = rows_from_poses(random_reachable_poses(BAXTER7, 2, seed=3))
    text = "".join(",".join(repr(float(v)) for v in r) + "\n" for r in rows)
    p = subprocess.run([exe, "--poses", "--robot", "baxter7"], input=text, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert lines[0] == "solver,index,error,angle_error,seconds,iterations_or_fk,within_limits,starts"
    assert [line.split(",")[:2] for line in lines[1:]] == [["kdl_lma", "0"], ["kdl_nr_jl", "0"],
                                                           ["kdl_lma", "1"], ["kdl_nr_jl", "1"]]


def test_trac_ik_solves_baxter_7_poses() -> None:
    pytest.importorskip("trac_ik", reason="needs PyPI pytracik")
    frames = random_reachable_poses(BAXTER7, 8, seed=11)
    rows = pose_anchor.trac_ik_pose_rows("baxter7", frames, timeout=0.5)  # a budget the shared machine meets
    _check_rows(rows, len(frames))
    assert all(r["reached"] for r in rows), rows


def test_trac_ik_is_refused_where_pytracik_misreads_the_joint_limits() -> None:
    pytest.importorskip("trac_ik", reason="needs PyPI pytracik")
    from marl_ik_cpp import arms

    try:
        arms.example_robot_urdf("panda")
    except (ImportError, FileNotFoundError) as e:
        pytest.skip(str(e))
    with pytest.raises(RuntimeError, match="TRAC-IK's joint limits differ from marl_ik's for 'panda'"):
        pose_anchor.trac_ik_pose_rows("panda", np.eye(4)[None])


def test_an_unknown_robot_without_links_is_refused() -> None:
    with pytest.raises(ValueError, match="a URDF path needs base_link and tip_link"):
        pose_anchor.kdl_pose_rows("build", "my_arm.urdf", np.eye(4)[None])
    with pytest.raises(ValueError, match="solver must be one of"):
        pose_anchor.kdl_pose_rows("build", "baxter7", np.eye(4)[None], solver="lma")
