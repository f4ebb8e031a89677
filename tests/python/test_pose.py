"""Tip frames and pose value types: Robot.fk_pose on every arm kind, from_function arms that
return 4 x 4 frames, the tool axis, and the checks and orientation errors of
marl_ik_cpp (pose_from_quaternion, rotation_error, ...). Mirrors tests/cpp/test_pose.cpp and the
frame tests of tests/cpp/test_robot.cpp and test_continuum.cpp."""

from __future__ import annotations

import copy
import math
import pickle
import re
import xml.etree.ElementTree as ET
from typing import Any

import numpy as np
import pytest

import marl_ik_cpp as mik

QUAT_TOLERANCE = 1e-6  # the reference file rounds quaternion entries to 6 decimals


def _axis_angle(angle: float, axis: Any) -> np.ndarray:
    """Rodrigues' formula, written out (no marl_ik_cpp)."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * kx + (1 - math.cos(angle)) * kx @ kx


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    return _axis_angle(rng.uniform(0, math.pi), rng.normal(size=3))


def _pose(r: np.ndarray, p: Any) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = r
    out[:3, 3] = p
    return out


# --- an independent URDF chain: Trans(xyz) Rz(y) Ry(p) Rx(r) Rot(axis, q) per joint ----------


def _rpy(r: float, p: float, y: float) -> np.ndarray:
    return _axis_angle(y, [0, 0, 1]) @ _axis_angle(p, [0, 1, 0]) @ _axis_angle(r, [1, 0, 0])


def urdf_chain_pose(xml: str, base: str, tip: str, q: np.ndarray) -> np.ndarray:
    """The tip frame of the chain base -> tip of a URDF (revolute, continuous, prismatic and
    fixed joints), as the product of its joints' transforms; q in chain order of the moving joints."""
    joints = {j.find("child").get("link"): j for j in ET.fromstring(xml).findall("joint")}  # not <transmission>
    chain = []
    link = tip
    while link != base:
        chain.append(joints[link])
        link = joints[link].find("parent").get("link")
    t = np.eye(4)
    values = iter(q)
    for joint in reversed(chain):
        origin = joint.find("origin")
        xyz = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
        rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
        t = t @ _pose(_rpy(*rpy), xyz)
        kind = joint.get("type")
        if kind == "fixed":
            continue
        axis_el = joint.find("axis")
        axis = [float(v) for v in (axis_el.get("xyz") if axis_el is not None else "1 0 0").split()]
        value = next(values)
        if kind == "prismatic":
            t = t @ _pose(np.eye(3), value * np.asarray(axis) / np.linalg.norm(axis))
        else:
            t = t @ _pose(_axis_angle(value, axis), [0, 0, 0])
    return t


# --- KDL chains -----------------------------------------------------------------------------


def test_baxter_tip_frame_matches_pinocchio_reference(baxter_robot: mik.Robot, fk_reference: dict) -> None:
    assert baxter_robot.has_orientation
    for i, case in enumerate(fk_reference["cases"]):
        pose = baxter_robot.fk_pose(case["q"])
        assert pose.shape == (4, 4) and pose.dtype == np.float64
        np.testing.assert_allclose(pose[:3, 3], case["tip"], rtol=0, atol=1e-6, err_msg=f"case {i}")
        x, y, z, w = case["tip_rotation_quat_xyzw"]
        reference = np.array([w, x, y, z])
        ours = mik.quaternion_from_rotation(pose[:3, :3])
        if ours @ reference < 0:
            reference = -reference
        np.testing.assert_allclose(ours, reference, rtol=0, atol=QUAT_TOLERANCE, err_msg=f"case {i}")


def test_baxter_tip_frame_is_the_product_of_its_urdf_joint_transforms(baxter_robot: mik.Robot) -> None:
    rng = np.random.default_rng(2)
    xml = mik.Robot.baxter_left_arm_urdf()
    for _ in range(50):
        q = rng.uniform(baxter_robot.lower, baxter_robot.upper)
        expected = urdf_chain_pose(xml, "base", "left_gripper", q)
        np.testing.assert_allclose(baxter_robot.fk_pose(q), expected, rtol=0, atol=1e-12)


def test_pose_translation_is_fk_bit_for_bit_on_every_arm_kind(baxter_robot: mik.Robot) -> None:
    rng = np.random.default_rng(4)
    arms = [baxter_robot, mik.Robot.planar(), mik.Robot.continuum_preset("3x40"),
            mik.Robot.continuum_preset("stiff_flop")]
    for arm in arms:
        for _ in range(20):
            q = rng.uniform(arm.lower, arm.upper)
            pose = arm.fk_pose(q)
            assert pose[:3, 3].tobytes() == arm.fk(q).tobytes(), arm.name
            assert pose[3].tolist() == [0.0, 0.0, 0.0, 1.0]
            mik.check_pose(pose, name="frame")


def test_planar_tip_frame_turns_by_the_sum_of_the_joints() -> None:
    q = [0.3, -1.1, 0.5]
    pose = mik.Robot.planar(n_joints=3, length=3.0).fk_pose(q)
    np.testing.assert_allclose(pose[:3, :3], _axis_angle(sum(q), [0, 0, 1]), rtol=0, atol=1e-15)


# --- continuum arms -------------------------------------------------------------------------


def test_continuum_section_turns_about_the_normal_of_its_bending_plane() -> None:
    arm = mik.Robot.continuum(sections=1, section_length=0.05)
    theta, phi = 0.7, 0.4
    pose = arm.fk_pose([theta, phi])
    np.testing.assert_allclose(pose[:3, :3], _axis_angle(theta, [-math.sin(phi), math.cos(phi), 0]), atol=1e-15)
    tangent = [math.cos(phi) * math.sin(theta), math.sin(phi) * math.sin(theta), math.cos(theta)]
    np.testing.assert_allclose(pose[:3, 2], tangent, atol=1e-15)


def test_straight_continuum_arm_keeps_the_base_orientation() -> None:
    arm = mik.Robot.continuum_preset("3x40")
    pose = arm.fk_pose([0, 1.0, 0, -2.0, 0, 3.0])  # phi does not twist a straight section
    np.testing.assert_allclose(pose, _pose(np.eye(3), [0, 0, 0.12]), atol=1e-15)


# --- functions returning frames --------------------------------------------------------------


def _wrapped_baxter_frames(baxter: mik.Robot) -> mik.Robot:
    return mik.Robot.from_function(baxter.fk_pose, baxter.lower, baxter.upper, rest=baxter.rest,
                                   names=baxter.joint_names, origin=baxter.origin, reach=baxter.reach,
                                   returns="pose").with_locked(["left_w2"])


def test_function_returning_the_baxter_frames_equals_the_kdl_arm_bit_for_bit(baxter_robot: mik.Robot) -> None:
    wrapped = _wrapped_baxter_frames(baxter_robot)
    assert wrapped.has_orientation and wrapped.model_kind == "function"
    rng = np.random.default_rng(6)
    for _ in range(100):
        q = rng.uniform(baxter_robot.lower, baxter_robot.upper)
        assert wrapped.fk_pose(q).tobytes() == baxter_robot.fk_pose(q).tobytes()
        assert wrapped.fk(q).tobytes() == baxter_robot.fk(q).tobytes()
    cfg = mik.SolverConfig.paper_baxter().replace(episodes=40)
    a = mik.Solver(wrapped, cfg).solve([0.6, 0.5, 0.2], seed=3)
    b = mik.Solver(baxter_robot, cfg).solve([0.6, 0.5, 0.2], seed=3)
    assert a.q.tobytes() == b.q.tobytes() and (a.status, a.actions) == (b.status, b.actions)


def test_position_function_has_no_orientation_and_fk_pose_names_the_robot() -> None:
    arm = mik.Robot.from_function(lambda q: [q[0], 0.0, 0.0], [-1.0], [1.0], origin=[0, 0, 0], reach=1.0,
                                  name="slider")
    assert not arm.has_orientation
    with pytest.raises(ValueError, match=re.escape("robot 'slider' has no tip orientation: its function model "
                                                   "gives the tip position only")):
        arm.fk_pose([0.0])


def _frame_robot(frame: Any) -> mik.Robot:
    def my_pose(q: np.ndarray) -> Any:
        return frame

    return mik.Robot.from_function(my_pose, [-1.0], [1.0], origin=[0, 0, 0], reach=1.0, name="arm",
                                   returns="pose")


PREFIX = "fk function 'my_pose' of robot 'arm' returned a bad tip frame for q = [0.5]: "
BAD_FRAMES = [
    (np.eye(4)[:3], PREFIX + "frame must be a 4 x 4 homogeneous transform, got shape (3, 4)"),
    (_pose(np.eye(3), [np.nan, 0, 0]), PREFIX + "frame[0, 3] must be finite, got nan"),
    (np.vstack([np.eye(4)[:3], [0, 0, 0.5, 1]]),
     PREFIX + "frame[3, :] (the last row) must be (0, 0, 0, 1), got (0, 0, 0.5, 1)"),
    (_pose(np.diag([1.0, 1.01, 1.0]), [0, 0, 0]),
     PREFIX + "frame[:3, :3] is not a rotation: its columns are not orthonormal"),
    (_pose(np.diag([1.0, 1.0, -1.0]), [0, 0, 0]),
     PREFIX + "frame[:3, :3] is a reflection, not a rotation: its determinant is -1"),
]


@pytest.mark.parametrize(("frame", "message"), BAD_FRAMES, ids=["shape", "nan", "last-row", "not-rotation", "det"])
def test_bad_frames_name_the_function_the_robot_and_the_rule(frame: np.ndarray, message: str) -> None:
    arm = _frame_robot(frame)
    with pytest.raises(ValueError, match=re.escape(message)):
        arm.fk_pose([0.5])
    with pytest.raises(ValueError, match=re.escape(message)):
        arm.fk([0.5])  # the position comes from the same checked frame


@pytest.mark.parametrize("frame", [np.eye(4).ravel(), "frame", None], ids=["1-D", "text", "none"])
def test_frames_that_are_not_2d_arrays_name_the_function_and_the_robot(frame: Any) -> None:
    with pytest.raises(ValueError, match=re.escape("fk function 'my_pose' of robot 'arm' must return the 4 x 4 tip "
                                                   "frame (returns='pose'), got")):
        _frame_robot(frame).fk_pose([0.5])


def test_frame_within_the_rotation_tolerance_is_kept_unchanged() -> None:
    frame = _pose(np.diag([1.0, 1.0 + 4e-7, 1.0]), [0.1, 0.2, 0.3])
    assert _frame_robot(frame).fk_pose([0.0]).tobytes() == frame.tobytes()


def test_returns_and_dims_are_checked() -> None:
    with pytest.raises(ValueError, match=re.escape("returns must be 'position' (fk returns the tip position) or "
                                                   "'pose' (the 4 x 4 tip frame), got 'frame'")):
        mik.Robot.from_function(lambda q: np.eye(4), [-1.0], [1.0], returns="frame")
    with pytest.raises(ValueError, match=re.escape("returns='pose' needs dims = 3 (a 4 x 4 frame is 3-D), got "
                                                   "dims = 2")):
        mik.Robot.from_function(lambda q: np.eye(4), [-1.0], [1.0], dims=2, returns="pose")


def test_position_function_is_unchanged_by_the_returns_keyword() -> None:
    def fk(q: np.ndarray) -> list[float]:
        return [q[0], 0.0, 0.0]

    a = mik.Robot.from_function(fk, [-1.0], [1.0])
    b = mik.Robot.from_function(fk, [-1.0], [1.0], returns="position")
    assert (a.origin.tobytes(), a.reach) == (b.origin.tobytes(), b.reach) and not b.has_orientation
    assert a.function is fk and b.function is fk


def test_pose_function_robot_pickles_with_its_returns_and_tool_axis(baxter_robot: mik.Robot) -> None:
    wrapped = _wrapped_baxter_frames(baxter_robot).with_tool_axis([1, 0, 0])
    back = pickle.loads(pickle.dumps(wrapped))
    assert back.has_orientation and back.tool_axis.tolist() == [1.0, 0.0, 0.0]
    assert back.locked_joints == ["left_w2"]
    q = baxter_robot.rest
    assert back.fk_pose(q).tobytes() == baxter_robot.fk_pose(q).tobytes()


# --- the tool axis ----------------------------------------------------------------------------


def test_tool_axis_defaults_to_z_and_is_normalised_in_copies(baxter_robot: mik.Robot) -> None:
    assert baxter_robot.tool_axis.tolist() == [0.0, 0.0, 1.0]
    tilted = baxter_robot.with_tool_axis([3, 0, 4])
    assert tilted.tool_axis.tolist() == [0.6, 0.0, 0.8]
    assert baxter_robot.tool_axis.tolist() == [0.0, 0.0, 1.0]
    assert tilted.fingerprint == baxter_robot.fingerprint
    for other in (pickle.loads(pickle.dumps(tilted)), copy.deepcopy(tilted), tilted.with_locked([])):
        assert other.tool_axis.tolist() == [0.6, 0.0, 0.8]


@pytest.mark.parametrize(("axis", "message"), [
    ([0, 0, 0], "tool_axis must be a direction, got a vector of length 0"),
    ([0, np.nan, 1], "tool_axis[1] must be finite, got nan"),
    ([0, 1], "tool_axis must have size 3, got 2"),
])
def test_bad_tool_axis_is_named(axis: list, message: str) -> None:
    with pytest.raises(ValueError, match=re.escape(message)):
        mik.Robot.planar().with_tool_axis(axis)


# --- value types -------------------------------------------------------------------------------


BAD_POSES = [
    (np.eye(4)[:3], "target must be a 4 x 4 homogeneous transform, got shape (3, 4)"),
    (_pose(np.eye(3), [0, np.nan, 0]), "target[1, 3] must be finite, got nan"),
    (np.vstack([np.eye(4)[:3], [0, 0, 0, 2]]), "target[3, :] (the last row) must be (0, 0, 0, 1), got (0, 0, 0, 2)"),
    (_pose(np.diag([1.5, 1.0, 1.0]), [0, 0, 0]),
     "target[:3, :3] is not a rotation: its columns are not orthonormal (the largest entry of |R^T R - I| is 1.25, "
     "more than kRotationTolerance = 1e-06)"),
    (_pose(-np.eye(3), [0, 0, 0]), "target[:3, :3] is a reflection, not a rotation: its determinant is -1"),
    (np.eye(4).ravel(), "target must be 2-D with 4 rows of 4 numbers (a 4 x 4 homogeneous transform), got 1 "
                        "dimensions"),
]


@pytest.mark.parametrize(("pose", "message"), BAD_POSES,
                         ids=["shape", "nan", "last-row", "not-rotation", "det", "1-D"])
def test_check_pose_names_the_argument_and_the_rule(pose: np.ndarray, message: str) -> None:
    with pytest.raises(ValueError, match=re.escape(message)):
        mik.check_pose(pose, name="target")


def test_check_pose_returns_the_pose_unchanged() -> None:
    pose = _pose(_axis_angle(0.7, [1, 2, 3]), [0.1, -0.2, 0.3])
    assert mik.check_pose(pose).tobytes() == pose.tobytes()
    assert mik.check_rotation(pose[:3, :3]).tobytes() == pose[:3, :3].tobytes()


def test_check_direction_normalises_and_names_a_zero_vector() -> None:
    assert mik.check_direction([0, 3, 4]).tolist() == [0.0, 0.6, 0.8]
    with pytest.raises(ValueError, match=re.escape("direction must be a direction, got a vector of length 0")):
        mik.check_direction([0, 0, 0], name="direction")
    with pytest.raises(ValueError, match=re.escape("axis must have size 3, got 4")):
        mik.check_direction([0, 0, 0, 1], name="axis")


def test_quaternions_round_trip_with_w_non_negative() -> None:
    rng = np.random.default_rng(8)
    for _ in range(100):
        r = _random_rotation(rng)
        q = mik.quaternion_from_rotation(r)
        assert q.shape == (4,) and q[0] >= 0 and abs(np.linalg.norm(q) - 1) < 1e-15
        np.testing.assert_allclose(mik.rotation_from_quaternion(q), r, rtol=0, atol=1e-14)
    h = math.sqrt(0.5)
    np.testing.assert_allclose(mik.rotation_from_quaternion([h, 0, 0, h]), _axis_angle(math.pi / 2, [0, 0, 1]),
                               atol=1e-15)
    pose = mik.pose_from_quaternion([1, 2, 3], [h, h, 0, 0])
    np.testing.assert_allclose(pose, _pose(_axis_angle(math.pi / 2, [1, 0, 0]), [1, 2, 3]), atol=1e-15)


def test_quaternion_of_the_wrong_norm_or_size_is_named() -> None:
    with pytest.raises(ValueError, match=re.escape("quaternion (w, x, y, z) must be a unit quaternion: its norm is "
                                                   "1.4142135623730951, more than kQuaternionNormTolerance = 0.001")):
        mik.rotation_from_quaternion([1, 1, 0, 0])
    with pytest.raises(ValueError, match=re.escape("quaternion must have size 4, got 3")):
        mik.pose_from_quaternion([0, 0, 0], [1, 0, 0])
    with pytest.raises(ValueError, match=re.escape("position must have size 3, got 2")):
        mik.pose_from_quaternion([0, 0], [1, 0, 0, 0])
    # printed with 4 decimals: accepted and normalised
    r = mik.rotation_from_quaternion([0.7071, 0, 0, 0.7071])
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-15)


def test_rotation_error_is_axis_times_angle_in_the_base_frame() -> None:
    rng = np.random.default_rng(10)
    for _ in range(100):
        current = _random_rotation(rng)
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = rng.uniform(0, math.pi)
        w = mik.rotation_error(current, _axis_angle(angle, axis) @ current)
        np.testing.assert_allclose(w, angle * axis, rtol=0, atol=1e-12)


@pytest.mark.parametrize("angle", [1e-15, 1e-9, 1e-3, math.pi - 1e-8, math.pi])
def test_rotation_error_is_exact_near_zero_and_pi(angle: float) -> None:
    axis = np.array([2.0, 3.0, 6.0]) / 7.0
    w = mik.rotation_error(np.eye(3), _axis_angle(angle, axis))
    assert abs(np.linalg.norm(w) - angle) <= 1e-12 * max(angle, 1e-3)
    assert min(np.linalg.norm(w / np.linalg.norm(w) - axis), np.linalg.norm(w / np.linalg.norm(w) + axis)) < 1e-9


def test_rotation_error_checks_its_rotations() -> None:
    with pytest.raises(ValueError, match=re.escape("target is a reflection, not a rotation")):
        mik.rotation_error(np.eye(3), -np.eye(3))


@pytest.mark.parametrize("angle", [1e-12, 1e-6, 1.0, math.pi - 1e-6, math.pi - 1e-12])
def test_angle_between_a_tool_axis_and_a_direction_is_exact_near_zero_and_pi(angle: float) -> None:
    d = [math.sin(angle), 0.0, math.cos(angle)]
    assert mik.angle_between([0, 0, 1], d) == pytest.approx(angle, rel=1e-14, abs=0)


def test_direction_error_turns_the_current_direction_onto_the_target() -> None:
    a, b = np.array([1.0, 2.0, 2.0]) / 3.0, np.array([0.0, 0.6, 0.8])
    w = mik.direction_error(a, 5 * b)
    np.testing.assert_allclose(_axis_angle(np.linalg.norm(w), w) @ a, b, atol=1e-15)
    opposite = mik.direction_error(a, -a)
    assert np.linalg.norm(opposite) == pytest.approx(math.pi) and abs(opposite @ a) < 1e-15
    with pytest.raises(ValueError, match=re.escape("target must be a direction, got a vector of length 0")):
        mik.direction_error(a, [0, 0, 0])
