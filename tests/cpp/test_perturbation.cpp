// Tests of the perturbed ("true") arms (perturbation.hpp), the continuum arm's
// length_scale and phi_offset (models/continuum.hpp) they use, and the robot spec kind
// "perturbed" (robot_spec.hpp) that names them in experiment rows.

#include <gtest/gtest.h>

#include "test_helpers.hpp"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "marl_ik/models/continuum.hpp"
#include "marl_ik/models/function.hpp"
#include "marl_ik/perturbation.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/robot_spec.hpp"

namespace {

using marl_ik::ContinuumActuation;
using marl_ik::ContinuumParams;
using marl_ik::Robot;
using marl_ik::RobotArgs;
using marl_ik::testing::contains;
using marl_ik::testing::error_message;
using marl_ik::testing::random_pose;

std::vector<Robot> nominal_arms() {
  return {Robot::baxter_left_arm(), Robot::planar(6, 1.0), Robot::continuum(ContinuumParams::stiff_flop()),
          Robot::continuum(ContinuumParams::bend_40mm(3))};
}

/// Mean tip displacement [m] of `arm` from `nominal` over 50 random poses.
double mean_displacement(const Robot& nominal, const Robot& arm) {
  std::mt19937_64 rng(5);
  double sum = 0.0;
  for (int i = 0; i < 50; ++i) {
    const Eigen::VectorXd q = random_pose(nominal, rng);
    sum += (arm.fk(q) - nominal.fk(q)).norm();
  }
  return sum / 50.0;
}

// --- perturbed_robot ------------------------------------------------------------------------

TEST(PerturbedRobot, KeepsNamesLimitsRestLocksAndDims) {
  for (const Robot& nominal : nominal_arms()) {
    const Robot arm = marl_ik::perturbed_robot(nominal, 0.1, 4);
    EXPECT_EQ(arm.joint_names(), nominal.joint_names());
    EXPECT_EQ(arm.lower(), nominal.lower());
    EXPECT_EQ(arm.upper(), nominal.upper());
    EXPECT_EQ(arm.rest(), nominal.rest());
    EXPECT_EQ(arm.locked(), nominal.locked());
    EXPECT_EQ(arm.dims(), nominal.dims());
    EXPECT_EQ(arm.model().kind(), nominal.model().kind());
    EXPECT_EQ(arm.name(), nominal.name() + "-perturbed");
    EXPECT_NE(arm.fingerprint(), nominal.fingerprint());
    EXPECT_FALSE(arm.reach_estimated());  // a proven bound, as the nominal's
  }
}

TEST(PerturbedRobot, ZeroErrorKeepsTheForwardKinematics) {
  for (const Robot& nominal : nominal_arms()) {
    const Robot arm = marl_ik::perturbed_robot(nominal, 0.0, 9);
    std::mt19937_64 rng(1);
    for (int i = 0; i < 50; ++i) {
      const Eigen::VectorXd q = random_pose(nominal, rng);
      EXPECT_NEAR((arm.fk(q) - nominal.fk(q)).norm(), 0.0, 1e-15) << nominal.name();
    }
    EXPECT_NEAR(arm.reach(), nominal.reach(), 1e-15);
  }
}

TEST(PerturbedRobot, KeepsTheToolAxisAndAtZeroErrorTheTipFrame) {
  for (const Robot& nominal : nominal_arms()) {
    const Robot tilted = nominal.with_tool_axis(Eigen::Vector3d(0, 0.6, 0.8));
    EXPECT_EQ(marl_ik::perturbed_robot(tilted, 0.1, 4).tool_axis(), tilted.tool_axis()) << nominal.name();
    const Robot arm = marl_ik::perturbed_robot(nominal, 0.0, 9);
    EXPECT_TRUE(arm.has_orientation());
    std::mt19937_64 rng(2);
    for (int i = 0; i < 20; ++i) {
      const Eigen::VectorXd q = random_pose(nominal, rng);
      EXPECT_LT((arm.fk_pose(q) - nominal.fk_pose(q)).cwiseAbs().maxCoeff(), 1e-15) << nominal.name();
    }
  }
}

TEST(PerturbedRobot, SameSeedSameArmAnotherSeedAnotherArm) {
  for (const Robot& nominal : nominal_arms()) {
    const Robot a = marl_ik::perturbed_robot(nominal, 0.05, 3);
    EXPECT_EQ(marl_ik::perturbed_robot(nominal, 0.05, 3).fingerprint(), a.fingerprint());
    EXPECT_NE(marl_ik::perturbed_robot(nominal, 0.05, 4).fingerprint(), a.fingerprint());
    EXPECT_NE(marl_ik::perturbed_robot(nominal, 0.06, 3).fingerprint(), a.fingerprint());
  }
}

TEST(PerturbedRobot, TheTipErrorGrowsInProportionToTheRelativeError) {
  // The same seed draws the same errors at every e: the tip moves about e times as far.
  for (const Robot& nominal : nominal_arms()) {
    const double d1 = mean_displacement(nominal, marl_ik::perturbed_robot(nominal, 0.001, 2));
    const double d2 = mean_displacement(nominal, marl_ik::perturbed_robot(nominal, 0.002, 2));
    EXPECT_GT(d1, 0.0) << nominal.name();
    // Measured |d2 / d1 - 2|: 7.6e-4 (Baxter), 2.7e-4 (planar), 4.4e-4 (STIFF-FLOP), 3.8e-5 (3 x 40 mm).
    EXPECT_NEAR(d2 / d1, 2.0, 1e-3) << nominal.name();
  }
}

TEST(PerturbedRobot, OnePercentMovesTheBaxterTipByEightMillimetres) {
  // Measured: a mean of 7.7911 mm over the 50 poses (test_perturbation
  // --gtest_filter='PerturbedRobot.OnePercent*' --gtest_output=json:/dev/stdout records it),
  // far beyond the 1 mm a precise solve asks for.
  const Robot baxter = Robot::baxter_left_arm();
  const double d = mean_displacement(baxter, marl_ik::perturbed_robot(baxter, 0.01, 0));
  RecordProperty("mean_displacement_mm", std::to_string(1000.0 * d));
  EXPECT_NEAR(d, 7.7911e-3, 1e-7);
}

TEST(PerturbedRobot, APlanarArmStaysPlanar) {
  const Robot planar = Robot::planar(6, 1.0);
  const Robot arm = marl_ik::perturbed_robot(planar, 0.2, 1);
  std::mt19937_64 rng(2);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(arm.fk(random_pose(arm, rng)).z(), 0.0);
}

TEST(PerturbedRobot, ContinuumErrorsAreScalesOffsetsAndTheTendonRadius) {
  const double e = 0.1;
  const Robot arm = marl_ik::perturbed_robot(Robot::continuum(ContinuumParams::stiff_flop()), e, 6);
  const ContinuumParams* p = marl_ik::continuum_params(arm);
  ASSERT_NE(p, nullptr);
  ASSERT_EQ(p->length_scale.size(), 3u);
  ASSERT_EQ(p->phi_offset.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(p->length_scale[i] - 1.0), e);
    EXPECT_NE(p->length_scale[i], 1.0);
    EXPECT_LE(std::abs(p->phi_offset[i]), e);
    EXPECT_NE(p->phi_offset[i], 0.0);
  }
  EXPECT_LE(std::abs(p->tendon_radius / 0.01 - 1.0), e);
  EXPECT_NE(p->tendon_radius, 0.01);
  EXPECT_EQ(p->lengths, ContinuumParams::stiff_flop().lengths);  // the actuators' rest lengths are the nominal's
}

TEST(PerturbedRobot, RebuildsFromItsState) {
  for (const Robot& nominal : nominal_arms()) {
    const Robot arm = marl_ik::perturbed_robot(nominal, 0.07, 8);
    const Robot again = marl_ik::robot_from_state(marl_ik::robot_state(arm));
    EXPECT_EQ(again.fingerprint(), arm.fingerprint()) << nominal.name();
    const Eigen::VectorXd q =
        Eigen::VectorXd::Constant(arm.n_joints(), 0.3).cwiseMin(arm.upper()).cwiseMax(arm.lower());
    EXPECT_EQ(again.fk(q), arm.fk(q));
  }
}

TEST(PerturbedRobot, AMalformedStateIsRefused) {
  marl_ik::RobotState state = marl_ik::robot_state(marl_ik::perturbed_robot(Robot::baxter_left_arm(), 0.1, 1));
  state.content = "perturbed x 1\n" + state.content.substr(state.content.find('\n') + 1);
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { marl_ik::robot_from_state(state); }),
                       "robot state: malformed perturbed content"));
  state = marl_ik::robot_state(marl_ik::perturbed_robot(Robot::continuum(ContinuumParams::bend_40mm(2)), 0.1, 1));
  state.content = state.content.substr(0, state.content.rfind(' '));  // phi_offset cut short
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { marl_ik::robot_from_state(state); }),
                       "robot state: malformed continuum content"));
}

TEST(PerturbedRobot, RefusesABadErrorOrAFunctionModel) {
  const Robot baxter = Robot::baxter_left_arm();
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { marl_ik::perturbed_robot(baxter, -0.1, 0); }),
                       "perturbation must be in [0, 0.5] (a relative error), got -0.1"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { marl_ik::perturbed_robot(baxter, 0.6, 0); }),
                       "perturbation must be in [0, 0.5]"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { marl_ik::perturbed_robot(baxter, NAN, 0); }),
                       "perturbation must be finite"));
  marl_ik::ArmDescription desc;
  desc.joint_names = {"a"};
  desc.lower = Eigen::VectorXd::Constant(1, -1.0);
  desc.upper = Eigen::VectorXd::Constant(1, 1.0);
  desc.origin = Eigen::Vector3d::Zero();
  desc.reach = 1.0;
  desc.name = "f";
  const auto fk = [](const Eigen::VectorXd& q) { return Eigen::Vector3d(q[0], 0, 0).eval(); };
  const Robot f = Robot::from_model(std::make_shared<marl_ik::FunctionModel>(1, fk), desc);
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { marl_ik::perturbed_robot(f, 0.1, 0); }),
                       "robot 'f' has a 'function' model: perturbed_robot perturbs KDL chains"));
}

// --- the continuum arm's length_scale and phi_offset -------------------------------------------

TEST(ContinuumErrors, EmptyScalesAndOffsetsAreBitIdenticalToOnesAndZeros) {
  for (ContinuumParams p : {ContinuumParams::stiff_flop(), ContinuumParams::bend_40mm(3)}) {
    const Robot plain = Robot::continuum(p);
    p.length_scale.assign(3, 1.0);
    p.phi_offset.assign(3, 0.0);
    const Robot explicit_ = Robot::continuum(p);
    std::mt19937_64 rng(4);
    for (int i = 0; i < 50; ++i) {
      const Eigen::VectorXd q = random_pose(plain, rng);
      EXPECT_EQ(explicit_.fk(q), plain.fk(q));
    }
    EXPECT_EQ(explicit_.reach(), plain.reach());
  }
}

TEST(ContinuumErrors, APhiOffsetTurnsTheBendingPlane) {
  ContinuumParams p = ContinuumParams::bend_40mm(1);
  const Robot plain = Robot::continuum(p);
  p.phi_offset = {0.3};
  const Robot turned = Robot::continuum(p);
  const Eigen::Vector2d q(0.8, -0.5);
  EXPECT_NEAR((turned.fk(q) - plain.fk(Eigen::Vector2d(0.8, -0.2))).norm(), 0.0, 1e-15);
}

TEST(ContinuumErrors, ALengthScaleScalesASectionAboutItsBase) {
  for (ContinuumParams p : {ContinuumParams::bend_40mm(1), ContinuumParams::stiff_flop()}) {
    p.sections = 1;
    const Robot plain = Robot::continuum(p);
    p.length_scale = {1.07};
    const Robot longer = Robot::continuum(p);
    std::mt19937_64 rng(8);
    for (int i = 0; i < 20; ++i) {
      const Eigen::VectorXd q = random_pose(plain, rng);
      EXPECT_NEAR((longer.fk(q) - 1.07 * plain.fk(q)).norm(), 0.0, 1e-15);
    }
    EXPECT_NEAR(longer.reach(), 1.07 * plain.reach(), 1e-15);  // the proven bound scales with it
  }
}

TEST(ContinuumErrors, ValidateNamesTheField) {
  const auto msg = [](auto change) {
    ContinuumParams p = ContinuumParams::stiff_flop();
    change(p);
    return error_message<std::invalid_argument>([&] { p.validate(); });
  };
  EXPECT_TRUE(contains(msg([](ContinuumParams& p) { p.length_scale = {1.0, 1.0}; }),
                       "length_scale must have size 3, got 2"));
  EXPECT_TRUE(contains(msg([](ContinuumParams& p) { p.length_scale = {1.0, 0.0, 1.0}; }),
                       "length_scale[1] must be finite and > 0, got 0"));
  EXPECT_TRUE(contains(msg([](ContinuumParams& p) { p.phi_offset = {0.0}; }), "phi_offset must have size 3, got 1"));
  EXPECT_TRUE(contains(msg([](ContinuumParams& p) { p.phi_offset = {0.0, 0.0, INFINITY}; }),
                       "phi_offset[2] must be finite"));
}

// --- the robot spec kind "perturbed" ----------------------------------------------------------------

marl_ik::RobotSpec parse(const std::string& text) {
  RobotArgs args;
  args.robot = text;
  return marl_ik::parse_robot_spec(args);
}

TEST(PerturbedSpec, ParsesAndBuildsThePerturbedRobot) {
  const marl_ik::RobotSpec spec = parse("perturbed:0.05:3:baxter");
  EXPECT_EQ(spec.kind, "perturbed");
  EXPECT_EQ(spec.to_json(),
            R"({"kind":"perturbed","nominal":{"kind":"baxter_left_arm"},"perturbation":0.05,"seed":3})");
  EXPECT_EQ(spec.build().fingerprint(), marl_ik::perturbed_robot(Robot::baxter_left_arm(), 0.05, 3).fingerprint());
  const marl_ik::RobotSpec again = marl_ik::robot_spec_from_json(spec.to_json());
  EXPECT_EQ(again, spec);
  const marl_ik::RobotSpec continuum = parse("perturbed:0.1:0:continuum:stiff_flop");
  EXPECT_EQ(continuum.to_json(),
            R"({"kind":"perturbed","nominal":{"kind":"continuum","preset":"stiff_flop"},"perturbation":0.1,"seed":0})");
  EXPECT_EQ(continuum.build().fingerprint(),
            marl_ik::perturbed_robot(Robot::continuum(ContinuumParams::stiff_flop()), 0.1, 0).fingerprint());
}

TEST(PerturbedSpec, TheNominalTakesTheOtherFlagsAndTheLocksStayOutside) {
  RobotArgs args;
  args.robot = "perturbed:0.02:1:planar";
  args.n_joints = 4;
  args.locked = {"joint2"};
  const marl_ik::RobotSpec spec = marl_ik::parse_robot_spec(args);
  EXPECT_EQ(spec.to_json(), R"({"kind":"perturbed","nominal":{"kind":"planar","n_joints":4,"length":1.0},)"
                            R"("perturbation":0.02,"seed":1,"locked":["joint2"]})");
  const Robot arm = spec.build();
  EXPECT_EQ(arm.n_joints(), 4);
  EXPECT_TRUE(arm.locked()[1]);
}

TEST(PerturbedSpec, ErrorsNameTheFieldOrTheSyntax) {
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { parse("perturbed:0.05:baxter"); }),
                       "a perturbed arm is perturbed:E:SEED:ROBOT (e.g. perturbed:0.05:0:baxter)"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { parse("perturbed:x:0:baxter"); }),
                       "robot 'perturbed:x:0:baxter': E must be a finite number, got 'x'"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { parse("perturbed:0.1:1.5:baxter"); }),
                       "SEED must be an integer, got '1.5'"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { parse("perturbed:0.1:0:nothing"); }),
                       "robot must be"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { parse("perturbed:0.9:0:baxter").build(); }),
                       "perturbation must be in [0, 0.5]"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { parse("perturbed:0.1:-1:baxter").build(); }),
                       "a perturbed arm's seed must be >= 0, got -1"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] {
                         marl_ik::robot_spec_from_json(R"({"kind":"perturbed","perturbation":0.1,"seed":0})");
                       }),
                       "kind 'perturbed' needs \"nominal\""));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] {
                         marl_ik::robot_spec_from_json(R"({"kind":"perturbed","nominal":{"kind":"baxter_left_arm",)"
                                                       R"("x":1},"perturbation":0.1,"seed":0})");
                       }),
                       "robot spec: \"nominal\": kind 'baxter_left_arm' has no field 'x'"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] {
                         marl_ik::robot_spec_from_json(
                             R"({"kind":"perturbed","nominal":"baxter","perturbation":0.1,"seed":0})");
                       }),
                       "robot spec: \"nominal\" must be a JSON object, got a string"));
}

}  // namespace
