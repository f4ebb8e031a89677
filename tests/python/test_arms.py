"""marl_ik_cpp.arms: the Panda and UR5 URDFs of example-robot-data as KDL chains. The tests that
need the package skip, naming the extra, when it is not installed."""

from __future__ import annotations

import re
from importlib import metadata

import numpy as np
import pytest
from test_pose import urdf_chain_pose

from marl_ik_cpp import arms

try:
    metadata.distribution("example-robot-data")
    HAVE_ROBOTS = True
except metadata.PackageNotFoundError:
    HAVE_ROBOTS = False

needs_robots = pytest.mark.skipif(not HAVE_ROBOTS, reason="needs example-robot-data: pip install "
                                                          "'marl_ik_cpp[robots]'")

PANDA_JOINTS = [f"panda_joint{i}" for i in range(1, 8)]
UR5_JOINTS = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint",
              "wrist_3_joint"]


@needs_robots
def test_panda_is_the_seven_joint_chain_to_the_hand_tcp() -> None:
    panda = arms.example_robot("panda")
    assert (panda.n_joints, panda.joint_names) == (7, PANDA_JOINTS)
    assert (panda.base_link, panda.tip_link, panda.model_kind) == ("panda_link0", "panda_hand_tcp", "kdl_chain")
    assert panda.lower[3] == -3.0718 and panda.upper[3] == -0.0698  # the elbow never straightens
    assert panda.has_orientation and panda.tool_axis.tolist() == [0.0, 0.0, 1.0]


@needs_robots
def test_ur5_is_the_six_joint_chain_to_tool0() -> None:
    ur5 = arms.example_robot("ur5")
    assert (ur5.n_joints, ur5.joint_names) == (6, UR5_JOINTS)
    assert (ur5.base_link, ur5.tip_link) == ("base_link", "tool0")
    assert ur5.upper[0] == pytest.approx(2 * np.pi, abs=1e-10)


@needs_robots
@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_tip_frames_are_the_product_of_the_urdf_joint_transforms(name: str) -> None:
    robot = arms.example_robot(name)
    xml = arms.example_robot_urdf(name).read_text()
    rng = np.random.default_rng(12)
    for _ in range(50):
        q = rng.uniform(robot.lower, robot.upper)
        expected = urdf_chain_pose(xml, robot.base_link, robot.tip_link, q)
        np.testing.assert_allclose(robot.fk_pose(q), expected, rtol=0, atol=1e-12)


@needs_robots
def test_ur5_at_zero_stretches_along_x_with_its_flange_along_y() -> None:
    # UR5 dimensions (Universal Robots' DH table): a2 = 0.425, a3 = 0.39225, d1 = 0.089159,
    # d4 = 0.10915, d5 = 0.09465, d6 = 0.0823: x = a2 + a3, y = d4 + d6, z = d1 - d5.
    pose = arms.example_robot("ur5").fk_pose(np.zeros(6))
    np.testing.assert_allclose(pose[:3, 3], [0.81725, 0.19145, -0.005491], atol=1e-6)
    np.testing.assert_allclose(pose[:3, 2], [0.0, 1.0, 0.0], atol=1e-9)


@needs_robots
def test_panda_hand_tcp_points_down_at_the_ready_pose() -> None:
    # The ready pose of Franka's examples: the hand's z axis points straight down.
    ready = np.array([0.0, -np.pi / 4, 0.0, -3 * np.pi / 4, 0.0, np.pi / 2, np.pi / 4])
    pose = arms.example_robot("panda").fk_pose(ready)
    np.testing.assert_allclose(pose[:3, 2], [0.0, 0.0, -1.0], atol=1e-9)
    assert pose[2, 3] > 0.3  # above the table, in front of the base
    assert pose[0, 3] > 0.2


def test_unknown_names_are_refused_with_the_list() -> None:
    with pytest.raises(ValueError, match=re.escape("name must be one of 'panda', 'ur5', got 'kuka'")):
        arms.example_robot("kuka")


def test_a_missing_package_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    # A distribution name that no environment has: the real look-up fails as for a missing extra.
    monkeypatch.setattr(arms, "DISTRIBUTION", "marl-ik-cpp-absent-package")
    with pytest.raises(ImportError, match=re.escape("example_robot('panda') needs the package "
                                                    "marl-ik-cpp-absent-package, which is not installed: pip install "
                                                    "'marl_ik_cpp[robots]'")):
        arms.example_robot("panda")
