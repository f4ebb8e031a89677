"""Robot.continuum from Python: the closed forms, an independent implementation, the
presets, every validation message, and solves with SolverConfig.for_robot."""

from __future__ import annotations

import numpy as np
import pytest

import marl_ik_cpp as mik

TOL = 1e-9  # [m]


def _rz(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def _in_plane_arc(kappa: float, length: float) -> np.ndarray:
    """Webster & Jones (2010): the arc in the x-z plane, Ry(theta) and r (1 - cos theta, 0, sin theta)."""
    h = np.eye(4)
    if kappa == 0.0:
        h[2, 3] = length
        return h
    t, r = kappa * length, 1.0 / kappa
    h[:3, :3] = [[np.cos(t), 0, np.sin(t)], [0, 1, 0], [-np.sin(t), 0, np.cos(t)]]
    h[:3, 3] = [r * (1 - np.cos(t)), 0, r * np.sin(t)]
    return h


def _reference_tip(sections) -> np.ndarray:
    """Product of Rz(phi) arc Rz(-phi) over the sections (kappa, phi, length)."""
    t = np.eye(4)
    for kappa, phi, length in sections:
        t = t @ _rz(phi) @ _in_plane_arc(kappa, length) @ _rz(-phi)
    return t[:3, 3]


def test_three_section_bend_arm_matches_an_independent_product_of_transforms() -> None:
    arm = mik.Robot.continuum(sections=3, section_length=0.04)
    rng = np.random.default_rng(0)
    for _ in range(50):
        q = rng.uniform(arm.lower, arm.upper)
        ref = _reference_tip([(q[2 * i] / 0.04, q[2 * i + 1], 0.04) for i in range(3)])
        assert np.linalg.norm(arm.fk(q) - ref) < TOL


def test_straight_and_quarter_circle_closed_forms() -> None:
    arm = mik.Robot.continuum(sections=1, section_length=0.05)
    r = 0.05 / (np.pi / 2)
    assert np.allclose(arm.fk([0.0, 2.0]), [0, 0, 0.05], atol=TOL, rtol=0)
    assert np.allclose(arm.fk([np.pi / 2, 0.0]), [r, 0, r], atol=TOL, rtol=0)
    assert np.allclose(arm.fk([np.pi / 2, -np.pi / 2]), [0, -r, r], atol=TOL, rtol=0)


@pytest.mark.parametrize("theta", [1e-3, 1e-4, 1e-6, 1e-10, 1e-14, 0.0])
def test_vanishing_curvature_tends_to_the_straight_arm(theta: float) -> None:
    arm = mik.Robot.continuum(sections=2, section_length=0.04)
    p = arm.fk([theta, 0.7, theta, -0.2])
    if theta >= 1e-10:
        ref = _reference_tip([(theta / 0.04, 0.7, 0.04), (theta / 0.04, -0.2, 0.04)])
        assert np.linalg.norm(p - ref) < TOL
    assert np.linalg.norm(p - [0, 0, 0.08]) <= 0.08 * theta + TOL


def test_tendon_arm_bends_towards_its_shortest_tendon() -> None:
    arm = mik.Robot.continuum(sections=1, section_length=0.05, actuation="tendons", tendon_radius=0.01)
    assert arm.joint_names == ["section1_l1", "section1_l2", "section1_l3"]
    assert np.allclose(arm.lower, 0.04) and np.allclose(arm.upper, 0.06)
    # tendon 1 (at phi = 0) shorter: theta = (l2 + l3 - 2 l1) / (3 d), the arc bends towards +x
    tip = arm.fk([0.045, 0.055, 0.055])
    theta, length = (0.11 - 0.09) / 3 / 0.01, 0.155 / 3
    assert np.allclose(tip, _reference_tip([(theta / length, 0.0, length)]), atol=TOL, rtol=0)
    assert tip[0] > 0 and abs(tip[1]) < 1e-15


def test_stiff_flop_preset_has_nine_chamber_lengths_and_a_proven_reach() -> None:
    arm = mik.Robot.continuum_preset("stiff_flop")
    assert (arm.n_joints, arm.n_active, arm.name, arm.model_kind) == (9, 9, "stiff_flop", "continuum")
    assert arm.reach == pytest.approx(0.18) and not arm.reach_estimated
    assert arm.continuum_params["actuation"] == "tendons"
    assert np.allclose(arm.fk(arm.rest), [0, 0, 0.15])
    q = np.random.default_rng(1).uniform(arm.lower, arm.upper, size=(500, 9))
    assert max(np.linalg.norm(arm.fk(v)) for v in q) <= arm.reach


def test_continuum_params_rebuild_the_same_robot() -> None:
    arm = mik.Robot.continuum(sections=2, lengths=[0.03, 0.05], bend_max=1.0, name="mine")
    again = mik.Robot.continuum(**arm.continuum_params)
    assert again.fingerprint == arm.fingerprint and again.name == "mine"
    assert mik.Robot.planar().continuum_params is None


def test_points_draw_the_curved_shape_and_end_at_the_tip() -> None:
    arm = mik.Robot.continuum_preset("3x40")
    q = np.array([1.2, 0.3, 0.8, -2.0, 1.5, 1.0])
    pts = arm.points(q, per_section=10)
    assert pts.shape == (31, 3)
    assert np.allclose(pts[0], 0) and np.allclose(pts[-1], arm.fk(q))
    assert np.all(np.linalg.norm(np.diff(pts, axis=0), axis=1) <= 0.004 + 1e-12)  # 10 chords per 40 mm
    assert arm.points(q).shape == (4, 3)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"sections": 0}, r"sections must be in \[1, 1024\], got 0"),
        ({"section_length": 0.0}, r"section_length must be > 0, got 0"),
        ({"section_length": float("nan")}, r"section_length must be finite"),
        ({"lengths": [0.04]}, r"lengths must have size 3, got 1"),
        ({"lengths": [0.04, 0.04, -0.1]}, r"lengths\[2\] must be finite and > 0, got -0.1"),
        ({"bend_max": -1.0}, r"bend_max must be in \(0, 2 pi\], got -1"),
        ({"actuation": "tendons", "tendon_radius": 0.0}, r"tendon_radius must be > 0, got 0"),
        ({"actuation": "tendons", "stretch": 1.5}, r"stretch must be in \(0, 1\), got 1.5"),
        ({"actuation": "muscles"}, r"actuation must be 'bend' or 'tendons', got 'muscles'"),
    ],
)
def test_every_continuum_parameter_is_validated_by_name(kwargs: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        mik.Robot.continuum(**kwargs)


def test_unknown_preset_and_non_positive_tendon_limits_are_named() -> None:
    with pytest.raises(ValueError, match=r"preset must be 'stiff_flop', '2x40' or '3x40', got 'x'"):
        mik.Robot.continuum_preset("x")
    arm = mik.Robot.continuum_preset("stiff_flop")
    lower = arm.lower.copy()
    lower[7] = -0.01
    with pytest.raises(ValueError, match=r"lower\[7\] \(section3_l2\) = -0.01: a tendon length must stay > 0"):
        arm.with_limits(lower, arm.upper)


def test_for_robot_scales_the_increments_to_the_actuators() -> None:
    bend = mik.SolverConfig.for_robot(mik.Robot.continuum_preset("3x40"))
    tendons = mik.SolverConfig.for_robot(mik.Robot.continuum_preset("stiff_flop"))
    # largest increment 0.175 / pi of the narrowest range: pi / 2 rad, and 20 mm of tendon
    assert max(bend.actions) == pytest.approx(0.175 / 2)
    assert max(tendons.actions) == pytest.approx(0.175 / np.pi * 0.02)
    assert len(tendons.actions) == 9 and 0.0 in tendons.actions
    assert tendons.ranges == mik.RangeMode.estimate


@pytest.mark.parametrize("preset", ["stiff_flop", "3x40", "2x40"])
def test_for_robot_reaches_random_reachable_targets(preset: str) -> None:
    # A small version of the acceptance run (python bench/choices.py continuum: 200 targets). Its
    # level, >= 95 % (issue 10), is 12 of these 12; measured: 12 of 12 on every preset.
    arm = mik.Robot.continuum_preset(preset)
    targets = mik.targets.random_reachable(arm, 12, seed=5)
    results = mik.Solver(arm, mik.SolverConfig.for_robot(arm)).solve_many(targets, seed=0, threads=2)
    assert sum(r.reached for r in results) == 12, [r.status.name for r in results]
    assert all(r.error <= 0.008 for r in results if r.reached)


def test_with_rest_and_with_locked_work_on_a_continuum_arm() -> None:
    arm = mik.Robot.continuum_preset("2x40").with_rest([0.5, 0.0, 0.5, 0.0]).with_locked(["section1_phi"])
    assert arm.n_active == 3
    res = mik.Solver(arm, mik.SolverConfig.for_robot(arm)).solve(arm.fk([0.9, 0.0, 0.3, 1.0]), seed=0)
    assert res.q[1] == 0.0


def test_continuum_sweep_writes_rows_figures_and_a_report_section(tmp_path) -> None:
    from marl_ik_cpp import experiment, plots, report
    from marl_ik_cpp.experiment import continuum

    results = continuum.continuum_sweep(("3x40",), n=4, seed=0, out_dir=tmp_path, threads=2, progress=False)
    res = results["3x40"]
    assert res.name == "continuum_3x40" and len(res.rows) == 4
    assert res.rows[0]["robot"] == {"kind": "continuum", "preset": "3x40"}
    assert res.rows[0]["config"]["actions"] == list(mik.SolverConfig.for_robot(mik.Robot.continuum_preset("3x40")).actions)
    assert experiment.rows_match(experiment.rerun_row(res.rows[1]), res.rows[1])
    figures = plots.make_all(tmp_path)
    assert str(tmp_path / "continuum_3x40_shapes.png") in figures
    text = "\n".join(report.continuum_section(tmp_path, {}))
    assert "## Beyond the paper: constant-curvature continuum arms" in text
    assert "| 3x40 | 3 sections of 40 mm" in text and "![3x40 shapes](continuum_3x40_shapes.png)" in text
    assert report.continuum_summary_rows(tmp_path)[0].startswith("| (ours) continuum arm 3x40, 4 random reachable")


def test_arm_points_follow_the_curved_sections() -> None:
    from marl_ik_cpp import plots

    arm = mik.Robot.continuum_preset("2x40")
    q = [1.0, 0.5, 1.2, -1.0]
    pts = plots.arm_points({"kind": "continuum", "preset": "2x40"}, q)
    assert pts.shape == (1 + 2 * plots.PER_SECTION, 3)
    assert np.allclose(pts[-1], arm.fk(q)) and np.allclose(pts, plots.arm_points(arm, q))
