"""Tests of marl_ik_cpp.SolverConfig: the paper presets (Tables 1 and 3), keyword
construction, one test per validation rule checking its message, and copies
(to_dict, replace, copy, pickle). Mirrors tests/cpp/test_config.cpp."""

from __future__ import annotations

import copy
import math
import pickle
from typing import Any

import numpy as np
import pytest

import marl_ik_cpp as mik

TABLE1_ACTIONS = [-0.087, -0.0349, -0.0175, 0.0, 0.0175, 0.0349, 0.087]
TABLE3_ACTIONS = [-0.175, -0.0349, -0.0175, -0.00873, 0.0, 0.00873, 0.0175, 0.0349, 0.175]


# --- presets --------------------------------------------------------------------------


def test_presets_and_defaults_are_valid() -> None:
    mik.SolverConfig().validate()
    mik.SolverConfig.paper_planar().validate()
    mik.SolverConfig.paper_baxter().validate()


def test_paper_planar_is_table_1() -> None:
    c = mik.SolverConfig.paper_planar()
    assert c.tilings == 4
    assert list(c.tiles) == [40, 24, 1]
    assert c.to_dict()["tiles"] == (40, 24, 1)
    assert c.alpha == 0.16
    assert c.epsilon == 0.1
    assert c.lambda_ == 0.9
    assert c.gamma == 1.0
    assert c.actions == TABLE1_ACTIONS
    assert c.episodes == 300
    assert c.steps == 100
    assert c.target_radius == 0.008
    assert c.reward_quantum == 0.001
    assert c.reward_guided is True
    assert c.ranges == mik.RangeMode.given
    assert (c.r_min, c.r_max) == (0.0, 1.0)  # the arm is 1 m long


def test_default_config_is_table_1() -> None:
    assert mik.SolverConfig().to_dict() == mik.SolverConfig.paper_planar().to_dict()


def test_paper_baxter_is_table_3() -> None:
    c = mik.SolverConfig.paper_baxter()
    assert c.tilings == 4
    assert list(c.tiles) == [30, 6, 20]
    assert c.to_dict()["tiles"] == (30, 6, 20)
    assert c.actions == TABLE3_ACTIONS
    assert len(c.actions) == 9
    assert c.alpha == 0.16
    assert c.epsilon == 0.1
    assert c.lambda_ == 0.9
    assert c.gamma == 1.0
    assert c.episodes == 300
    assert c.steps == 100
    assert c.target_radius == 0.008
    # The measured deviations from the paper (see config.cpp): ranges from FK, asymmetric offsets.
    assert c.ranges == mik.RangeMode.estimate
    assert c.offsets == mik.OffsetMode.asymmetric
    assert c.theta_max == pytest.approx(math.radians(46.0), abs=1e-15)


# --- keyword construction and field setting ------------------------------------------------


def test_constructor_keywords_set_fields() -> None:
    c = mik.SolverConfig(alpha=0.1, lambda_=0.5, tiles=(10, 12, 2), trace_mode=mik.TraceMode.accumulating,
                         actions=[-0.1, 0.0, 0.1], reward_guided=False)
    assert c.alpha == 0.1
    assert c.lambda_ == 0.5
    assert list(c.tiles) == [10, 12, 2]
    assert c.trace_mode == mik.TraceMode.accumulating
    assert c.actions == [-0.1, 0.0, 0.1]
    assert c.reward_guided is False
    assert c.epsilon == 0.1  # the others keep their Table 1 values


def test_constructor_rejects_unknown_keywords_by_name() -> None:
    with pytest.raises((AttributeError, TypeError), match="bogus"):
        mik.SolverConfig(bogus=1)  # type: ignore[call-arg]


def test_setting_a_field_keeps_the_value() -> None:
    c = mik.SolverConfig()
    c.episodes = 12
    c.tiles = [8, 8, 8]
    c.offsets = mik.OffsetMode.asymmetric
    c.ranges = mik.RangeMode.estimate
    assert c.episodes == 12
    assert list(c.tiles) == [8, 8, 8]
    assert c.offsets == mik.OffsetMode.asymmetric
    assert c.ranges == mik.RangeMode.estimate


# Each validated field, an out-of-range value and the start of the message naming it.
BAD_VALUES = [
    ("tilings", 0, r"^tilings must be >= 1, got 0"),
    ("tiles", (0, 24, 1), r"^tiles\[0\] \(n_r\) must be >= 1, got 0"),
    ("tiles", (40, 0, 1), r"^tiles\[1\] \(n_phi\) must be >= 1, got 0"),
    ("tiles", (40, 24, 0), r"^tiles\[2\] \(n_theta\) must be >= 1, got 0"),
    ("alpha", 0.0, r"^alpha must be in \(0, 1\], got 0"),
    ("alpha", 1.5, r"^alpha must be in \(0, 1\], got 1.5"),
    ("alpha", math.nan, r"^alpha must be finite"),
    ("epsilon", -0.1, r"^epsilon must be in \[0, 1\], got -0.1"),
    ("lambda_", 1.1, r"^lambda_ must be in \[0, 1\], got 1.1"),
    ("gamma", 2.0, r"^gamma must be in \[0, 1\], got 2"),
    ("trace_cutoff", 0.0, r"^trace_cutoff must be in \(0, 1\]"),
    ("episodes", 0, r"^episodes must be >= 1, got 0"),
    ("steps", 0, r"^steps must be >= 1, got 0"),
    ("target_radius", 0.0, r"^target_radius must be > 0, got 0"),
    ("target_radius", math.inf, r"^target_radius must be finite"),
    ("reward_quantum", -0.001, r"^reward_quantum must be > 0"),
    ("greedy_after", 0, r"^greedy_after must be >= 1, got 0"),
    ("divergence_limit", 0.0, r"^divergence_limit must be > 0"),
    ("actions", [], r"^actions must not be empty"),
    ("actions", [0.1, 0.1], r"^actions\[1\] = 0.1\d* duplicates actions\[0\]"),
    ("actions", [math.nan], r"^actions\[0\] must be finite, got nan"),
    ("r_min", -0.5, r"^r_min must be >= 0"),
    ("r_max", 0.0, r"^r_max must be > 0, got 0"),
    ("theta_min", -0.1, r"^theta_min must be in \[0, 3.14"),
    ("theta_max", 4.0, r"^theta_max must be in \[0, 3.14"),
]
BAD_IDS = [f"{field}={value!r}" for field, value, _ in BAD_VALUES]


@pytest.mark.parametrize(("field", "value", "message"), BAD_VALUES, ids=BAD_IDS)
def test_setting_a_field_out_of_range_raises_value_error_naming_it(field: str, value: Any, message: str) -> None:
    c = mik.SolverConfig()
    with pytest.raises(ValueError, match=message):
        setattr(c, field, value)


@pytest.mark.parametrize(("field", "value", "message"), BAD_VALUES, ids=BAD_IDS)
def test_constructor_keyword_out_of_range_raises_value_error_naming_it(field: str, value: Any, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        mik.SolverConfig(**{field: value})


@pytest.mark.parametrize(("field", "value", "message"), BAD_VALUES, ids=BAD_IDS)
def test_failed_set_leaves_the_old_value_unchanged(field: str, value: Any, message: str) -> None:
    c = mik.SolverConfig.paper_planar().replace(alpha=0.08, episodes=17, offsets=mik.OffsetMode.asymmetric)
    before = c.to_dict()
    with pytest.raises(ValueError, match=message):
        setattr(c, field, value)
    assert c.to_dict() == before
    c.validate()


def test_rules_between_fields_wait_for_validate_so_the_order_of_assignments_never_matters() -> None:
    c = mik.SolverConfig.paper_planar()
    c.r_min = 1.5  # above r_max = 1 for a moment: no error yet
    c.r_max = 2.0
    c.validate()
    assert (c.r_min, c.r_max) == (1.5, 2.0)
    c.r_max = 1.0
    with pytest.raises(ValueError, match=r"^r_max must be > r_min \(1.5\), got 1"):
        c.validate()
    with pytest.raises(ValueError, match=r"^r_max must be > r_min"):
        mik.Solver(mik.Robot.planar(), c)


def test_the_order_of_given_ranges_is_not_checked_while_ranges_are_estimated() -> None:
    c = mik.SolverConfig(ranges=mik.RangeMode.estimate, r_min=2.0, r_max=1.0)
    c.validate()
    with pytest.raises(ValueError, match=r"^r_max must be > r_min"):
        c.replace(ranges="given")


def test_validate_passes_silently_on_a_valid_config() -> None:
    mik.SolverConfig.paper_baxter().validate()
    mik.SolverConfig.paper_planar().validate()


def test_wrong_types_raise_type_error_naming_the_field_and_the_value() -> None:
    c = mik.SolverConfig()
    with pytest.raises(TypeError, match=r"^tiles must be a sequence of 3 integers, got \(1, 2\)"):
        c.tiles = (1, 2)
    with pytest.raises(TypeError, match=r"^tilings must be an integer, got 1.5"):
        c.tilings = 1.5
    with pytest.raises(TypeError, match=r"^tilings must be an integer, got True"):
        c.tilings = True
    with pytest.raises(TypeError, match=r"^alpha must be a number, got '0.1'"):
        c.alpha = "0.1"
    with pytest.raises(TypeError, match=r"^actions must be a sequence of numbers, got 0.1"):
        c.replace(actions=0.1)
    with pytest.raises(TypeError, match=r"^actions\[1\] must be a number, got 'x'"):
        c.actions = [0.1, "x"]
    with pytest.raises(TypeError, match=r"^episodes must be an integer, got '10'"):
        mik.SolverConfig.from_dict({"episodes": "10"})
    with pytest.raises(TypeError, match=r"^reward_guided must be True or False, got 1"):
        c.reward_guided = 1
    with pytest.raises(TypeError, match=r"^trace_mode must be a TraceMode or its name, got 3"):
        c.trace_mode = 3
    assert list(c.tiles) == [40, 24, 1]
    assert c.tilings == 4


def test_enum_fields_accept_their_names() -> None:
    c = mik.SolverConfig()
    c.trace_mode = "accumulating"
    c.offsets = "asymmetric"
    assert (c.trace_mode, c.offsets) == (mik.TraceMode.accumulating, mik.OffsetMode.asymmetric)
    assert mik.SolverConfig(ranges="estimate").ranges == mik.RangeMode.estimate
    with pytest.raises(ValueError, match=r"^trace_mode must be one of 'accumulating', 'replacing', got 'replace'"):
        c.trace_mode = "replace"


def test_mode_names_the_pipeline_and_is_auto_in_every_preset() -> None:
    SolveMode = mik.SolverConfig.SolveMode
    assert list(SolveMode.__members__) == ["paper", "precise", "auto"]
    for preset in (mik.SolverConfig(), mik.SolverConfig.paper_planar(), mik.SolverConfig.paper_baxter(),
                   mik.SolverConfig.for_robot(mik.Robot.continuum_preset("3x40"))):
        assert preset.mode == SolveMode.auto
        assert preset.to_dict()["mode"] == "auto"
    c = mik.SolverConfig(mode="precise")
    assert c.mode == SolveMode.precise
    c.mode = SolveMode.paper
    assert c.to_dict()["mode"] == "paper"
    c.set_from_text("mode", "auto")
    assert c.mode == SolveMode.auto
    with pytest.raises(ValueError, match=r"^mode must be one of 'paper', 'precise', 'auto', got 'staged'"):
        c.mode = "staged"
    with pytest.raises(TypeError, match=r"^mode must be a SolverConfig.SolveMode or its name, got 1"):
        c.mode = 1


def test_numpy_scalars_are_accepted() -> None:
    c = mik.SolverConfig(tilings=np.int64(8), alpha=np.float32(0.25), reward_guided=np.bool_(False))
    assert (c.tilings, c.alpha, c.reward_guided) == (8, 0.25, False)
    c.actions = np.array([-0.1, 0.1])
    assert c.actions == [-0.1, 0.1]


def test_set_from_text_is_the_command_lines_set() -> None:
    c = mik.SolverConfig()
    c.set_from_text("tiles", "8,8,1")
    c.set_from_text("lambda", "0.5")
    c.set_from_text("trace_mode", "accumulating")
    c.set_from_text("actions", "[-0.1, 0, 0.1]")
    c.set_from_text("reward_guided", "false")
    assert (list(c.tiles), c.lambda_, c.trace_mode, c.actions, c.reward_guided) == (
        [8, 8, 1], 0.5, mik.TraceMode.accumulating, [-0.1, 0.0, 0.1], False)
    with pytest.raises(ValueError, match=r"^tilings must be an integer, got '1.5'"):
        c.set_from_text("tilings", "1.5")
    with pytest.raises(ValueError, match=r"^SolverConfig has no field 'bogus'; fields: tilings, tiles"):
        c.set_from_text("bogus", "1")


# --- copies ----------------------------------------------------------------------------------


def test_to_dict_holds_every_field_as_plain_values() -> None:
    d = mik.SolverConfig.paper_baxter().to_dict()
    assert list(d) == mik.SolverConfig.field_names()
    assert set(d) >= {
        "tilings", "tiles", "offsets", "ranges", "r_min", "r_max", "theta_min", "theta_max", "alpha",
        "epsilon", "lambda_", "gamma", "trace_mode", "trace_cutoff", "actions", "episodes", "steps",
        "target_radius", "reward_quantum", "reward_guided", "greedy_after", "stop_on_convergence",
        "divergence_limit", "max_seconds", "attempts",
    }
    assert d["tiles"] == (30, 6, 20)
    assert d["offsets"] == "asymmetric"
    assert d["ranges"] == "estimate"
    assert d["trace_mode"] == "replacing"
    assert d["actions"] == TABLE3_ACTIONS
    for key, value in d.items():
        assert isinstance(value, (int, float, str, bool, tuple, list)), key


def test_to_dict_round_trips_through_the_constructor() -> None:
    original = mik.SolverConfig.paper_baxter().replace(alpha=0.25, trace_mode=mik.TraceMode.accumulating)
    d = original.to_dict()
    d["offsets"] = mik.OffsetMode.__members__[d["offsets"]]
    d["ranges"] = mik.RangeMode.__members__[d["ranges"]]
    d["trace_mode"] = mik.TraceMode.__members__[d["trace_mode"]]
    assert mik.SolverConfig(**d).to_dict() == original.to_dict()


@pytest.mark.parametrize("preset", ["paper_planar", "paper_baxter"])
def test_pickle_round_trip_equals_to_dict(preset: str) -> None:
    original = getattr(mik.SolverConfig, preset)().replace(alpha=0.08, episodes=42, lambda_=0.8)
    restored = pickle.loads(pickle.dumps(original))
    assert isinstance(restored, mik.SolverConfig)
    assert restored.to_dict() == original.to_dict()


def test_pickle_round_trip_keeps_every_enum() -> None:
    original = mik.SolverConfig(trace_mode=mik.TraceMode.accumulating, offsets=mik.OffsetMode.asymmetric,
                                ranges=mik.RangeMode.estimate)
    restored = pickle.loads(pickle.dumps(original))
    assert restored.trace_mode == mik.TraceMode.accumulating
    assert restored.offsets == mik.OffsetMode.asymmetric
    assert restored.ranges == mik.RangeMode.estimate


def test_pickle_round_trip_of_ranges_beyond_the_defaults() -> None:
    original = mik.SolverConfig()
    original.r_max = 3.0
    original.r_min = 1.5
    restored = pickle.loads(pickle.dumps(original))
    assert restored.to_dict() == original.to_dict()


def test_constructor_keywords_do_not_depend_on_their_order() -> None:
    assert mik.SolverConfig(r_max=3.0, r_min=1.5).r_min == 1.5
    assert mik.SolverConfig(r_min=1.5, r_max=3.0).r_min == 1.5
    assert mik.SolverConfig().replace(r_min=1.5, r_max=3.0).r_max == 3.0


def test_replace_returns_a_copy_and_does_not_modify_the_original() -> None:
    original = mik.SolverConfig.paper_planar()
    before = original.to_dict()
    changed = original.replace(alpha=0.05, episodes=10, actions=[-0.1, 0.1])
    assert changed is not original
    assert changed.alpha == 0.05
    assert changed.episodes == 10
    assert changed.actions == [-0.1, 0.1]
    assert original.to_dict() == before
    same = original.replace()
    assert same is not original
    assert same.to_dict() == before


def test_replace_with_a_bad_value_raises_and_keeps_the_original() -> None:
    original = mik.SolverConfig.paper_planar()
    before = original.to_dict()
    with pytest.raises(ValueError, match=r"^gamma must be in \[0, 1\]"):
        original.replace(gamma=-1.0)
    assert original.to_dict() == before


def test_copy_and_deepcopy_are_independent() -> None:
    original = mik.SolverConfig.paper_baxter()
    for clone in (copy.copy(original), copy.deepcopy(original)):
        assert clone is not original
        assert clone.to_dict() == original.to_dict()
        clone.alpha = 0.5
        assert original.alpha == 0.16


def test_repr_shows_the_main_fields() -> None:
    text = repr(mik.SolverConfig.paper_baxter())
    assert text.startswith("SolverConfig(")
    for part in ("tilings=4", "tiles=(30, 6, 20)", "alpha=0.16", "epsilon=0.1", "lambda_=0.9",
                 "trace_mode='replacing'", "actions=[-0.175, -0.0349", "episodes=300", "steps=100",
                 "target_radius=0.008", "reward_guided=True", "ranges='estimate'"):
        assert part in text, part
    for name in mik.SolverConfig.field_names():
        assert f"{name}=" in text, name


def test_enum_names() -> None:
    assert list(mik.TraceMode.__members__) == ["accumulating", "replacing"]
    assert list(mik.OffsetMode.__members__) == ["uniform", "asymmetric"]
    assert list(mik.RangeMode.__members__) == ["given", "estimate"]


def test_feature_counts_that_overflow_are_refused_by_name() -> None:
    arm = mik.Robot.planar()
    with pytest.raises(ValueError, match=r"tilings \(2182403\) x 984 tiles per tiling"):
        mik.Solver(arm, mik.SolverConfig(tilings=2182403))
    with pytest.raises(ValueError, match=r"tiles \(50000, 50000, 1\) give more than"):
        mik.Solver(mik.Robot.baxter_left_arm(), mik.SolverConfig.paper_baxter().replace(tiles=(50000, 50000, 1)))


def test_memory_capacity_has_a_documented_cap_named_in_its_error():
    # Issue 21, item 4: any int was accepted, and the memory grew until the kernel stepped in.
    with pytest.raises(ValueError, match=r"^memory_capacity must be <= 500000, got 500001$"):
        mik.SolverConfig(memory_capacity=500_001)
    assert mik.SolverConfig(memory_capacity=500_000).memory_capacity == 500_000


def test_for_robot_sizes_actions_by_the_joints_whose_range_is_not_degenerate_and_warns(caplog):
    # Issue 21, item 7: one joint of a function Baxter restricted to +-0.01 rad gave every
    # joint a largest action of 0.0011 rad (median samples 55 -> 8,440, 2 of 10 targets missed).
    import logging

    baxter = mik.Robot.baxter_left_arm()
    lower, upper = baxter.lower.copy(), baxter.upper.copy()

    def baxter_fk(q):
        return baxter.fk(q)

    def arm(lo, hi):
        return mik.Robot.from_function(baxter_fk, lo, hi, names=baxter.joint_names, origin=baxter.origin,
                                       reach=baxter.reach, name="function-baxter")

    wide = mik.SolverConfig.for_robot(arm(lower, upper))
    j = baxter.joint_names.index("left_e0")
    lower[j], upper[j] = -0.01, 0.01
    with caplog.at_level(logging.WARNING, logger="marl_ik_cpp"):
        narrow = mik.SolverConfig.for_robot(arm(lower, upper))
    assert narrow.actions == wide.actions
    assert max(narrow.actions) > 0.1
    assert "robot 'function-baxter': joint 'left_e0' has a range of 0.02, less than 1 % of the widest" in caplog.text
