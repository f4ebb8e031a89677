// Tests of marl_ik::SolverConfig: the paper presets and one test per
// validate() rule, each checking that the message names the field.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "marl_ik/config.hpp"
#include "marl_ik/models/continuum.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/solver.hpp"
#include "test_helpers.hpp"

namespace {

using marl_ik::OffsetMode;
using marl_ik::RangeMode;
using marl_ik::SolveMode;
using marl_ik::SolverConfig;
using marl_ik::TraceMode;
using marl_ik::testing::contains;
using marl_ik::testing::error_message;

/// Applies `change` to the planar preset and returns validate()'s message ("" if it passed).
std::string validation_error(const std::function<void(SolverConfig&)>& change) {
  SolverConfig c = SolverConfig::paper_planar();
  change(c);
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

/// The change is rejected with a message that names `field`.
::testing::AssertionResult rejected_naming(const std::string& field,
                                           const std::function<void(SolverConfig&)>& change) {
  const std::string msg = validation_error(change);
  if (msg.empty()) return ::testing::AssertionFailure() << "validate() accepted the change to " << field;
  if (msg.find(field) == std::string::npos) {
    return ::testing::AssertionFailure() << "\"" << msg << "\" does not name \"" << field << "\"";
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult accepted(const std::function<void(SolverConfig&)>& change) {
  const std::string msg = validation_error(change);
  if (msg.empty()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "validate() rejected it: " << msg;
}

const double kNan = std::nan("");

// --- presets --------------------------------------------------------------------------

TEST(SolverConfig, PresetsAreValid) {
  EXPECT_NO_THROW(SolverConfig::paper_planar().validate());
  EXPECT_NO_THROW(SolverConfig::paper_baxter().validate());
  EXPECT_NO_THROW(SolverConfig().validate());
}

TEST(SolverConfig, PlanarPresetIsTableOne) {
  const SolverConfig c = SolverConfig::paper_planar();
  EXPECT_EQ(c.tilings, 4);
  EXPECT_EQ(c.tiles, (std::array<int, 3>{40, 24, 1}));
  EXPECT_EQ(c.ranges, RangeMode::Given);
  EXPECT_DOUBLE_EQ(c.alpha, 0.16);
  EXPECT_DOUBLE_EQ(c.epsilon, 0.1);
  EXPECT_DOUBLE_EQ(c.lambda, 0.9);
  EXPECT_DOUBLE_EQ(c.target_radius, 0.008);
  EXPECT_EQ(c.actions.size(), 7u);
  EXPECT_TRUE(c.reward_guided);
}

TEST(SolverConfig, BaxterPresetIsTableThree) {
  const SolverConfig c = SolverConfig::paper_baxter();
  EXPECT_EQ(c.tiles, (std::array<int, 3>{30, 6, 20}));
  EXPECT_EQ(c.ranges, RangeMode::Estimate);
  EXPECT_EQ(c.actions.size(), 9u);
  EXPECT_DOUBLE_EQ(c.actions.front(), -0.175);
  EXPECT_DOUBLE_EQ(c.actions.back(), 0.175);
}

TEST(SolverConfig, EnumsHaveNames) {
  EXPECT_EQ(marl_ik::to_string(TraceMode::Accumulating), "accumulating");
  EXPECT_EQ(marl_ik::to_string(TraceMode::Replacing), "replacing");
  EXPECT_EQ(marl_ik::to_string(OffsetMode::Uniform), "uniform");
  EXPECT_EQ(marl_ik::to_string(OffsetMode::Asymmetric), "asymmetric");
  EXPECT_EQ(marl_ik::to_string(RangeMode::Given), "given");
  EXPECT_EQ(marl_ik::to_string(RangeMode::Estimate), "estimate");
  EXPECT_EQ(marl_ik::to_string(SolveMode::Paper), "paper");
  EXPECT_EQ(marl_ik::to_string(SolveMode::Precise), "precise");
  EXPECT_EQ(marl_ik::to_string(SolveMode::Auto), "auto");
  EXPECT_EQ(marl_ik::parse_solve_mode("precise"), SolveMode::Precise);
}

TEST(SolverConfig, ModeIsAutoInEveryPreset) {
  EXPECT_EQ(SolverConfig{}.mode, SolveMode::Auto);
  EXPECT_EQ(SolverConfig::paper_planar().mode, SolveMode::Auto);
  EXPECT_EQ(SolverConfig::paper_baxter().mode, SolveMode::Auto);
  using marl_ik::Robot;
  for (const Robot& robot : {Robot::planar(6, 1.0), Robot::planar(3, 2.0), Robot::baxter_left_arm(),
                             Robot::continuum(marl_ik::ContinuumParams::preset("3x40"))}) {
    EXPECT_EQ(SolverConfig::for_robot(robot).mode, SolveMode::Auto) << robot.name();
  }
}

// --- tile coding ---------------------------------------------------------------------

TEST(SolverConfig, TilingsMustBeAtLeastOne) {
  EXPECT_TRUE(rejected_naming("tilings", [](SolverConfig& c) { c.tilings = 0; }));
  EXPECT_TRUE(rejected_naming("tilings", [](SolverConfig& c) { c.tilings = -3; }));
  EXPECT_TRUE(accepted([](SolverConfig& c) { c.tilings = 1; }));
}

TEST(SolverConfig, TilesMustBeAtLeastOne) {
  EXPECT_TRUE(rejected_naming("tiles[0]", [](SolverConfig& c) { c.tiles[0] = 0; }));
  EXPECT_TRUE(rejected_naming("tiles[1]", [](SolverConfig& c) { c.tiles[1] = 0; }));
  EXPECT_TRUE(rejected_naming("tiles[2]", [](SolverConfig& c) { c.tiles[2] = -1; }));
  EXPECT_TRUE(accepted([](SolverConfig& c) { c.tiles = {1, 1, 1}; }));
}

TEST(SolverConfig, GivenRangesMustBeOrdered) {
  EXPECT_TRUE(rejected_naming("r_min", [](SolverConfig& c) { c.r_min = -0.1; }));
  EXPECT_TRUE(rejected_naming("r_max", [](SolverConfig& c) { c.r_max = c.r_min; }));
  EXPECT_TRUE(rejected_naming("r_max", [](SolverConfig& c) { c.r_max = kNan; }));
  EXPECT_TRUE(rejected_naming("theta_min", [](SolverConfig& c) { c.theta_min = -0.1; }));
  EXPECT_TRUE(rejected_naming("theta_max", [](SolverConfig& c) { c.theta_max = 4.0; }));
  EXPECT_TRUE(rejected_naming("theta_max", [](SolverConfig& c) { c.theta_max = c.theta_min; }));
}

TEST(SolverConfig, EstimatedRangesIgnoreTheOrderOfGivenBounds) {
  EXPECT_TRUE(accepted([](SolverConfig& c) {
    c.ranges = RangeMode::Estimate;
    c.r_min = 2.0;
    c.r_max = 1.0;
  }));
  // A field's own rule holds whatever the mode.
  EXPECT_TRUE(rejected_naming("r_max", [](SolverConfig& c) {
    c.ranges = RangeMode::Estimate;
    c.r_max = -1.0;
  }));
}

// --- learning -----------------------------------------------------------------------

TEST(SolverConfig, AlphaMustBeInHalfOpenUnitInterval) {
  EXPECT_TRUE(rejected_naming("alpha", [](SolverConfig& c) { c.alpha = 0.0; }));
  EXPECT_TRUE(rejected_naming("alpha", [](SolverConfig& c) { c.alpha = -0.1; }));
  EXPECT_TRUE(rejected_naming("alpha", [](SolverConfig& c) { c.alpha = 1.01; }));
  EXPECT_TRUE(rejected_naming("alpha", [](SolverConfig& c) { c.alpha = kNan; }));
  EXPECT_TRUE(accepted([](SolverConfig& c) { c.alpha = 1.0; }));
  EXPECT_TRUE(accepted([](SolverConfig& c) { c.alpha = 1e-6; }));
}

TEST(SolverConfig, EpsilonMustBeInUnitInterval) {
  EXPECT_TRUE(rejected_naming("epsilon", [](SolverConfig& c) { c.epsilon = -0.01; }));
  EXPECT_TRUE(rejected_naming("epsilon", [](SolverConfig& c) { c.epsilon = 1.01; }));
  EXPECT_TRUE(rejected_naming("epsilon", [](SolverConfig& c) { c.epsilon = kNan; }));
  EXPECT_TRUE(accepted([](SolverConfig& c) { c.epsilon = 0.0; }));
  EXPECT_TRUE(accepted([](SolverConfig& c) { c.epsilon = 1.0; }));
}

TEST(SolverConfig, LambdaMustBeInUnitInterval) {
  EXPECT_TRUE(rejected_naming("lambda", [](SolverConfig& c) { c.lambda = -0.01; }));
  EXPECT_TRUE(rejected_naming("lambda", [](SolverConfig& c) { c.lambda = 1.01; }));
  EXPECT_TRUE(rejected_naming("lambda", [](SolverConfig& c) { c.lambda = kNan; }));
  EXPECT_TRUE(accepted([](SolverConfig& c) { c.lambda = 0.0; }));
  EXPECT_TRUE(accepted([](SolverConfig& c) { c.lambda = 1.0; }));
}

TEST(SolverConfig, GammaMustBeInUnitInterval) {
  EXPECT_TRUE(rejected_naming("gamma", [](SolverConfig& c) { c.gamma = -0.01; }));
  EXPECT_TRUE(rejected_naming("gamma", [](SolverConfig& c) { c.gamma = 1.01; }));
  EXPECT_TRUE(rejected_naming("gamma", [](SolverConfig& c) { c.gamma = INFINITY; }));
  EXPECT_TRUE(accepted([](SolverConfig& c) { c.gamma = 0.0; }));
  EXPECT_TRUE(accepted([](SolverConfig& c) { c.gamma = 1.0; }));
}

TEST(SolverConfig, TraceCutoffMustBeInHalfOpenUnitInterval) {
  EXPECT_TRUE(rejected_naming("trace_cutoff", [](SolverConfig& c) { c.trace_cutoff = 0.0; }));
  EXPECT_TRUE(rejected_naming("trace_cutoff", [](SolverConfig& c) { c.trace_cutoff = 1.5; }));
}

// --- actions --------------------------------------------------------------------------

TEST(SolverConfig, ActionsMustNotBeEmpty) {
  EXPECT_TRUE(rejected_naming("actions", [](SolverConfig& c) { c.actions.clear(); }));
  EXPECT_TRUE(accepted([](SolverConfig& c) { c.actions = {0.01}; }));
}

TEST(SolverConfig, ActionsMustNotRepeat) {
  const std::string msg = validation_error([](SolverConfig& c) { c.actions = {0.1, -0.1, 0.1}; });
  EXPECT_NE(msg.find("actions[2]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("actions[0]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("duplicate"), std::string::npos) << msg;
}

TEST(SolverConfig, ActionsMustBeFinite) {
  EXPECT_TRUE(rejected_naming("actions[1]", [](SolverConfig& c) { c.actions = {0.1, kNan, 0.2}; }));
  EXPECT_TRUE(rejected_naming("actions[0]", [](SolverConfig& c) { c.actions = {-INFINITY}; }));
}

// --- budget ---------------------------------------------------------------------------

TEST(SolverConfig, EpisodesMustBeAtLeastOne) {
  EXPECT_TRUE(rejected_naming("episodes", [](SolverConfig& c) { c.episodes = 0; }));
  EXPECT_TRUE(accepted([](SolverConfig& c) { c.episodes = 1; }));
}

TEST(SolverConfig, StepsMustBeAtLeastOne) {
  EXPECT_TRUE(rejected_naming("steps", [](SolverConfig& c) { c.steps = 0; }));
  EXPECT_TRUE(accepted([](SolverConfig& c) { c.steps = 1; }));
}

TEST(SolverConfig, GreedyAfterMustBeAtLeastOne) {
  EXPECT_TRUE(rejected_naming("greedy_after", [](SolverConfig& c) { c.greedy_after = 0; }));
}

// --- reward and safety -----------------------------------------------------------------

TEST(SolverConfig, TargetRadiusMustBePositive) {
  EXPECT_TRUE(rejected_naming("target_radius", [](SolverConfig& c) { c.target_radius = 0.0; }));
  EXPECT_TRUE(rejected_naming("target_radius", [](SolverConfig& c) { c.target_radius = -0.01; }));
  EXPECT_TRUE(rejected_naming("target_radius", [](SolverConfig& c) { c.target_radius = kNan; }));
  EXPECT_TRUE(accepted([](SolverConfig& c) { c.target_radius = 1e-4; }));
}

TEST(SolverConfig, RewardQuantumMustBePositive) {
  EXPECT_TRUE(rejected_naming("reward_quantum", [](SolverConfig& c) { c.reward_quantum = 0.0; }));
  EXPECT_TRUE(rejected_naming("reward_quantum", [](SolverConfig& c) { c.reward_quantum = kNan; }));
}

TEST(SolverConfig, DivergenceLimitMustBePositive) {
  EXPECT_TRUE(rejected_naming("divergence_limit", [](SolverConfig& c) { c.divergence_limit = 0.0; }));
  EXPECT_TRUE(rejected_naming("divergence_limit", [](SolverConfig& c) { c.divergence_limit = INFINITY; }));
}

// --- the solver validates too --------------------------------------------------------------

TEST(SolverConfig, SolverConstructorValidatesConfig) {
  SolverConfig c = SolverConfig::paper_planar();
  c.lambda = 2.0;
  try {
    const marl_ik::Solver solver(marl_ik::Robot::planar(), c);
    FAIL() << "the solver accepted lambda = 2";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lambda"), std::string::npos) << e.what();
  }
}

}  // namespace

// --- the field table ------------------------------------------------------------------

TEST(SolverConfigFields, EveryFieldIsDeclaredOnceInOrder) {
  const std::vector<std::string> names = marl_ik::config_field_names();
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(names.front(), "tilings");
  for (std::size_t i = 0; i < names.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) EXPECT_NE(names[i], names[j]);
  }
}

TEST(SolverConfigFields, SetFromTextParsesEveryType) {
  SolverConfig c;
  marl_ik::set_config_field(c, "tilings", "8");
  marl_ik::set_config_field(c, "tiles", "[8, 6, 2]");
  marl_ik::set_config_field(c, "alpha", "0.05");
  marl_ik::set_config_field(c, "lambda", "0.5");
  marl_ik::set_config_field(c, "reward_guided", "false");
  marl_ik::set_config_field(c, "trace_mode", "accumulating");
  marl_ik::set_config_field(c, "actions", "-0.1,0,0.1");
  EXPECT_EQ(c.tilings, 8);
  EXPECT_EQ(c.tiles, (std::array<int, 3>{8, 6, 2}));
  EXPECT_EQ(c.alpha, 0.05);
  EXPECT_EQ(c.lambda, 0.5);
  EXPECT_FALSE(c.reward_guided);
  EXPECT_EQ(c.trace_mode, marl_ik::TraceMode::Accumulating);
  EXPECT_EQ(c.actions, (std::vector<double>{-0.1, 0.0, 0.1}));
  marl_ik::set_config_field(c, "mode", "precise");
  EXPECT_EQ(c.mode, SolveMode::Precise);
  marl_ik::set_config_field(c, "mode", "\"paper\"");
  EXPECT_EQ(c.mode, SolveMode::Paper);
}

TEST(SolverConfigFields, SetFromTextNamesTheFieldAndTheText) {
  SolverConfig c;
  const auto message = [&](const std::string& name, const std::string& text) {
    return error_message<std::invalid_argument>([&] { marl_ik::set_config_field(c, name, text); });
  };
  EXPECT_EQ(message("tilings", "1.5"), "tilings must be an integer, got '1.5'");
  EXPECT_EQ(message("alpha", "fast"), "alpha must be a number, got 'fast'");
  EXPECT_EQ(message("alpha", "2"), "alpha must be in (0, 1], got 2");
  EXPECT_EQ(message("trace_mode", "replace"),
            "trace_mode must be one of 'accumulating', 'replacing', got 'replace'");
  EXPECT_EQ(message("mode", "staged"), "mode must be one of 'paper', 'precise', 'auto', got 'staged'");
  EXPECT_TRUE(contains(message("bogus", "1"), "SolverConfig has no field 'bogus'; fields: tilings, tiles"));
  EXPECT_EQ(c.tilings, SolverConfig{}.tilings);  // a failed set keeps the old value
}

TEST(SolverConfigFields, RulesBetweenFieldsDoNotDependOnTheOrderOfAssignments) {
  SolverConfig c;  // r_min 0, r_max 1
  marl_ik::set_config_field(c, "r_min", "1.5");
  marl_ik::set_config_field(c, "r_max", "2");
  EXPECT_NO_THROW(c.validate());
  SolverConfig d;
  marl_ik::set_config_field(d, "r_max", "2");
  marl_ik::set_config_field(d, "r_min", "1.5");
  EXPECT_EQ(marl_ik::to_json(c), marl_ik::to_json(d));
}

TEST(SolverConfigFields, ToJsonHoldsEveryField) {
  const std::string json = marl_ik::to_json(SolverConfig::paper_baxter());
  for (const std::string& name : marl_ik::config_field_names()) {
    EXPECT_TRUE(contains(json, "\"" + name + "\":")) << name;
  }
  EXPECT_TRUE(contains(json, "\"tiles\":[30,6,20]"));
  EXPECT_TRUE(contains(json, "\"offsets\":\"asymmetric\""));
  EXPECT_TRUE(contains(json, "\"mode\":\"auto\""));
}

TEST(SolverConfigFields, ForRobotGivesThePaperPresetsForThePapersArms) {
  EXPECT_EQ(marl_ik::to_json(SolverConfig::for_robot(marl_ik::Robot::planar(6, 1.0))),
            marl_ik::to_json(SolverConfig::paper_planar()));
  EXPECT_EQ(marl_ik::to_json(SolverConfig::for_robot(marl_ik::Robot::baxter_left_arm())),
            marl_ik::to_json(SolverConfig::paper_baxter()));
  EXPECT_DOUBLE_EQ(SolverConfig::for_robot(marl_ik::Robot::planar(6, 2.0)).r_max, 2.0);
}
