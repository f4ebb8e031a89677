"""Shared fixtures of the Python tests: robots, paper configs, solvers, reference data.

Robots and solvers are immutable and shared across the session; configs are
mutable, so every test gets a fresh one.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

import marl_ik_cpp as mik

REPO = Path(__file__).resolve().parents[2]
DATA_DIR = REPO / "tests" / "data"
FK_REFERENCE = DATA_DIR / "baxter_fk_reference.json"
# Optional: the shared reference material, from the environment variable
# MARL_IK_SHARED, else beside the checkout (as in the development workspace). Tests
# that need it skip when it is missing.
SHARED = Path(os.environ.get("MARL_IK_SHARED") or REPO.parent / "shared")

BAXTER_NEUTRAL = (0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0)  # [rad]

# base --(continuous "spin", z axis, at z = 0.1)--> l1 --(prismatic "slide", x axis, 0..0.5)--> tip
# (shared with the C++ tests)
SPIN_SLIDE_URDF = (DATA_DIR / "spin_slide.urdf").read_text()


@pytest.fixture(scope="session")
def planar_robot() -> mik.Robot:
    """The paper's planar arm: 6 joints, 1 m in total."""
    return mik.Robot.planar(n_joints=6, length=1.0)


@pytest.fixture(scope="session")
def baxter_robot() -> mik.Robot:
    """The shipped Baxter left arm (left_w2 locked, neutral rest pose)."""
    return mik.Robot.baxter_left_arm()


@pytest.fixture()
def planar_config() -> mik.SolverConfig:
    """A fresh Table 1 config."""
    return mik.SolverConfig.paper_planar()


@pytest.fixture()
def baxter_config() -> mik.SolverConfig:
    """A fresh Table 3 config."""
    return mik.SolverConfig.paper_baxter()


@pytest.fixture(scope="session")
def planar_solver(planar_robot: mik.Robot) -> mik.Solver:
    """Solver for the planar arm with Table 1; shared, so tests must not modify its config."""
    return mik.Solver(planar_robot, mik.SolverConfig.paper_planar())


@pytest.fixture(scope="session")
def baxter_solver(baxter_robot: mik.Robot) -> mik.Solver:
    """Solver for the Baxter arm with Table 3; shared, so tests must not modify its config."""
    return mik.Solver(baxter_robot, mik.SolverConfig.paper_baxter())


@pytest.fixture(scope="session")
def fk_reference() -> dict[str, Any]:
    """tests/data/baxter_fk_reference.json: pinocchio FK of the Baxter left arm."""
    with FK_REFERENCE.open() as f:
        reference: dict[str, Any] = json.load(f)
    return reference


@pytest.fixture()
def shared_dir() -> Path:
    """The optional shared reference folder ($MARL_IK_SHARED, else shared/ beside the checkout);
    skips the test when it is missing."""
    if not SHARED.is_dir():
        pytest.skip(f"optional shared folder not found at {SHARED} (set MARL_IK_SHARED to the shared reference folder)")
    return SHARED


@pytest.fixture()
def spin_slide_urdf(tmp_path: Path) -> Path:
    """A two-joint URDF file (continuous + prismatic) in tmp_path."""
    path = tmp_path / "spin_slide.urdf"
    path.write_text(SPIN_SLIDE_URDF)
    return path


def interrupt_child(script: str, arg: str, *, after: float) -> float:
    """Runs `script` (which prints "solving", then on KeyboardInterrupt
    "interrupted <perf_counter> threads <active_count>" and exits 0) with `arg`, sends
    SIGINT `after` seconds past "solving", and returns how long [s] the child took to
    report the interrupt; asserts that it did and left no thread behind."""
    child = subprocess.Popen([sys.executable, "-c", script, arg], stdout=subprocess.PIPE, text=True)
    assert child.stdout is not None
    assert child.stdout.readline().strip() == "solving"
    time.sleep(after)
    sent = time.perf_counter()
    child.send_signal(signal.SIGINT)
    out, _ = child.communicate(timeout=30)
    assert child.returncode == 0, out
    words = out.split()
    assert words[0] == "interrupted", out
    assert words[3] == "1", "a solver thread outlived the interrupt: " + out
    # perf_counter is CLOCK_MONOTONIC, shared by both processes on Linux.
    return float(words[1]) - sent
