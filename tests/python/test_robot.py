"""Tests of marl_ik_cpp.Robot: the shipped Baxter model against pinocchio reference
FK, the planar arm, URDF loading, the copy-with methods and every input check.
Mirrors tests/cpp/test_robot.cpp."""

from __future__ import annotations

import math
import re
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import marl_ik_cpp as mik

from _cli import marl_ik_executable
from conftest import BAXTER_NEUTRAL, SPIN_SLIDE_URDF

FK_TOLERANCE = 1e-6  # [m] per coordinate, the reference file's precision
BAXTER_JOINTS = ["left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2"]


def random_q(robot: mik.Robot, rng: np.random.Generator) -> np.ndarray:
    """A joint vector drawn uniformly inside the robot's limits."""
    return rng.uniform(robot.lower, robot.upper)


# --- Baxter: the shipped model against the reference ----------------------------------


def test_reference_file_holds_eight_cases(fk_reference: dict[str, Any]) -> None:
    assert len(fk_reference["cases"]) == 8
    for case in fk_reference["cases"]:
        assert len(case["q"]) == 7
        assert len(case["tip"]) == 3
        assert len(case["tip_left_wrist"]) == 3


def test_fk_matches_pinocchio_reference_within_1e6(
    baxter_robot: mik.Robot, fk_reference: dict[str, Any]
) -> None:
    for i, case in enumerate(fk_reference["cases"]):
        tip = baxter_robot.fk(case["q"])
        np.testing.assert_allclose(tip, case["tip"], rtol=0, atol=FK_TOLERANCE, err_msg=f"case {i}")


def test_wrist_fk_matches_pinocchio_reference_within_1e6(fk_reference: dict[str, Any]) -> None:
    wrist = mik.Robot.from_urdf_string(
        mik.Robot.baxter_left_arm_urdf(), base_link="base", tip_link="left_wrist"
    )
    assert wrist.n_joints == 7
    assert wrist.tip_link == "left_wrist"
    for i, case in enumerate(fk_reference["cases"]):
        np.testing.assert_allclose(
            wrist.fk(case["q"]), case["tip_left_wrist"], rtol=0, atol=FK_TOLERANCE, err_msg=f"case {i}"
        )


def test_baxter_joint_names_and_limits_match_reference(
    baxter_robot: mik.Robot, fk_reference: dict[str, Any]
) -> None:
    assert baxter_robot.joint_names == BAXTER_JOINTS
    assert baxter_robot.joint_names == fk_reference["joint_names"]
    limits = fk_reference["joint_limits_rad"]
    assert baxter_robot.lower.tolist() == [limits[name][0] for name in BAXTER_JOINTS]
    assert baxter_robot.upper.tolist() == [limits[name][1] for name in BAXTER_JOINTS]
    assert baxter_robot.base_link == "base" == fk_reference["chain_base"]
    assert baxter_robot.tip_link == "left_gripper" == fk_reference["chain_tip"]
    assert baxter_robot.name == "baxter_left_arm"
    assert not baxter_robot.is_planar


def test_baxter_rest_is_neutral_pose(baxter_robot: mik.Robot) -> None:
    assert baxter_robot.rest.tolist() == list(BAXTER_NEUTRAL)
    assert baxter_robot.rest.dtype == np.float64
    assert baxter_robot.rest.shape == (7,)


def test_baxter_locks_left_w2_leaving_six_active_joints(baxter_robot: mik.Robot) -> None:
    assert baxter_robot.locked_joints == ["left_w2"]
    assert baxter_robot.locked == [False] * 6 + [True]
    assert baxter_robot.n_joints == 7
    assert baxter_robot.n_active == 6
    assert baxter_robot.active_joints == [0, 1, 2, 3, 4, 5]


def test_baxter_origin_is_shoulder(
    baxter_robot: mik.Robot, fk_reference: dict[str, Any]
) -> None:
    shoulder = fk_reference["workspace_samples"]["s0_origin_in_base"]
    np.testing.assert_allclose(baxter_robot.origin, shoulder, rtol=0, atol=1e-12)


def test_left_w2_does_not_move_the_tip(baxter_robot: mik.Robot) -> None:
    rng = np.random.default_rng(7)
    for _ in range(10):
        q = random_q(baxter_robot, rng)
        tip = baxter_robot.fk(q)
        for w2 in (-3.0, -1.0, 0.5, 2.9):
            q[6] = w2
            np.testing.assert_allclose(baxter_robot.fk(q), tip, rtol=0, atol=1e-12)


def test_original_baxter_urdf_matches_shipped_model(
    shared_dir: Path, baxter_robot: mik.Robot, fk_reference: dict[str, Any]
) -> None:
    path = shared_dir / "reference" / "baxter" / "baxter.urdf"
    if not path.is_file():
        pytest.skip(f"optional reference URDF not found at {path}")
    original = mik.Robot.from_urdf(str(path), base_link="base", tip_link="left_gripper")
    assert original.name == "baxter"  # from_urdf names the robot after the file stem
    assert original.joint_names == baxter_robot.joint_names
    assert np.array_equal(original.lower, baxter_robot.lower)
    assert np.array_equal(original.upper, baxter_robot.upper)
    np.testing.assert_allclose(original.origin, baxter_robot.origin, rtol=0, atol=1e-12)
    for case in fk_reference["cases"]:
        np.testing.assert_allclose(original.fk(case["q"]), case["tip"], rtol=0, atol=FK_TOLERANCE)
        np.testing.assert_allclose(original.fk(case["q"]), baxter_robot.fk(case["q"]), rtol=0, atol=1e-12)
    rng = np.random.default_rng(20240611)
    for _ in range(20):
        q = random_q(baxter_robot, rng)
        np.testing.assert_allclose(original.fk(q), baxter_robot.fk(q), rtol=0, atol=1e-12)


# --- planar arm ------------------------------------------------------------------------


def test_planar_arm_at_zeros_points_along_x(planar_robot: mik.Robot) -> None:
    np.testing.assert_allclose(planar_robot.fk(np.zeros(6)), [1.0, 0.0, 0.0], rtol=0, atol=1e-12)


def test_planar_first_joint_quarter_turn_points_along_y(planar_robot: mik.Robot) -> None:
    np.testing.assert_allclose(
        planar_robot.fk([math.pi / 2, 0, 0, 0, 0, 0]), [0.0, 1.0, 0.0], rtol=0, atol=1e-12
    )


def test_planar_elbow_examples_match_hand_computation(planar_robot: mik.Robot) -> None:
    # Six links of 1/6 m; joint4 = pi/2: links 1-3 along x (0.5 m), links 4-6 along y (0.5 m).
    np.testing.assert_allclose(
        planar_robot.fk([0, 0, 0, math.pi / 2, 0, 0]), [0.5, 0.5, 0.0], rtol=0, atol=1e-12
    )
    # Two links of 1 m, q = (pi/4, pi/2): (cos 45, sin 45) + (cos 135, sin 135) = (0, sqrt 2).
    two = mik.Robot.planar(n_joints=2, length=2.0)
    np.testing.assert_allclose(two.fk([math.pi / 4, math.pi / 2]), [0.0, math.sqrt(2.0), 0.0], rtol=0, atol=1e-12)


def test_planar_tip_stays_in_plane(planar_robot: mik.Robot) -> None:
    rng = np.random.default_rng(3)
    for _ in range(20):
        assert planar_robot.fk(random_q(planar_robot, rng))[2] == 0.0


def test_planar_arm_has_symmetric_limits_zero_rest_and_no_locked_joint() -> None:
    arm = mik.Robot.planar(n_joints=4, length=2.0)
    assert arm.is_planar
    assert arm.n_joints == 4
    assert arm.n_active == 4
    assert arm.joint_names == ["joint1", "joint2", "joint3", "joint4"]
    assert arm.lower.tolist() == [-math.pi] * 4
    assert arm.upper.tolist() == [math.pi] * 4
    assert arm.rest.tolist() == [0.0] * 4
    assert arm.locked_joints == []
    assert arm.origin.tolist() == [0.0, 0.0, 0.0]
    assert arm.name == "planar-4"
    assert arm.base_link == "base"
    assert arm.tip_link == "tip"


@pytest.mark.parametrize(
    "q",
    [
        [0.1, 0.2, 0.3, 0.4, 0.5, 0.6],
        (0.1, 0.2, 0.3, 0.4, 0.5, 0.6),
        np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6]),
        np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6], dtype=np.float32),
        np.repeat([0.1, 0.2, 0.3, 0.4, 0.5, 0.6], 2)[::2],  # a strided view
        np.array([[0.1, 0.2, 0.3, 0.4, 0.5, 0.6]] * 2, order="F")[0],  # a non-contiguous row
    ],
    ids=["list", "tuple", "ndarray", "float32", "strided", "fortran-row"],
)
def test_fk_accepts_lists_and_numpy_arrays_and_returns_float64_shape_3(
    planar_robot: mik.Robot, q: Any
) -> None:
    tip = planar_robot.fk(q)
    assert isinstance(tip, np.ndarray)
    assert tip.shape == (3,)
    assert tip.dtype == np.float64
    np.testing.assert_array_equal(tip, planar_robot.fk(np.asarray(q, dtype=np.float64).copy()))


def test_fk_accepts_integer_arrays(planar_robot: mik.Robot) -> None:
    np.testing.assert_array_equal(planar_robot.fk(np.zeros(6, dtype=np.int64)), planar_robot.fk(np.zeros(6)))


def test_fk_does_not_modify_its_input(planar_robot: mik.Robot) -> None:
    q = np.array([0.1, -0.2, 0.3, -0.4, 0.5, -0.6])
    before = q.copy()
    planar_robot.fk(q)
    assert np.array_equal(q, before)


# --- URDF loading ------------------------------------------------------------------------


def test_from_urdf_continuous_joint_gets_plus_minus_pi_and_prismatic_keeps_its_limits(
    spin_slide_urdf: Path,
) -> None:
    robot = mik.Robot.from_urdf(str(spin_slide_urdf), base_link="base", tip_link="tip")
    assert robot.n_joints == 2
    assert robot.joint_names == ["spin", "slide"]
    assert robot.lower.tolist() == [-math.pi, 0.0]
    assert robot.upper.tolist() == [math.pi, 0.5]
    assert robot.rest.tolist() == [0.0, 0.0]
    assert robot.name == "spin_slide"  # the file stem
    assert robot.base_link == "base"
    assert robot.tip_link == "tip"
    assert not robot.is_planar
    np.testing.assert_allclose(robot.origin, [0.0, 0.0, 0.1], rtol=0, atol=1e-12)
    # The slide extends the 0.2 m link by 0.3 m; the spin turns it a quarter turn to +y.
    np.testing.assert_allclose(robot.fk([0.0, 0.0]), [0.2, 0.0, 0.1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(robot.fk([math.pi / 2, 0.3]), [0.0, 0.5, 0.1], rtol=0, atol=1e-12)


def test_from_urdf_string_takes_the_robot_name_from_the_urdf() -> None:
    robot = mik.Robot.from_urdf_string(SPIN_SLIDE_URDF, base_link="base", tip_link="tip")
    assert robot.name == "spin_slide"
    assert robot.joint_names == ["spin", "slide"]


def test_rest_defaults_to_mid_range_where_zero_is_outside_the_limits() -> None:
    xml = SPIN_SLIDE_URDF.replace('lower="0"', 'lower="0.1"')
    robot = mik.Robot.from_urdf_string(xml, base_link="base", tip_link="tip")
    assert robot.rest[0] == 0.0
    assert robot.rest[1] == pytest.approx(0.3, abs=1e-15)


def _one_revolute_urdf(joint_type: str, limit: str) -> str:
    return f"""<?xml version="1.0"?>
<robot name="one_joint">
  <link name="base"/>
  <link name="tip"/>
  <joint name="j" type="{joint_type}">
    <parent link="base"/>
    <child link="tip"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    {limit}
  </joint>
</robot>
"""


def test_from_urdf_revolute_limits_are_respected() -> None:
    xml = _one_revolute_urdf("revolute", '<limit lower="-0.5" upper="0.7" effort="1" velocity="1"/>')
    robot = mik.Robot.from_urdf_string(xml, base_link="base", tip_link="tip")
    assert robot.lower.tolist() == [-0.5]
    assert robot.upper.tolist() == [0.7]


def test_from_urdf_continuous_joint_keeps_limits_only_when_a_range_is_given() -> None:
    # The contract: continuous joints get [-pi, pi] unless their <limit> gives a range.
    effort_only = _one_revolute_urdf("continuous", '<limit effort="1" velocity="1"/>')
    free = mik.Robot.from_urdf_string(effort_only, base_link="base", tip_link="tip")
    assert free.lower.tolist() == [-math.pi]
    assert free.upper.tolist() == [math.pi]
    ranged = _one_revolute_urdf("continuous", '<limit lower="-1" upper="1" effort="1" velocity="1"/>')
    limited = mik.Robot.from_urdf_string(ranged, base_link="base", tip_link="tip")
    assert limited.lower.tolist() == [-1.0]
    assert limited.upper.tolist() == [1.0]


def test_from_urdf_equal_limits_are_kept() -> None:
    # A prismatic joint limited to [0.2, 0.2] m is held at 0.2 m, not freed over [-pi, pi].
    xml = SPIN_SLIDE_URDF.replace('lower="0" upper="0.5"', 'lower="0.2" upper="0.2"')
    robot = mik.Robot.from_urdf_string(xml, base_link="base", tip_link="tip")
    assert robot.lower[1] == 0.2
    assert robot.upper[1] == 0.2
    assert robot.rest[1] == 0.2


def test_from_urdf_rejects_revolute_limits_with_lower_above_upper() -> None:
    xml = _one_revolute_urdf("revolute", '<limit lower="1" upper="-1" effort="1" velocity="1"/>')
    with pytest.raises(ValueError, match=r"^joint 'j' in '<urdf string>' has lower limit 1 above upper limit -1"):
        mik.Robot.from_urdf_string(xml, base_link="base", tip_link="tip")


# --- copies with other rest, locks and limits -----------------------------------------------


def test_with_rest_returns_a_modified_copy() -> None:
    arm = mik.Robot.planar(n_joints=3)
    moved = arm.with_rest([0.1, 0.2, 0.3])
    assert moved.rest.tolist() == [0.1, 0.2, 0.3]
    assert arm.rest.tolist() == [0.0, 0.0, 0.0]  # the original is unchanged
    assert moved.lower.tolist() == arm.lower.tolist()


def test_with_locked_returns_a_copy_and_replaces_the_locked_set() -> None:
    arm = mik.Robot.planar(n_joints=3)
    locked = arm.with_locked(["joint2"])
    assert locked.locked_joints == ["joint2"]
    assert locked.locked == [False, True, False]
    assert locked.active_joints == [0, 2]
    assert locked.n_active == 2
    assert locked.n_joints == 3
    assert arm.n_active == 3  # the original is unchanged
    assert locked.with_locked([]).n_active == 3  # with_locked replaces, it does not add
    assert locked.with_locked(["joint1"]).locked_joints == ["joint1"]


def test_baxter_with_no_locked_joint_has_seven_agents(baxter_robot: mik.Robot) -> None:
    free = baxter_robot.with_locked([])
    assert free.n_active == 7
    assert free.locked_joints == []
    assert baxter_robot.locked_joints == ["left_w2"]


def test_with_limits_sets_limits_and_clamps_rest() -> None:
    arm = mik.Robot.planar(n_joints=2)
    narrow = arm.with_limits([0.5, -1.0], [1.0, 1.0])
    assert narrow.lower.tolist() == [0.5, -1.0]
    assert narrow.upper.tolist() == [1.0, 1.0]
    assert narrow.rest.tolist() == [0.5, 0.0]
    assert arm.lower.tolist() == [-math.pi, -math.pi]  # the original is unchanged


def test_copies_keep_name_links_and_kinematics(baxter_robot: mik.Robot) -> None:
    copy = baxter_robot.with_rest(baxter_robot.rest).with_locked(["left_w2"])
    assert copy.name == baxter_robot.name
    assert copy.base_link == baxter_robot.base_link
    assert copy.tip_link == baxter_robot.tip_link
    q = np.array([0.3, -0.3, 0.2, 1.0, -0.2, 0.9, 0.0])
    assert np.array_equal(copy.fk(q), baxter_robot.fk(q))


def test_robot_repr_contains_the_name(planar_robot: mik.Robot, baxter_robot: mik.Robot) -> None:
    assert "planar-6" in repr(planar_robot)
    assert "n_joints=6" in repr(planar_robot)
    assert "baxter_left_arm" in repr(baxter_robot)
    assert "n_active=6" in repr(baxter_robot)
    assert repr(baxter_robot).startswith("Robot(")


def test_robot_has_no_public_constructor() -> None:
    with pytest.raises(TypeError):
        mik.Robot()


# --- input checks ---------------------------------------------------------------------------


def test_fk_with_wrong_size_names_q_and_both_sizes(baxter_robot: mik.Robot) -> None:
    with pytest.raises(ValueError, match=r"^q must have size 7, got 3$"):
        baxter_robot.fk([0.0, 0.0, 0.0])


def test_fk_with_nan_names_the_index(planar_robot: mik.Robot) -> None:
    with pytest.raises(ValueError, match=r"q\[1\] must be finite"):
        planar_robot.fk([0.0, math.nan, 0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"q\[2\] must be finite"):
        planar_robot.fk([0.0, 0.0, math.inf, 0.0, 0.0, 0.0])


def test_fk_with_2d_q_is_rejected(planar_robot: mik.Robot) -> None:
    with pytest.raises(ValueError, match=r"q must be 1-D, got an array with 2 dimensions"):
        planar_robot.fk(np.zeros((1, 6)))


def test_fk_with_scalar_or_text_is_rejected(planar_robot: mik.Robot) -> None:
    with pytest.raises(ValueError, match=r"q must be 1-D, got an array with 0 dimensions"):
        planar_robot.fk(0.5)
    with pytest.raises(ValueError, match=r"q must be an array of numbers"):
        planar_robot.fk(["a", "b", "c", "d", "e", "f"])


def test_missing_urdf_file_raises_file_not_found_naming_the_path(tmp_path: Path) -> None:
    path = tmp_path / "no_such_robot.urdf"
    with pytest.raises(FileNotFoundError, match=re.escape(f"URDF file not found: '{path}'")):
        mik.Robot.from_urdf(str(path), base_link="base", tip_link="tip")


def test_malformed_urdf_file_raises_runtime_error_naming_the_path(tmp_path: Path) -> None:
    path = tmp_path / "broken.urdf"
    path.write_text('<robot name="broken"><link name="base"></robot')
    with pytest.raises(RuntimeError, match=re.escape(f"failed to parse URDF '{path}'")):
        mik.Robot.from_urdf(str(path), base_link="base", tip_link="tip")


def test_malformed_urdf_string_names_the_source() -> None:
    with pytest.raises(RuntimeError, match=r"my_broken_source\.urdf"):
        mik.Robot.from_urdf_string(
            '<robot name="broken"><link name="base"></robot',
            base_link="base",
            tip_link="tip",
            source="my_broken_source.urdf",
        )


def test_unknown_base_link_is_named_and_links_are_listed() -> None:
    with pytest.raises(ValueError, match=r"base_link 'pedestal' is not a link") as info:
        mik.Robot.from_urdf_string(mik.Robot.baxter_left_arm_urdf(), base_link="pedestal", tip_link="left_gripper")
    message = str(info.value)
    assert "links: " in message
    for link in ("base", "torso", "left_upper_shoulder", "left_gripper"):
        assert link in message


def test_unknown_tip_link_is_named_and_links_are_listed() -> None:
    with pytest.raises(ValueError, match=r"tip_link 'right_gripper' is not a link") as info:
        mik.Robot.from_urdf_string(mik.Robot.baxter_left_arm_urdf(), base_link="base", tip_link="right_gripper")
    assert "left_gripper" in str(info.value)
    assert "left_wrist" in str(info.value)


def test_chain_without_movable_joint_is_rejected() -> None:
    with pytest.raises(ValueError, match=r"from 'base' to 'torso' .* has no movable joint"):
        mik.Robot.from_urdf_string(mik.Robot.baxter_left_arm_urdf(), base_link="base", tip_link="torso")


def test_locking_a_joint_outside_the_chain_names_it_and_lists_the_joints(baxter_robot: mik.Robot) -> None:
    with pytest.raises(ValueError, match=r"locked joint 'left_w9' is not a movable joint") as info:
        baxter_robot.with_locked(["left_w2", "left_w9"])
    assert "left_s0" in str(info.value)


def test_locking_every_joint_is_rejected() -> None:
    with pytest.raises(ValueError, match=r"every joint is locked"):
        mik.Robot.planar(n_joints=2).with_locked(["joint1", "joint2"])


def test_rest_outside_limits_names_index_and_joint(baxter_robot: mik.Robot) -> None:
    rest = baxter_robot.rest.copy()
    rest[3] = -1.0  # left_e1 is limited to [-0.05, 2.618]
    with pytest.raises(ValueError, match=r"rest\[3\] \(left_e1\) = -1 is outside the joint limits"):
        baxter_robot.with_rest(rest)


def test_rest_with_wrong_size_or_nan_names_rest() -> None:
    arm = mik.Robot.planar(n_joints=3)
    with pytest.raises(ValueError, match=r"^rest must have size 3, got 2$"):
        arm.with_rest([0.0, 0.0])
    with pytest.raises(ValueError, match=r"rest\[1\] must be finite"):
        arm.with_rest([0.0, math.nan, 0.0])


def test_limits_with_lower_above_upper_name_the_index() -> None:
    arm = mik.Robot.planar(n_joints=3)
    with pytest.raises(ValueError, match=r"lower\[1\] \(joint2\) = 2 is above upper\[1\] = 1"):
        arm.with_limits([-1.0, 2.0, -1.0], [1.0, 1.0, 1.0])


def test_limits_with_wrong_size_or_nan_name_the_argument() -> None:
    arm = mik.Robot.planar(n_joints=3)
    with pytest.raises(ValueError, match=r"^lower must have size 3, got 2$"):
        arm.with_limits([0.0, 0.0], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"^upper must have size 3, got 4$"):
        arm.with_limits([0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"upper\[0\] must be finite"):
        arm.with_limits([0.0, 0.0, 0.0], [math.nan, 0.0, 0.0])


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [({"n_joints": 0}, "n_joints"), ({"length": -1.0}, "length"), ({"length": 0.0}, "length"),
     ({"length": math.nan}, "length")],
)
def test_planar_rejects_bad_sizes_by_name(kwargs: dict[str, Any], field: str) -> None:
    with pytest.raises(ValueError, match=rf"^{field} must"):
        mik.Robot.planar(**kwargs)


def test_planar_arm_with_too_many_joints_is_refused() -> None:
    with pytest.raises(ValueError, match=r"n_joints must be in \[1, 1024\], got 200000000"):
        mik.Robot.planar(n_joints=200000000)


def test_joint_with_zero_axis_is_refused_by_name() -> None:
    xml = mik.Robot.baxter_left_arm_urdf().replace(
        '<joint name="left_e1" type="revolute">\n    <parent link="left_upper_elbow"/>\n    <child link="left_lower_elbow"/>\n'
        '    <origin xyz="0.069 0 0.26242" rpy="-1.57079632679 -1.57079632679 0"/>\n    <axis xyz="0 0 1"/>',
        '<joint name="left_e1" type="revolute">\n    <parent link="left_upper_elbow"/>\n    <child link="left_lower_elbow"/>\n'
        '    <origin xyz="0.069 0 0.26242" rpy="-1.57079632679 -1.57079632679 0"/>\n    <axis xyz="0 0 0"/>')
    assert "0 0 0" in xml
    with pytest.raises(ValueError, match=r"joint 'left_e1' in 'x.urdf' has axis \(0, 0, 0\)"):
        mik.Robot.from_urdf_string(xml, base_link="base", tip_link="left_gripper", source="x.urdf")


# --- hostile URDFs and joints the solver cannot move (issue 9) ---------------------------


def _joint(name: str, kind: str, parent: str, child: str, inside: str = "") -> str:
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="0.2 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>'
            f"{inside}</joint>")


def _robot(links: list[str], joints: str) -> str:
    return '<robot name="r">' + "".join(f'<link name="{link}"/>' for link in links) + joints + "</robot>"


def _chain(links: int) -> str:
    """A serial chain of `links` links l0 .. l{links-1}."""
    return _robot([f"l{i}" for i in range(links)],
                  "".join(_joint(f"j{i}", "continuous", f"l{i - 1}", f"l{i}") for i in range(1, links)))


def _deep(depth: int) -> str:
    """spin_slide.urdf with its elements nested `depth` deep (urdfdom ignores <pad>)."""
    body = SPIN_SLIDE_URDF[SPIN_SLIDE_URDF.index(">", SPIN_SLIDE_URDF.index("<robot")) + 1:SPIN_SLIDE_URDF.rindex("</robot>")]
    return '<robot name="deep">' + "<pad>" * (depth - 1) + "</pad>" * (depth - 1) + body + "</robot>"


def test_from_urdf_accepts_a_pathlib_path_and_any_os_pathlike(tmp_path: Path) -> None:
    path = tmp_path / "spin_slide.urdf"
    path.write_text(SPIN_SLIDE_URDF)

    class Where:  # an os.PathLike that is not a pathlib.Path
        def __fspath__(self) -> str:
            return str(path)

    for given in (path, Where(), str(path)):
        robot = mik.Robot.from_urdf(given, base_link="base", tip_link="tip")
        assert robot.joint_names == ["spin", "slide"]
        assert robot.name == "spin_slide"


def test_from_urdf_of_a_directory_says_it_is_a_directory(tmp_path: Path) -> None:
    with pytest.raises(IsADirectoryError, match=f"URDF path '{re.escape(str(tmp_path))}' is a directory, not a file"):
        mik.Robot.from_urdf(tmp_path, base_link="base", tip_link="tip")


def test_urdf_nested_50000_deep_is_refused_before_the_xml_parser(tmp_path: Path) -> None:
    # This file crashed the interpreter (exit 139) in TinyXML's recursion.
    path = tmp_path / "deep.urdf"
    path.write_text(_deep(50_000))
    with pytest.raises(ValueError, match=r"deep.urdf' nests its XML elements more than 1024 deep"):
        mik.Robot.from_urdf(path, base_link="base", tip_link="tip")
    assert mik.Robot.from_urdf_string(_deep(1024), base_link="base", tip_link="tip").n_joints == 2


def test_chain_deeper_than_1024_links_is_refused_before_kdl_parser() -> None:
    # A chain of 10,000 links crashed the interpreter (exit 139) in kdl_parser's recursion.
    with pytest.raises(ValueError, match=r"'long.urdf' is more than 1024 links deep \(at link 'l1024'"):
        mik.Robot.from_urdf_string(_chain(1025), base_link="l0", tip_link="l1024", source="long.urdf")
    assert mik.Robot.from_urdf_string(_chain(1024), base_link="l0", tip_link="l1023").n_joints == 1023


def test_marl_ik_solve_on_a_deep_urdf_exits_two_with_the_message(tmp_path: Path) -> None:
    exe = marl_ik_executable()
    path = tmp_path / "deep.urdf"
    path.write_text(_deep(50_000))
    out = subprocess.run([exe, "solve", "--robot", str(path), "--base", "base", "--tip", "tip", "--target", "0.1", "0.1",
                          "0.1"], capture_output=True, text=True, timeout=60)
    assert out.returncode == 2, out.stderr
    assert "nests its XML elements more than 1024 deep" in out.stderr


def test_loop_below_the_root_link_is_refused_by_name() -> None:
    # kdl_parser recursed forever on it (exit 139).
    xml = _robot(["base", "a", "b"], _joint("j1", "revolute", "base", "a") + _joint("j2", "revolute", "a", "b")
                 + _joint("j3", "revolute", "b", "a"))
    with pytest.raises(ValueError, match=r"link 'a' of 'loop.urdf' is reached twice from the root link"):
        mik.Robot.from_urdf_string(xml, base_link="base", tip_link="b", source="loop.urdf")


@pytest.mark.parametrize("kind", ["floating", "planar"])
def test_floating_and_planar_joints_in_the_chain_are_refused_by_name(kind: str) -> None:
    xml = _robot(["base", "a", "b", "tip"], _joint("j1", "revolute", "base", "a") + _joint("odd", kind, "a", "b")
                 + _joint("j2", "revolute", "b", "tip"))
    with pytest.raises(ValueError, match=f"joint 'odd' in 'odd.urdf' is a {kind} joint"):
        mik.Robot.from_urdf_string(xml, base_link="base", tip_link="tip", source="odd.urdf")
    assert mik.Robot.from_urdf_string(xml, base_link="b", tip_link="tip").joint_names == ["j2"]


def _mimic_urdf(mimic: str) -> str:
    return _robot(["base", "a", "b", "c"], _joint("j1", "revolute", "base", "a") + _joint("j2", "revolute", "a", "b")
                  + _joint("mm", "revolute", "b", "c", mimic))


def test_mimic_joint_follows_its_leader_and_is_not_an_actuator() -> None:
    coupled = mik.Robot.from_urdf_string(_mimic_urdf('<mimic joint="j2" multiplier="2" offset="0.1"/>'),
                                         base_link="base", tip_link="c")
    free = mik.Robot.from_urdf_string(_mimic_urdf(""), base_link="base", tip_link="c")
    assert coupled.joint_names == ["j1", "j2"]
    for q in ([0.3, -0.4], [-1.0, 1.0], [0.0, 0.0]):
        np.testing.assert_allclose(coupled.fk(q), free.fk([q[0], q[1], 2 * q[1] + 0.1]), rtol=0, atol=1e-12)
    result = mik.Solver(coupled, mik.SolverConfig.paper_baxter().replace(episodes=20)).solve(
        free.fk([0.2, 0.3, 0.7]), seed=0)
    assert result.q.shape == (2,)  # the follower is not solved for: it is 2 q[1] + 0.1
    np.testing.assert_allclose(coupled.fk(result.q), result.position, rtol=0, atol=1e-12)


def test_mimic_leader_outside_the_chain_is_refused_by_name() -> None:
    with pytest.raises(ValueError, match=r"joint 'mm' in 'm.urdf' mimics joint 'j1', which is not a movable joint"):
        mik.Robot.from_urdf_string(_mimic_urdf('<mimic joint="j1"/>'), base_link="a", tip_link="c", source="m.urdf")


def test_joint_origin_of_1e300_is_refused_by_name() -> None:
    xml = SPIN_SLIDE_URDF.replace('<origin xyz="0.2 0 0"', '<origin xyz="1e300 0 0"')
    with pytest.raises(ValueError, match=r"joint 'slide' in 'far.urdf' has origin xyz \(1.0000000000000001e\+300, 0, 0\)"):
        mik.Robot.from_urdf_string(xml, base_link="base", tip_link="tip", source="far.urdf")


def test_reach_beyond_a_million_metres_is_refused_when_the_robot_is_built() -> None:
    with pytest.raises(ValueError, match=r"length must be at most 1000000 m \(Robot::kMaxReach\)"):
        mik.Robot.planar(n_joints=6, length=1e300)
    xml = SPIN_SLIDE_URDF.replace('upper="0.5"', 'upper="1e7"')
    with pytest.raises(ValueError, match=r"the reach bound of 'spin_slide' is 10000000\.\d+ m, more than"):
        mik.Robot.from_urdf_string(xml, base_link="base", tip_link="tip")
