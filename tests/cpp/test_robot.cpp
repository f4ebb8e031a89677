// Tests of marl_ik::Robot: the shipped Baxter model against reference FK
// numbers, the planar arm, URDF loading and every validation message.

#include <gtest/gtest.h>

#include "test_helpers.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "marl_ik/robot.hpp"

namespace {

using marl_ik::Robot;

const std::string kDataDir = MARL_IK_TEST_DATA_DIR;
const std::string kSharedDir = MARL_IK_SHARED_DIR;
constexpr double kFkTolerance = 1e-6;  // [m] per coordinate, the reference file's precision

// --- helpers ---------------------------------------------------------------

using marl_ik::testing::contains;
using marl_ik::testing::error_message;

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

/// The numbers of every array `"key": [a, b, ...]` in `text`, in file order.
std::vector<std::vector<double>> arrays_named(const std::string& text, const std::string& key) {
  const std::regex pattern("\"" + key + "\"\\s*:\\s*\\[([^\\]]*)\\]");
  std::vector<std::vector<double>> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), pattern); it != std::sregex_iterator();
       ++it) {
    std::vector<double> numbers;
    std::stringstream items((*it)[1].str());
    std::string item;
    while (std::getline(items, item, ',')) numbers.push_back(std::stod(item));
    out.push_back(numbers);
  }
  return out;
}

Eigen::VectorXd to_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

/// One case of tests/data/baxter_fk_reference.json.
struct FkCase {
  Eigen::VectorXd q;           // [rad], size 7
  Eigen::Vector3d tip;         // left_gripper [m]
  Eigen::Vector3d tip_wrist;   // left_wrist [m]
};

/// The reference file holds "q", "tip" and "tip_left_wrist" once per case.
std::vector<FkCase> load_fk_cases() {
  const std::string text = read_text(kDataDir + "/baxter_fk_reference.json");
  const auto qs = arrays_named(text, "q");
  const auto tips = arrays_named(text, "tip");
  const auto wrists = arrays_named(text, "tip_left_wrist");
  std::vector<FkCase> cases;
  if (qs.size() != tips.size() || qs.size() != wrists.size()) return cases;
  for (std::size_t i = 0; i < qs.size(); ++i) {
    if (qs[i].size() != 7 || tips[i].size() != 3 || wrists[i].size() != 3) return {};
    cases.push_back({to_vector(qs[i]), to_vector(tips[i]), to_vector(wrists[i])});
  }
  return cases;
}

void expect_near(const Eigen::Vector3d& actual, const Eigen::Vector3d& expected, double tol,
                 const std::string& what) {
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(actual[c], expected[c], tol) << what << ", coordinate " << c;
  }
}

/// A seeded random joint vector inside the robot's limits.
Eigen::VectorXd random_q(const Robot& robot, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd q(robot.n_joints());
  for (int i = 0; i < robot.n_joints(); ++i) {
    q[i] = robot.lower()[i] + u(rng) * (robot.upper()[i] - robot.lower()[i]);
  }
  return q;
}

/// Writes `text` to a fresh file in gtest's temp dir and returns its path.
std::string write_temp_file(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "marl_ik_" + name;
  std::ofstream(path) << text;
  return path;
}

/// base --(continuous "spin", z axis, at z = 0.1)--> l1 --(prismatic "slide", x axis, 0..0.5)--> tip
/// (tests/data/spin_slide.urdf, shared with the Python tests)
const std::string kSpinSlideUrdf = read_text(kDataDir + "/spin_slide.urdf");

// --- Baxter --------------------------------------------------------------------

TEST(Robot, ReferenceFileHoldsEightCases) {
  EXPECT_EQ(load_fk_cases().size(), 8u);
}

TEST(Robot, BaxterFkMatchesReferenceAtGripper) {
  const Robot baxter = Robot::baxter_left_arm();
  const auto cases = load_fk_cases();
  ASSERT_FALSE(cases.empty());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    expect_near(baxter.fk(cases[i].q), cases[i].tip, kFkTolerance, "case " + std::to_string(i));
  }
}

TEST(Robot, BaxterFkMatchesReferenceAtWrist) {
  const Robot wrist = Robot::from_urdf_string(Robot::baxter_left_arm_urdf(), "base", "left_wrist");
  ASSERT_EQ(wrist.n_joints(), 7);
  const auto cases = load_fk_cases();
  ASSERT_FALSE(cases.empty());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    expect_near(wrist.fk(cases[i].q), cases[i].tip_wrist, kFkTolerance, "case " + std::to_string(i));
  }
}

TEST(Robot, BaxterHasSevenNamedJointsWithReferenceLimits) {
  const Robot baxter = Robot::baxter_left_arm();
  const std::vector<std::string> names = {"left_s0", "left_s1", "left_e0", "left_e1",
                                          "left_w0", "left_w1", "left_w2"};
  ASSERT_EQ(baxter.n_joints(), 7);
  EXPECT_EQ(baxter.joint_names(), names);
  const std::string text = read_text(kDataDir + "/baxter_fk_reference.json");
  for (int i = 0; i < 7; ++i) {
    const auto limits = arrays_named(text, names[i]);
    ASSERT_EQ(limits.size(), 1u) << names[i];
    ASSERT_EQ(limits[0].size(), 2u) << names[i];
    EXPECT_DOUBLE_EQ(baxter.lower()[i], limits[0][0]) << names[i];
    EXPECT_DOUBLE_EQ(baxter.upper()[i], limits[0][1]) << names[i];
  }
  EXPECT_EQ(baxter.base_link(), "base");
  EXPECT_EQ(baxter.tip_link(), "left_gripper");
  EXPECT_EQ(baxter.name(), "baxter_left_arm");
  EXPECT_FALSE(baxter.is_planar());
}

TEST(Robot, BaxterRestIsNeutralPose) {
  const Robot baxter = Robot::baxter_left_arm();
  Eigen::VectorXd neutral(7);
  neutral << 0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0;
  EXPECT_EQ(baxter.rest(), neutral);
}

TEST(Robot, BaxterLocksWristRollLeavingSixActiveJoints) {
  const Robot baxter = Robot::baxter_left_arm();
  EXPECT_EQ(baxter.n_active(), 6);
  EXPECT_EQ(baxter.active_joints(), (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(baxter.locked(), (std::vector<bool>{false, false, false, false, false, false, true}));
}

TEST(Robot, BaxterFirstJointOriginIsShoulder) {
  const Eigen::Vector3d origin = Robot::baxter_left_arm().origin();
  expect_near(origin, Eigen::Vector3d(0.064027, 0.259027, 0.129626), 1e-6, "left_s0 origin");
}

TEST(Robot, BaxterWristRollDoesNotMoveTip) {
  const Robot baxter = Robot::baxter_left_arm();
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q = random_q(baxter, rng);
    const Eigen::Vector3d tip = baxter.fk(q);
    for (double w2 : {-3.0, -1.0, 0.5, 2.9}) {
      q[6] = w2;
      expect_near(baxter.fk(q), tip, 1e-12, "left_w2 = " + std::to_string(w2));
    }
  }
}

TEST(Robot, OriginalBaxterUrdfMatchesShippedModel) {
  const std::string path = kSharedDir + "/reference/baxter/baxter.urdf";
  if (!std::filesystem::exists(path)) {
    GTEST_SKIP() << "optional reference URDF not found at " << path
                 << " (only present beside the development checkout)";
  }
  const Robot original = Robot::from_urdf(path, "base", "left_gripper");
  const Robot shipped = Robot::baxter_left_arm();
  ASSERT_EQ(original.joint_names(), shipped.joint_names());
  EXPECT_EQ(original.lower(), shipped.lower());
  EXPECT_EQ(original.upper(), shipped.upper());
  EXPECT_EQ(original.name(), "baxter");  // from_urdf names the robot after the file stem
  expect_near(original.origin(), shipped.origin(), 1e-12, "first joint");

  for (const FkCase& c : load_fk_cases()) {
    expect_near(original.fk(c.q), c.tip, kFkTolerance, "original vs reference");
    expect_near(original.fk(c.q), shipped.fk(c.q), 1e-12, "original vs shipped");
  }
  std::mt19937_64 rng(20240611);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_q(shipped, rng);
    expect_near(original.fk(q), shipped.fk(q), 1e-12, "random q " + std::to_string(trial));
  }
}

// --- planar arm ----------------------------------------------------------------

TEST(Robot, PlanarArmAtZerosPointsAlongX) {
  const Robot arm = Robot::planar();
  ASSERT_EQ(arm.n_joints(), 6);
  expect_near(arm.fk(Eigen::VectorXd::Zero(6)), Eigen::Vector3d(1.0, 0.0, 0.0), 1e-12, "zeros");
}

TEST(Robot, PlanarArmFirstJointQuarterTurnPointsAlongY) {
  const Robot arm = Robot::planar();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q[0] = M_PI / 2;
  expect_near(arm.fk(q), Eigen::Vector3d(0.0, 1.0, 0.0), 1e-12, "joint1 = pi/2");
}

TEST(Robot, PlanarArmElbowExamplesMatchHandComputation) {
  // Six links of 1/6 m. joint4 = pi/2: links 1-3 along x (0.5 m), links 4-6 along y (0.5 m).
  const Robot arm6 = Robot::planar();
  Eigen::VectorXd q6 = Eigen::VectorXd::Zero(6);
  q6[3] = M_PI / 2;
  expect_near(arm6.fk(q6), Eigen::Vector3d(0.5, 0.5, 0.0), 1e-12, "joint4 = pi/2");

  // Two links of 1 m, q = (pi/4, pi/2): (cos 45, sin 45) + (cos 135, sin 135) = (0, sqrt 2).
  const Robot arm2 = Robot::planar(2, 2.0);
  expect_near(arm2.fk(Eigen::Vector2d(M_PI / 4, M_PI / 2)), Eigen::Vector3d(0.0, std::sqrt(2.0), 0.0),
              1e-12, "two-link elbow");
}

TEST(Robot, PlanarArmHasSymmetricLimitsZeroRestAndNoLockedJoint) {
  const Robot arm = Robot::planar(4, 2.0);
  EXPECT_TRUE(arm.is_planar());
  EXPECT_EQ(arm.n_joints(), 4);
  EXPECT_EQ(arm.n_active(), 4);
  EXPECT_EQ(arm.lower(), Eigen::VectorXd::Constant(4, -M_PI));
  EXPECT_EQ(arm.upper(), Eigen::VectorXd::Constant(4, M_PI));
  EXPECT_EQ(arm.rest(), Eigen::VectorXd::Zero(4));
  EXPECT_EQ(arm.origin(), Eigen::Vector3d::Zero());
  EXPECT_EQ(arm.name(), "planar-4");
  EXPECT_EQ(arm.base_link(), "base");
  EXPECT_EQ(arm.tip_link(), "tip");
}

TEST(Robot, PlanarArmTipStaysInPlane) {
  const Robot arm = Robot::planar();
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    EXPECT_EQ(arm.fk(random_q(arm, rng)).z(), 0.0);
  }
}

// --- URDF loading ----------------------------------------------------------------

TEST(Robot, ContinuousJointGetsPlusMinusPiAndPrismaticJointWorks) {
  const std::string path = write_temp_file("spin_slide.urdf", kSpinSlideUrdf);
  const Robot robot = Robot::from_urdf(path, "base", "tip");
  ASSERT_EQ(robot.n_joints(), 2);
  EXPECT_EQ(robot.joint_names(), (std::vector<std::string>{"spin", "slide"}));
  EXPECT_DOUBLE_EQ(robot.lower()[0], -M_PI);
  EXPECT_DOUBLE_EQ(robot.upper()[0], M_PI);
  EXPECT_DOUBLE_EQ(robot.lower()[1], 0.0);
  EXPECT_DOUBLE_EQ(robot.upper()[1], 0.5);
  EXPECT_EQ(robot.rest(), Eigen::Vector2d::Zero());
  EXPECT_EQ(robot.name(), "marl_ik_spin_slide");  // the file stem
  expect_near(robot.origin(), Eigen::Vector3d(0.0, 0.0, 0.1), 1e-12, "spin origin");
  // The slide extends the 0.2 m link by 0.3 m; the spin turns it a quarter turn to +y.
  expect_near(robot.fk(Eigen::Vector2d(0.0, 0.0)), Eigen::Vector3d(0.2, 0.0, 0.1), 1e-12, "zeros");
  expect_near(robot.fk(Eigen::Vector2d(M_PI / 2, 0.3)), Eigen::Vector3d(0.0, 0.5, 0.1), 1e-12,
              "spin pi/2, slide 0.3");
  std::filesystem::remove(path);
}

TEST(Robot, ContinuousJointKeepsLimitsOnlyWhenARangeIsGiven) {
  // The contract (issue 2): continuous joints get [-pi, pi] unless limits are
  // given. A <limit> with only effort and velocity gives no range; one with
  // lower < upper does, and is kept.
  const std::string axis = "<axis xyz=\"0 0 1\"/>";
  std::string effort_only = kSpinSlideUrdf;
  effort_only.insert(effort_only.find(axis) + axis.size(),
                     "\n    <limit effort=\"1\" velocity=\"1\"/>");
  const Robot free_spin = Robot::from_urdf_string(effort_only, "base", "tip");
  EXPECT_DOUBLE_EQ(free_spin.lower()[0], -M_PI);
  EXPECT_DOUBLE_EQ(free_spin.upper()[0], M_PI);

  std::string ranged = kSpinSlideUrdf;
  ranged.insert(ranged.find(axis) + axis.size(),
                "\n    <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>");
  const Robot limited = Robot::from_urdf_string(ranged, "base", "tip");
  EXPECT_DOUBLE_EQ(limited.lower()[0], -1.0);
  EXPECT_DOUBLE_EQ(limited.upper()[0], 1.0);
}

TEST(Robot, EqualUrdfLimitsAreKept) {
  // Limits come from the URDF: a prismatic joint limited to [0.2, 0.2] m is held
  // at 0.2 m; it must not become a free joint over [-pi, pi].
  std::string xml = kSpinSlideUrdf;
  xml.replace(xml.find("lower=\"0\" upper=\"0.5\""), 21, "lower=\"0.2\" upper=\"0.2\"");
  const Robot robot = Robot::from_urdf_string(xml, "base", "tip");
  EXPECT_DOUBLE_EQ(robot.lower()[1], 0.2);
  EXPECT_DOUBLE_EQ(robot.upper()[1], 0.2);
  EXPECT_DOUBLE_EQ(robot.rest()[1], 0.2);
}

TEST(Robot, RestOutsideZeroDefaultsToMidRange) {
  // Rest is 0 where 0 is inside the limits, else the middle of the range.
  std::string xml = kSpinSlideUrdf;
  xml.replace(xml.find("lower=\"0\""), 9, "lower=\"0.1\"");
  const Robot robot = Robot::from_urdf_string(xml, "base", "tip");
  EXPECT_DOUBLE_EQ(robot.rest()[0], 0.0);
  EXPECT_DOUBLE_EQ(robot.rest()[1], 0.3);
}

TEST(Robot, WithLimitsClampsRest) {
  const Robot arm = Robot::planar(2);
  const Robot narrow = arm.with_limits(Eigen::Vector2d(0.5, -1.0), Eigen::Vector2d(1.0, 1.0));
  EXPECT_EQ(narrow.lower(), Eigen::Vector2d(0.5, -1.0));
  EXPECT_EQ(narrow.upper(), Eigen::Vector2d(1.0, 1.0));
  EXPECT_EQ(narrow.rest(), Eigen::Vector2d(0.5, 0.0));
  EXPECT_EQ(arm.lower(), Eigen::Vector2d::Constant(-M_PI));  // the original is unchanged
}

TEST(Robot, WithRestAndWithLockedReturnModifiedCopies) {
  const Robot arm = Robot::planar(3);
  const Robot moved = arm.with_rest(Eigen::Vector3d(0.1, 0.2, 0.3)).with_locked({"joint2"});
  EXPECT_EQ(moved.rest(), Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(moved.active_joints(), (std::vector<int>{0, 2}));
  EXPECT_EQ(moved.n_active(), 2);
  EXPECT_EQ(arm.rest(), Eigen::Vector3d::Zero());
  EXPECT_EQ(arm.n_active(), 3);
  EXPECT_EQ(moved.with_locked({}).n_active(), 3);  // with_locked replaces the locked set
}

// --- validation messages ----------------------------------------------------------

TEST(RobotValidation, FkWithWrongSizeNamesQAndSizes) {
  const Robot baxter = Robot::baxter_left_arm();
  const std::string msg =
      error_message<std::invalid_argument>([&] { baxter.fk(Eigen::Vector3d::Zero()); });
  EXPECT_EQ(msg.rfind("q ", 0), 0u) << msg;
  EXPECT_TRUE(contains(msg, "7"));
  EXPECT_TRUE(contains(msg, "3"));
}

TEST(RobotValidation, FkWithNanNamesTheIndex) {
  const Robot arm = Robot::planar();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q[2] = std::nan("");
  const std::string msg = error_message<std::invalid_argument>([&] { arm.fk(q); });
  EXPECT_TRUE(contains(msg, "q[2]"));
  q[2] = INFINITY;
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { arm.fk(q); }), "q[2]"));
}

TEST(RobotValidation, MissingUrdfFileNamesThePath) {
  const std::string path = ::testing::TempDir() + "marl_ik_no_such_robot.urdf";
  const std::string msg =
      error_message<std::runtime_error>([&] { Robot::from_urdf(path, "base", "tip"); });
  EXPECT_TRUE(contains(msg, path));
}

TEST(RobotValidation, MalformedUrdfNamesTheSource) {
  const std::string broken = "<robot name=\"broken\"><link name=\"base\"></robot";
  const std::string msg = error_message<std::runtime_error>(
      [&] { Robot::from_urdf_string(broken, "base", "tip", "my_broken_source.urdf"); });
  EXPECT_TRUE(contains(msg, "my_broken_source.urdf"));

  const std::string path = write_temp_file("broken.urdf", broken);
  EXPECT_TRUE(contains(
      error_message<std::runtime_error>([&] { Robot::from_urdf(path, "base", "tip"); }), path));
  std::filesystem::remove(path);
}

TEST(RobotValidation, UnknownBaseLinkIsNamedAndLinksAreListed) {
  const std::string msg = error_message<std::invalid_argument>(
      [] { Robot::from_urdf_string(Robot::baxter_left_arm_urdf(), "pedestal", "left_gripper"); });
  EXPECT_TRUE(contains(msg, "base_link"));
  EXPECT_TRUE(contains(msg, "'pedestal'"));
  EXPECT_TRUE(contains(msg, "left_gripper"));
  EXPECT_TRUE(contains(msg, "torso"));
  EXPECT_TRUE(contains(msg, "left_upper_shoulder"));
}

TEST(RobotValidation, UnknownTipLinkIsNamedAndLinksAreListed) {
  const std::string msg = error_message<std::invalid_argument>(
      [] { Robot::from_urdf_string(Robot::baxter_left_arm_urdf(), "base", "right_gripper"); });
  EXPECT_TRUE(contains(msg, "tip_link"));
  EXPECT_TRUE(contains(msg, "'right_gripper'"));
  EXPECT_TRUE(contains(msg, "left_gripper"));
  EXPECT_TRUE(contains(msg, "left_wrist"));
}

TEST(RobotValidation, ChainWithoutMovableJointIsRejected) {
  const std::string msg = error_message<std::invalid_argument>(
      [] { Robot::from_urdf_string(Robot::baxter_left_arm_urdf(), "base", "torso"); });
  EXPECT_TRUE(contains(msg, "has no movable joint"));
}

TEST(RobotValidation, LockingUnknownJointNamesIt) {
  const std::string msg = error_message<std::invalid_argument>(
      [] { Robot::baxter_left_arm().with_locked({"left_w2", "left_w9"}); });
  EXPECT_TRUE(contains(msg, "'left_w9'"));
  EXPECT_TRUE(contains(msg, "left_s0"));  // the joints that exist are listed
}

TEST(RobotValidation, LockingEveryJointIsRejected) {
  const std::string msg = error_message<std::invalid_argument>(
      [] { Robot::planar(2).with_locked({"joint1", "joint2"}); });
  EXPECT_TRUE(contains(msg, "locked"));
}

TEST(RobotValidation, RestOutsideLimitsNamesTheIndex) {
  const Robot baxter = Robot::baxter_left_arm();
  Eigen::VectorXd rest = baxter.rest();
  rest[3] = -1.0;  // left_e1 is limited to [-0.05, 2.618]
  const std::string msg = error_message<std::invalid_argument>([&] { baxter.with_rest(rest); });
  EXPECT_TRUE(contains(msg, "rest[3]"));
  EXPECT_TRUE(contains(msg, "left_e1"));
}

TEST(RobotValidation, RestWithWrongSizeOrNanNamesRest) {
  const Robot arm = Robot::planar(3);
  EXPECT_TRUE(contains(
      error_message<std::invalid_argument>([&] { arm.with_rest(Eigen::Vector2d::Zero()); }),
      "rest must have size 3"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>(
                           [&] { arm.with_rest(Eigen::Vector3d(0.0, std::nan(""), 0.0)); }),
                       "rest[1]"));
}

TEST(RobotValidation, LimitsWithLowerAboveUpperNameTheIndex) {
  const Robot arm = Robot::planar(3);
  const std::string msg = error_message<std::invalid_argument>(
      [&] { arm.with_limits(Eigen::Vector3d(-1.0, 2.0, -1.0), Eigen::Vector3d(1.0, 1.0, 1.0)); });
  EXPECT_TRUE(contains(msg, "lower[1]"));
  EXPECT_TRUE(contains(msg, "upper[1]"));
  EXPECT_TRUE(contains(
      error_message<std::invalid_argument>(
          [&] { arm.with_limits(Eigen::Vector2d::Zero(), Eigen::Vector3d::Zero()); }),
      "lower must have size 3"));
}

TEST(RobotValidation, PlanarRejectsZeroJointsAndNegativeLength) {
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { Robot::planar(0); }), "n_joints"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { Robot::planar(6, -1.0); }), "length"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { Robot::planar(6, 0.0); }), "length"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { Robot::planar(200000000); }),
                       "n_joints must be in [1, 1024], got 200000000"));
}

TEST(RobotValidation, JointWithZeroAxisIsRejectedByName) {
  std::string xml = kSpinSlideUrdf;
  xml.replace(xml.find("<axis xyz=\"1 0 0\"/>"), 19, "<axis xyz=\"0 0 0\"/>");
  const std::string message = error_message<std::invalid_argument>(
      [&] { Robot::from_urdf_string(xml, "base", "tip", "zero_axis.urdf"); });
  EXPECT_TRUE(contains(message, "joint 'slide' in 'zero_axis.urdf' has axis (0, 0, 0)"));
}

}  // namespace
