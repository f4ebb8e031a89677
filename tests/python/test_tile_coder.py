"""Tests of marl_ik_cpp.TileCoder, seen through Solver(robot, config).tile_coder:
one feature per tiling, locality, the periodic azimuth, offsets, shapes and the
ranges of both presets. Mirrors tests/cpp/test_tile_coder.cpp."""

from __future__ import annotations

import gc
import math

import numpy as np
import pytest

import marl_ik_cpp as mik


def from_spherical(r: float, phi: float, theta: float, origin: np.ndarray) -> np.ndarray:
    """The point at spherical (r, phi, theta) about origin."""
    return origin + r * np.array([math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta)])


def shared_features(coder: mik.TileCoder, a: np.ndarray, b: np.ndarray) -> int:
    """Number of active features the two positions have in common."""
    return len(set(coder.active_features(a)) & set(coder.active_features(b)))


def assert_one_feature_per_tiling(coder: mik.TileCoder, p: np.ndarray) -> None:
    features = coder.active_features(p)
    assert len(features) == coder.tilings
    for k, f in enumerate(features):
        assert k * coder.tiles_per_tiling <= f < (k + 1) * coder.tiles_per_tiling, (k, f, p)


# --- shape ------------------------------------------------------------------------------


def test_planar_coder_has_two_dimensions(planar_solver: mik.Solver) -> None:
    coder = planar_solver.tile_coder
    assert coder.dims == 2
    assert coder.tilings == 4
    # R is not periodic: 40 + 1 positions; phi wraps: 24 positions.
    assert coder.tiles_per_tiling == 41 * 24
    assert coder.n_features == 4 * 41 * 24
    assert coder.widths.shape == (2,)
    assert coder.widths[0] == pytest.approx(1.0 / 40, abs=1e-15)
    assert coder.widths[1] == pytest.approx(2 * math.pi / 24, abs=1e-15)
    assert coder.origin.tolist() == [0.0, 0.0, 0.0]
    assert coder.ranges == {"r_min": 0.0, "r_max": 1.0, "theta_min": 0.0, "theta_max": math.pi}


def test_planar_coder_ignores_theta_tiles(planar_robot: mik.Robot) -> None:
    coder = mik.Solver(planar_robot, mik.SolverConfig(tiles=(40, 24, 7))).tile_coder
    assert coder.dims == 2
    assert coder.tiles_per_tiling == 41 * 24


def test_baxter_coder_has_three_dimensions_about_the_shoulder(baxter_solver: mik.Solver) -> None:
    coder = baxter_solver.tile_coder
    assert coder.dims == 3
    assert coder.tilings == 4
    assert coder.tiles_per_tiling == 31 * 6 * 21
    assert coder.n_features == 4 * 31 * 6 * 21
    assert coder.widths.shape == (3,)
    assert np.array_equal(coder.origin, baxter_solver.robot.origin)
    ranges = coder.ranges
    # Estimated from FK: the reference reach from the shoulder is 0.031 .. 1.278 m, the proven
    # bound 1.2814 m. Measured 0.0067 .. 1.3019 m (was 1.1 < r_max < 1.35, r_min < 0.05): the
    # margin of 2 % of the sampled span covers the bound and cannot go 2 % beyond it.
    reach = baxter_solver.robot.reach
    assert reach <= ranges["r_max"] <= 1.02 * reach
    assert 0.0 <= ranges["r_min"] <= 0.031
    assert 0.0 <= ranges["theta_min"] < ranges["theta_max"] <= math.pi
    assert coder.widths[0] == pytest.approx((ranges["r_max"] - ranges["r_min"]) / 30, rel=1e-12)
    assert coder.widths[1] == pytest.approx(2 * math.pi / 6, rel=1e-12)
    assert coder.widths[2] == pytest.approx((ranges["theta_max"] - ranges["theta_min"]) / 20, rel=1e-12)


def test_estimated_ranges_are_deterministic(baxter_robot: mik.Robot, baxter_solver: mik.Solver) -> None:
    again = mik.Solver(baxter_robot, mik.SolverConfig.paper_baxter()).tile_coder
    assert again.ranges == baxter_solver.tile_coder.ranges


def test_given_ranges_come_from_the_config(planar_robot: mik.Robot) -> None:
    config = mik.SolverConfig(r_max=2.0, r_min=0.5)
    assert mik.Solver(planar_robot, config).tile_coder.ranges["r_min"] == 0.5
    assert mik.Solver(planar_robot, config).tile_coder.ranges["r_max"] == 2.0


# --- offsets --------------------------------------------------------------------------------


def test_planar_offsets_have_shape_tilings_by_two_and_are_k_over_t(planar_solver: mik.Solver) -> None:
    offsets = planar_solver.tile_coder.offsets
    assert offsets.shape == (4, 2)
    assert offsets.dtype == np.float64
    for k in range(4):
        assert offsets[k].tolist() == [k / 4, k / 4]


def test_offsets_shape_follows_the_number_of_tilings(planar_robot: mik.Robot, baxter_robot: mik.Robot) -> None:
    assert mik.Solver(planar_robot, mik.SolverConfig(tilings=8)).tile_coder.offsets.shape == (8, 2)
    baxter = mik.SolverConfig.paper_baxter().replace(tilings=5)
    assert mik.Solver(baxter_robot, baxter).tile_coder.offsets.shape == (5, 3)


def test_baxter_offsets_are_asymmetric_odd_multiples_modulo_one(baxter_solver: mik.Solver) -> None:
    offsets = baxter_solver.tile_coder.offsets
    assert offsets.shape == (4, 3)
    for k in range(4):
        for d in range(3):
            assert offsets[k, d] == pytest.approx(math.fmod(k * (2 * d + 1) / 4, 1.0), abs=1e-15)
    # By hand: tiling 1 of 4 is shifted by (1/4, 3/4, 5/4 mod 1) = (0.25, 0.75, 0.25).
    assert offsets[1].tolist() == [0.25, 0.75, 0.25]


def test_single_tile_dimension_is_not_shifted(baxter_robot: mik.Robot) -> None:
    config = mik.SolverConfig.paper_baxter().replace(tiles=(10, 12, 1), offsets=mik.OffsetMode.uniform)
    coder = mik.Solver(baxter_robot, config).tile_coder
    assert coder.tiles_per_tiling == 11 * 12
    assert coder.offsets[:, 2].tolist() == [0.0] * 4
    assert coder.offsets[:, 0].tolist() == [0.0, 0.25, 0.5, 0.75]


# --- active features -------------------------------------------------------------------------


def test_one_active_feature_per_tiling_in_its_own_block(
    planar_solver: mik.Solver, baxter_solver: mik.Solver
) -> None:
    rng = np.random.default_rng(11)
    for coder, planar in ((planar_solver.tile_coder, True), (baxter_solver.tile_coder, False)):
        for _ in range(200):
            p = rng.uniform(-1.5, 1.5, size=3)
            if planar:
                p[2] = 0.0
            assert_one_feature_per_tiling(coder, p)


def test_features_match_hand_computed_indices(planar_solver: mik.Solver) -> None:
    # 4 uniform tilings: R width 0.025 m (41 positions), phi width 15 deg (24 positions);
    # tile = i_r + 41 * i_phi, feature = k * 984 + tile. R = 0.51, phi = 0:
    # u_r = 20.4 -> 20.4, 20.65, 20.9, 21.15 -> i_r = 20, 20, 20, 21; i_phi = 0.
    coder = planar_solver.tile_coder
    assert coder.active_features([0.51, 0.0, 0.0]) == [20, 984 + 20, 2 * 984 + 20, 3 * 984 + 21]
    # phi = 100 deg: u_phi = 6.667 -> 6.667, 6.917, 7.167, 7.417 -> i_phi = 6, 6, 7, 7.
    phi = math.radians(100.0)
    assert coder.active_features([0.51 * math.cos(phi), 0.51 * math.sin(phi), 0.0]) == [
        20 + 41 * 6, 984 + 20 + 41 * 6, 2 * 984 + 20 + 41 * 7, 3 * 984 + 21 + 41 * 7,
    ]


def test_neighbours_share_tiles(planar_solver: mik.Solver, baxter_solver: mik.Solver) -> None:
    flat = planar_solver.tile_coder
    assert shared_features(flat, np.array([0.51, 0.2, 0.0]), np.array([0.5101, 0.2001, 0.0])) == 4
    coder = baxter_solver.tile_coder
    rng = np.random.default_rng(5)
    for _ in range(100):
        p = from_spherical(rng.uniform(0.2, 1.1), rng.uniform(0, 2 * math.pi), rng.uniform(0.3, 2.7), coder.origin)
        q = p + np.array([1e-6, -1e-6, 1e-6])
        assert shared_features(coder, p, q) >= coder.tilings - 1


def test_far_points_share_no_tile(planar_solver: mik.Solver, baxter_solver: mik.Solver) -> None:
    flat = planar_solver.tile_coder
    assert shared_features(flat, np.array([0.9, 0.0, 0.0]), np.array([-0.2, 0.3, 0.0])) == 0
    assert shared_features(flat, np.array([0.9, 0.0, 0.0]), np.array([0.3, 0.0, 0.0])) == 0
    coder = baxter_solver.tile_coder
    assert shared_features(coder, from_spherical(1.0, 0.5, 0.5, coder.origin),
                           from_spherical(0.4, 3.5, 2.5, coder.origin)) == 0


@pytest.mark.parametrize("which", ["planar", "baxter"])
def test_phi_wraps_around_two_pi(which: str, planar_solver: mik.Solver, baxter_solver: mik.Solver) -> None:
    coder = (planar_solver if which == "planar" else baxter_solver).tile_coder
    a = from_spherical(0.5, 0.001, math.pi / 2, coder.origin)
    b = from_spherical(0.5, 2 * math.pi - 0.001, math.pi / 2, coder.origin)
    # The two points sit at the two ends of the azimuth range ...
    assert coder.spherical(a)[1] == pytest.approx(0.001, abs=1e-9)
    assert coder.spherical(b)[1] == pytest.approx(2 * math.pi - 0.001, abs=1e-9)
    # ... yet, 0.002 rad apart, they share tiles in the periodic dimension.
    assert shared_features(coder, a, b) >= 1


def test_radius_beyond_the_range_is_clamped(planar_solver: mik.Solver) -> None:
    coder = planar_solver.tile_coder
    assert coder.active_features([5.0, 0.0, 0.0]) == coder.active_features([50.0, 0.0, 0.0])
    assert_one_feature_per_tiling(coder, np.array([1e6, 1e6, 0.0]))


def test_spherical_of_known_points(baxter_solver: mik.Solver) -> None:
    coder = baxter_solver.tile_coder
    o = coder.origin
    cases = [
        ((0.0, 0.0, 2.0), (2.0, 0.0, 0.0)),
        ((0.0, 0.0, -1.0), (1.0, 0.0, math.pi)),
        ((0.0, 1.0, 0.0), (1.0, math.pi / 2, math.pi / 2)),
        ((0.0, -1.0, 0.0), (1.0, 3 * math.pi / 2, math.pi / 2)),  # phi in [0, 2 pi)
        ((1.0, 1.0, math.sqrt(2.0)), (2.0, math.pi / 4, math.pi / 4)),
        ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
    ]
    for offset, expected in cases:
        s = coder.spherical(o + np.array(offset))
        assert s.shape == (3,)
        np.testing.assert_allclose(s, expected, rtol=0, atol=1e-12, err_msg=str(offset))


def test_active_features_and_spherical_check_the_size_of_p(planar_solver: mik.Solver) -> None:
    coder = planar_solver.tile_coder
    with pytest.raises(ValueError, match=r"^p must have size 3, got 2$"):
        coder.active_features([0.5, 0.2])
    with pytest.raises(ValueError, match=r"^p must have size 3, got 4$"):
        coder.spherical([0.5, 0.2, 0.0, 1.0])
    with pytest.raises(ValueError, match=r"^p must be 1-D"):
        coder.active_features(np.zeros((1, 3)))


def test_tile_coder_outlives_its_solver(planar_robot: mik.Robot) -> None:
    coder = mik.Solver(planar_robot, mik.SolverConfig()).tile_coder
    gc.collect()
    assert coder.n_features == 4 * 41 * 24
    assert coder.active_features([0.51, 0.0, 0.0])[0] == 20
