// Tests of marl_ik::Robot: the shipped Baxter model against reference FK
// numbers, the planar arm, URDF loading and every validation message.

#include <gtest/gtest.h>

#include "test_helpers.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "marl_ik/errors.hpp"
#include "marl_ik/models/continuum.hpp"
#include "marl_ik/models/function.hpp"
#include "marl_ik/models/kdl_chain.hpp"
#include "marl_ik/pose.hpp"
#include "marl_ik/robot.hpp"
#include "models/xml_nesting.hpp"  // cpp/src: the nesting scan, checked against TinyXML below
#include "tinyxml_depth.hpp"          // tests/fuzz

namespace {

using marl_ik::Robot;

const std::string kDataDir = MARL_IK_TEST_DATA_DIR;

/// The optional shared reference folder: $MARL_IK_SHARED when set and not empty, else
/// the default fixed at configure time (MARL_IK_SHARED_DIR, beside the clone).
std::string shared_dir() {
  const char* from_env = std::getenv("MARL_IK_SHARED");
  return from_env != nullptr && *from_env != '\0' ? from_env : MARL_IK_SHARED_DIR;
}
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
  const std::string path = shared_dir() + "/reference/baxter/baxter.urdf";
  if (!std::filesystem::exists(path)) {
    GTEST_SKIP() << "optional reference URDF not found at " << path
                 << " (set MARL_IK_SHARED to the shared reference folder; the default, fixed at configure time, is "
                 << MARL_IK_SHARED_DIR << ")";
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

// --- tip frames ------------------------------------------------------------------

Eigen::Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

/// The file's "tip_rotation_quat_xyzw" of each case (pinocchio's frame of left_gripper).
std::vector<Eigen::Vector4d> load_fk_quaternions_xyzw() {
  std::vector<Eigen::Vector4d> out;
  for (const auto& q : arrays_named(read_text(kDataDir + "/baxter_fk_reference.json"), "tip_rotation_quat_xyzw")) {
    if (q.size() == 4) out.emplace_back(q[0], q[1], q[2], q[3]);
  }
  return out;
}

TEST(RobotFrame, BaxterTipFrameMatchesPinocchioReference) {
  const Robot baxter = Robot::baxter_left_arm();
  ASSERT_TRUE(baxter.has_orientation());
  const auto cases = load_fk_cases();
  const auto quats = load_fk_quaternions_xyzw();
  ASSERT_EQ(quats.size(), cases.size());
  ASSERT_FALSE(cases.empty());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Eigen::Matrix4d m = baxter.fk_pose(cases[i].q);
    expect_near(m.topRightCorner<3, 1>(), cases[i].tip, kFkTolerance, "position, case " + std::to_string(i));
    // The file rounds each quaternion entry to 6 decimals: compare them, up to q ~ -q.
    const Eigen::Vector4d wxyz = marl_ik::quaternion_from_rotation(m.topLeftCorner<3, 3>());
    Eigen::Vector4d ref(quats[i][3], quats[i][0], quats[i][1], quats[i][2]);
    if (ref.dot(wxyz) < 0.0) ref = -ref;
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(wxyz[c], ref[c], kFkTolerance) << "case " << i << ", entry " << c;
  }
}

TEST(RobotFrame, PoseTranslationIsTheFkPositionBitForBit) {
  std::mt19937_64 rng(11);
  marl_ik::ContinuumParams tendons = marl_ik::ContinuumParams::stiff_flop();
  for (const Robot& robot : {Robot::baxter_left_arm(), Robot::planar(),
                             Robot::from_urdf_string(kSpinSlideUrdf, "base", "tip"),
                             Robot::continuum(marl_ik::ContinuumParams::bend_40mm(3)), Robot::continuum(tendons)}) {
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::VectorXd q = random_q(robot, rng);
      const Eigen::Matrix4d m = robot.fk_pose(q);
      EXPECT_EQ(Eigen::Vector3d(m.topRightCorner<3, 1>()), robot.fk(q)) << robot.name() << ", trial " << trial;
      EXPECT_EQ(m.row(3), Eigen::RowVector4d(0, 0, 0, 1));
      EXPECT_NO_THROW(marl_ik::check_pose(m, "frame")) << robot.name();
    }
  }
}

TEST(RobotFrame, PlanarTipFrameTurnsByTheSumOfTheJoints) {
  const Robot arm = Robot::planar(3, 3.0);
  const Eigen::Vector3d q(0.3, -1.1, 0.5);
  const Eigen::Matrix4d m = arm.fk_pose(q);
  EXPECT_LT((m.topLeftCorner<3, 3>() - rot_z(q.sum())).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(RobotFrame, UrdfTipFrameIsTheProductOfItsJointTransforms) {
  // spin_slide.urdf: Trans(0, 0, 0.1) Rz(spin) Trans(0.2, 0, 0) Trans(slide, 0, 0).
  const Robot robot = Robot::from_urdf_string(kSpinSlideUrdf, "base", "tip");
  const Eigen::Vector2d q(0.7, 0.3);
  Eigen::Isometry3d expected = Eigen::Isometry3d::Identity();
  expected.translate(Eigen::Vector3d(0, 0, 0.1)).rotate(rot_z(q[0])).translate(Eigen::Vector3d(0.2 + q[1], 0, 0));
  EXPECT_LT((robot.fk_pose(q) - expected.matrix()).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(RobotFrame, PoseIsOneCountedEvaluation) {
  const Robot baxter = Robot::baxter_left_arm();
  marl_ik::ForwardKinematics fk(baxter);
  const Eigen::Isometry3d f = fk.pose(baxter.rest());
  EXPECT_EQ(fk.evaluations(), 1);
  EXPECT_EQ(f.translation(), fk.position(baxter.rest()));
  EXPECT_EQ(fk.evaluations(), 2);
}

TEST(RobotFrame, FkPoseOfAnArmWithoutOrientationNamesTheRobot) {
  marl_ik::ArmDescription arm;
  arm.joint_names = {"a"};
  arm.lower = Eigen::VectorXd::Constant(1, -1.0);
  arm.upper = Eigen::VectorXd::Constant(1, 1.0);
  arm.origin = Eigen::Vector3d::Zero();
  arm.reach = 1.0;
  arm.name = "slider";
  const auto slide = [](const Eigen::VectorXd& q) { return Eigen::Vector3d(q[0], 0, 0).eval(); };
  const Robot robot = Robot::from_model(std::make_shared<marl_ik::FunctionModel>(1, slide), arm);
  EXPECT_FALSE(robot.has_orientation());
  EXPECT_EQ(error_message<std::invalid_argument>([&] { robot.fk_pose(Eigen::VectorXd::Zero(1)); }),
            "robot 'slider' has no tip orientation: its function model gives the tip position only (fk_pose needs a "
            "KDL chain, a continuum arm, or a function returning 4 x 4 frames: Robot.from_function(..., "
            "returns='pose'))");
  marl_ik::ForwardKinematics fk(robot);
  EXPECT_THROW(fk.pose(Eigen::VectorXd::Zero(1)), std::logic_error);
}

TEST(RobotFrame, FkPoseChecksQAsFkDoes) {
  const Robot arm = Robot::planar();
  EXPECT_EQ(error_message<std::invalid_argument>([&] { arm.fk_pose(Eigen::Vector3d::Zero()); }),
            "q must have size 6, got 3");
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q[4] = NAN;
  EXPECT_EQ(error_message<std::invalid_argument>([&] { arm.fk_pose(q); }), "q[4] must be finite, got nan");
}

TEST(RobotToolAxis, DefaultsToZAndIsNormalisedInACopy) {
  const Robot arm = Robot::baxter_left_arm();
  EXPECT_EQ(arm.tool_axis(), Eigen::Vector3d::UnitZ());
  const Robot tilted = arm.with_tool_axis(Eigen::Vector3d(3, 0, 4));
  EXPECT_EQ(tilted.tool_axis(), Eigen::Vector3d(0.6, 0, 0.8));
  EXPECT_EQ(arm.tool_axis(), Eigen::Vector3d::UnitZ());
  EXPECT_EQ(tilted.fingerprint(), arm.fingerprint());  // no forward kinematics changed
  EXPECT_EQ(tilted.with_locked({}).tool_axis(), tilted.tool_axis());
  EXPECT_EQ(tilted.with_limits(arm.lower(), arm.upper()).tool_axis(), tilted.tool_axis());
}

TEST(RobotToolAxis, ZeroNonFiniteOrWrongSizeAxisIsNamed) {
  const Robot arm = Robot::planar();
  EXPECT_EQ(error_message<std::invalid_argument>([&] { arm.with_tool_axis(Eigen::Vector3d::Zero()); }),
            "tool_axis must be a direction, got a vector of length 0");
  EXPECT_EQ(error_message<std::invalid_argument>([&] { arm.with_tool_axis(Eigen::Vector3d(0, NAN, 1)); }),
            "tool_axis[1] must be finite, got nan");
  EXPECT_EQ(error_message<std::invalid_argument>([&] { arm.with_tool_axis(Eigen::Vector2d(0, 1)); }),
            "tool_axis must have size 3, got 2");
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

// --- hostile URDFs: refused before a recursive parser overflows the stack -----------

/// The links and joints of spin_slide.urdf, without its <robot> element.
std::string spin_slide_body() {
  const std::size_t start = kSpinSlideUrdf.find('>', kSpinSlideUrdf.find("<robot")) + 1;
  return kSpinSlideUrdf.substr(start, kSpinSlideUrdf.rfind("</robot>") - start);
}

/// spin_slide.urdf with its elements nested `depth` deep: the robot element, then
/// depth - 1 nested `open` ... `close` levels (urdfdom ignores unknown elements).
std::string nested_urdf(int depth, const std::string& open = "<pad>", const std::string& close = "</pad>") {
  std::string xml = "<robot name=\"nested\">";
  for (int i = 1; i < depth; ++i) xml += open;
  for (int i = 1; i < depth; ++i) xml += close;
  return xml + spin_slide_body() + "</robot>";
}

/// A serial chain of `links` links l0 .. l{links-1}, one continuous z joint between each pair.
std::string chain_urdf(int links) {
  std::string xml = "<robot name=\"chain\"><link name=\"l0\"/>";
  for (int i = 1; i < links; ++i) {
    const std::string link = "l" + std::to_string(i), parent = "l" + std::to_string(i - 1);
    xml += "<link name=\"" + link + "\"/><joint name=\"j" + std::to_string(i) + "\" type=\"continuous\"><parent link=\"" +
           parent + "\"/><child link=\"" + link + "\"/><origin xyz=\"0.001 0 0\"/><axis xyz=\"0 0 1\"/></joint>";
  }
  return xml + "</robot>";
}

/// A joint element between two links, with extra XML inside it.
std::string joint_xml(const std::string& name, const std::string& type, const std::string& parent,
                      const std::string& child, const std::string& inside = "") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent + "\"/><child link=\"" + child +
         "\"/><origin xyz=\"0.2 0 0\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>" +
         inside + "</joint>";
}

/// A robot element with the named links and the given joints.
std::string robot_xml(const std::vector<std::string>& links, const std::string& joints) {
  std::string xml = "<robot name=\"r\">";
  for (const auto& l : links) xml += "<link name=\"" + l + "\"/>";
  return xml + joints + "</robot>";
}

TEST(RobotHostileUrdf, NestingOf50000LevelsIsRefusedBeforeTheXmlParser) {
  // 50,000 levels overflowed TinyXML's recursion (exit 139) before this check.
  const std::string message = error_message<std::invalid_argument>(
      [] { Robot::from_urdf_string(nested_urdf(50000), "base", "tip", "deep.urdf"); });
  EXPECT_TRUE(contains(message, "URDF 'deep.urdf' nests its XML elements more than 1024 deep")) << message;
}

TEST(RobotHostileUrdf, NestingUpToTheLimitLoadsAndOneMoreIsRefused) {
  EXPECT_EQ(Robot::from_urdf_string(nested_urdf(Robot::kMaxUrdfNesting), "base", "tip").n_joints(), 2);
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] {
                         Robot::from_urdf_string(nested_urdf(Robot::kMaxUrdfNesting + 1), "base", "tip");
                       }),
                       "more than 1024 deep"));
}

TEST(RobotHostileUrdf, EndTagsInCommentsAttributesAndCdataDoNotHideNesting) {
  // TinyXML reads none of these "</pad>" as an end tag, so the levels still nest.
  const std::string level = "<pad a='</pad></pad>'><!-- </pad></pad> --><![CDATA[</pad></pad>]]>";
  EXPECT_TRUE(contains(error_message<std::invalid_argument>(
                           [&] { Robot::from_urdf_string(nested_urdf(1100, level, "</pad>"), "base", "tip"); }),
                       "more than 1024 deep"));
}

TEST(RobotHostileUrdf, StartTagsInCommentsAndCdataAreNotNesting) {
  std::string opens;
  for (int i = 0; i < 5000; ++i) opens += "<pad>";
  const std::string xml = nested_urdf(2, "<!--" + opens + "--><![CDATA[" + opens + "]]>", "");
  EXPECT_EQ(Robot::from_urdf_string(xml, "base", "tip").n_joints(), 2);
}

TEST(RobotHostileUrdf, NestingScanEqualsTinyXmlDepthOnRandomDocuments) {
  // Documents made of the pieces TinyXML reads in its own way: comments, CDATA,
  // declarations (with and without an encoding), unknown nodes, quoted and unquoted
  // attributes holding markup, repeated attributes, entities, byte order marks and
  // UTF-8 sequences that swallow the '<' or quote after their lead byte. (A million
  // such documents of up to 200 pieces agreed too; fuzz_urdf.cpp checks the same.)
  std::vector<std::string> pieces = {
      "<a>", "<a>", "<b>", "<b>", "</a>", "</b>", "<a/>", "<b x='1'>", "<a x=\"</a>\">", "<a x='\xE0'>",
      "<a x=v>", "<a x='&#x3c;'>", "<!-- </a> <a> -->", "<![CDATA[</a><a>]]>", "<!DOCTYPE r [<!ENTITY e '</a>'>]>",
      "<?xml version='1.0'?>", "<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?>", "<?xml encoding='</a>'?>",
      "\xEF\xBB\xBF", "\xE0</a>", "\xC3\xA9", "\xF0<a>", "&#x41;", "&#65;", "&amp;", "&#x4g;", "&lt;", "text ",
      " ", "\n", "<", ">", "/", "'", "\"", "=", "</", "/>", "<!", "<?", "]]>", "-->", "< a>", "<_x>", "</_x>",
      "<a\xE0>", "</a\xE0>", "<b\n x = '2' >", "<a x='1' x='2'>", "<?XML encoding='&#85;TF-8'?>"};
  std::string many = "<a";  // 20 attributes, past the short list of the scan's repeat check
  for (int k = 0; k < 20; ++k) many += " k" + std::to_string(k) + "='v'";
  pieces.push_back(many + ">");
  pieces.push_back(many + " k3='again'>");
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<std::size_t> pick(0, pieces.size() - 1);
  std::uniform_int_distribution<int> length(1, 80);
  int nested = 0;
  for (int doc = 0; doc < 3000; ++doc) {
    std::string xml = doc % 3 == 0 ? "<?xml version=\"1.0\"?>" : "";
    for (int i = length(rng); i > 0; --i) xml += pieces[pick(rng)];
    const int expected = marl_ik::testing::tinyxml_depth(xml);
    ASSERT_EQ(marl_ik::detail::xml_nesting_depth(xml, Robot::kMaxUrdfNesting), expected) << "document " << doc << ": " << xml;
    nested += expected >= 3;
  }
  EXPECT_GT(nested, 300);  // the documents do nest
}

TEST(RobotHostileUrdf, ChainDeeperThanTheLimitIsRefusedBeforeKdlParser) {
  // A chain of 10,000 links overflowed kdl_parser's recursion (exit 139); the
  // limit is checked on urdfdom's tree first. Exactly kMaxUrdfDepth links load.
  const Robot longest = Robot::from_urdf_string(chain_urdf(Robot::kMaxUrdfDepth), "l0", "l1023");
  EXPECT_EQ(longest.n_joints(), Robot::kMaxUrdfDepth - 1);
  const std::string message = error_message<std::invalid_argument>(
      [] { Robot::from_urdf_string(chain_urdf(Robot::kMaxUrdfDepth + 1), "l0", "l1024", "long.urdf"); });
  EXPECT_TRUE(contains(message, "the link tree of 'long.urdf' is more than 1024 links deep (at link 'l1024'"))
      << message;
}

TEST(RobotHostileUrdf, LinkWithTwoParentsOrALoopIsRefusedByName) {
  const std::string diamond = robot_xml({"base", "a", "b", "c"}, joint_xml("j1", "revolute", "base", "a") +
                                                                    joint_xml("j2", "revolute", "base", "b") +
                                                                    joint_xml("j3", "revolute", "a", "c") +
                                                                    joint_xml("j4", "revolute", "b", "c"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { Robot::from_urdf_string(diamond, "base", "a"); }),
                       "link 'c' of '<urdf string>' is reached twice from the root link"));
  const std::string loop = robot_xml({"base", "a", "b"}, joint_xml("j1", "revolute", "base", "a") +
                                                             joint_xml("j2", "revolute", "a", "b") +
                                                             joint_xml("j3", "revolute", "b", "a"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { Robot::from_urdf_string(loop, "base", "b"); }),
                       "link 'a' of '<urdf string>' is reached twice"));
}

TEST(RobotHostileUrdf, NulByteIsRefusedWithItsOffset) {
  std::string xml = kSpinSlideUrdf;
  xml.insert(40, 1, '\0');
  EXPECT_TRUE(contains(
      error_message<std::invalid_argument>([&] { Robot::from_urdf_string(xml, "base", "tip", "nul.urdf"); }),
      "URDF 'nul.urdf' has a NUL byte at offset 40"));
}

TEST(RobotHostileUrdf, TextLargerThanTheLimitIsRefusedUnparsed) {
  const std::string xml = kSpinSlideUrdf + std::string(Robot::kMaxUrdfBytes, ' ');
  EXPECT_TRUE(contains(
      error_message<std::invalid_argument>([&] { Robot::from_urdf_string(xml, "base", "tip", "huge.urdf"); }),
      "URDF 'huge.urdf' has " + std::to_string(xml.size()) + " bytes, more than the 16777216 allowed"));
  // A file that never ends is read only one 64 KiB chunk past the limit.
  if (std::filesystem::exists("/dev/zero")) {
    EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { Robot::from_urdf("/dev/zero", "base", "tip"); }),
                         "URDF '/dev/zero' has 16842752 bytes, more than the 16777216 allowed"));
  }
}

TEST(RobotHostileUrdf, TruncatedUtf8AtTheEndIsAParseError) {
  // TinyXML steps over the whole sequence, past the end of the text (valgrind saw it
  // read outside the string before the text was padded).
  const std::string xml = "<?xml version=\"1.0\"?><robot name=\"a\" b=\"\xE0";
  EXPECT_TRUE(contains(error_message<std::runtime_error>([&] { Robot::from_urdf_string(xml, "a", "b", "utf8.urdf"); }),
                       "failed to parse URDF 'utf8.urdf'"));
}

TEST(RobotHostileUrdf, DirectoryAsUrdfPathSaysItIsADirectory) {
  const std::string dir = ::testing::TempDir();
  const std::string message =
      error_message<marl_ik::IsADirectoryError>([&] { Robot::from_urdf(dir, "base", "tip"); });
  EXPECT_EQ(message, "URDF path '" + dir + "' is a directory, not a file");
}

// --- joints the solver cannot move one agent each -----------------------------------

TEST(RobotJoints, FloatingAndPlanarJointsInTheChainAreRefusedByName) {
  for (const std::string type : {"floating", "planar"}) {
    const std::string xml = robot_xml({"base", "a", "b", "tip"}, joint_xml("j1", "revolute", "base", "a") +
                                                                    joint_xml("odd", type, "a", "b") +
                                                                    joint_xml("j2", "revolute", "b", "tip"));
    EXPECT_TRUE(contains(error_message<std::invalid_argument>(
                             [&] { Robot::from_urdf_string(xml, "base", "tip", "odd.urdf"); }),
                         "joint 'odd' in 'odd.urdf' is a " + type + " joint"))
        << type;
    EXPECT_EQ(Robot::from_urdf_string(xml, "b", "tip").joint_names(), std::vector<std::string>{"j2"})
        << "outside the chain a " << type << " joint is harmless";
  }
}

/// base -j1-> a -j2-> b -mm-> c -fixed-> tip, all revolute about z; `mimic` goes inside mm.
std::string mimic_urdf(const std::string& mimic) {
  return robot_xml({"base", "a", "b", "c", "tip"},
                   joint_xml("j1", "revolute", "base", "a") + joint_xml("j2", "revolute", "a", "b") +
                       joint_xml("mm", "revolute", "b", "c", mimic) + joint_xml("fix", "fixed", "c", "tip"));
}

TEST(RobotJoints, MimicJointFollowsItsLeaderAndIsNotAnActuator) {
  const Robot coupled =
      Robot::from_urdf_string(mimic_urdf("<mimic joint=\"j2\" multiplier=\"2\" offset=\"0.1\"/>"), "base", "tip");
  const Robot free = Robot::from_urdf_string(mimic_urdf(""), "base", "tip");
  EXPECT_EQ(coupled.joint_names(), (std::vector<std::string>{"j1", "j2"}));
  EXPECT_EQ(free.n_joints(), 3);
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = random_q(coupled, rng);
    expect_near(coupled.fk(q), free.fk(Eigen::Vector3d(q[0], q[1], 2.0 * q[1] + 0.1)), 1e-12, "mm = 2 j2 + 0.1");
    EXPECT_EQ(coupled.points(q).cols(), free.points(Eigen::Vector3d(q[0], q[1], 2.0 * q[1] + 0.1)).cols());
  }
}

TEST(RobotJoints, MimicOfAMimicComposesBothCouplings) {
  // mm mimics j3 = 3 j2 - 0.2 (j3 is a movable joint after the tip, outside the chain
  // but mimicking j2 itself); mm = 2 (3 j2 - 0.2) + 0.1.
  std::string xml = mimic_urdf("<mimic joint=\"j3\" multiplier=\"2\" offset=\"0.1\"/>");
  xml.insert(xml.rfind("</robot>"), "<link name=\"far\"/>" + joint_xml("j3", "revolute", "tip", "far",
                                                                     "<mimic joint=\"j2\" multiplier=\"3\" offset=\"-0.2\"/>"));
  const Robot coupled = Robot::from_urdf_string(xml, "base", "tip");
  const Robot free = Robot::from_urdf_string(mimic_urdf(""), "base", "tip");
  const Eigen::Vector2d q(0.3, -0.4);
  expect_near(coupled.fk(q), free.fk(Eigen::Vector3d(0.3, -0.4, 2.0 * (3.0 * -0.4 - 0.2) + 0.1)), 1e-12, "composed");
}

TEST(RobotJoints, MimicLeaderOutsideTheChainOrInALoopIsRefusedByName) {
  const std::string outside = mimic_urdf("<mimic joint=\"j1\"/>");
  EXPECT_TRUE(contains(
      error_message<std::invalid_argument>([&] { Robot::from_urdf_string(outside, "a", "tip", "m.urdf"); }),
      "joint 'mm' in 'm.urdf' mimics joint 'j1', which is not a movable joint of the chain"));
  std::string loop = mimic_urdf("<mimic joint=\"j3\"/>");
  loop.insert(loop.rfind("</robot>"), "<link name=\"far\"/>" + joint_xml("j3", "revolute", "tip", "far",
                                                                       "<mimic joint=\"mm\"/>"));
  EXPECT_TRUE(contains(
      error_message<std::invalid_argument>([&] { Robot::from_urdf_string(loop, "base", "tip", "m.urdf"); }),
      "the <mimic> joints of 'm.urdf' form a loop through joint 'mm'"));
}

TEST(RobotJoints, ReachBoundCoversAMimicSlideScaledByItsLeader) {
  // The slide follows the spin: slide = 0.1 spin + 0.3, so it reaches 0.3 + 0.1 pi.
  std::string xml = kSpinSlideUrdf;
  xml.insert(xml.rfind("</joint>"), "<mimic joint=\"spin\" multiplier=\"0.1\" offset=\"0.3\"/>");
  const Robot coupled = Robot::from_urdf_string(xml, "base", "tip");
  ASSERT_EQ(coupled.n_joints(), 1);
  EXPECT_NEAR(coupled.reach(), 0.2 + 0.3 + 0.1 * M_PI, 1e-12);
  expect_near(coupled.fk(Eigen::VectorXd::Constant(1, M_PI)), Eigen::Vector3d(-(0.5 + 0.1 * M_PI), 0.0, 0.1), 1e-12,
              "spin pi");
}

TEST(KdlChainModelValidation, CouplingIsCheckedEntryByEntry) {
  const Robot arm = Robot::planar(3);
  const KDL::Chain& chain = *marl_ik::kdl_chain(arm);
  using marl_ik::JointCoupling;
  using marl_ik::KdlChainModel;
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { KdlChainModel(chain, "", {{0, 1, 0}}); }),
                       "coupling must have one entry per chain joint (3), got 1"));
  EXPECT_TRUE(contains(
      error_message<std::invalid_argument>([&] { KdlChainModel(chain, "", {{0, 1, 0}, {3, 1, 0}, {0, 1, 0}}); }),
      "coupling[1].actuator must be in [0, 3), got 3"));
  EXPECT_TRUE(contains(
      error_message<std::invalid_argument>([&] { KdlChainModel(chain, "", {{0, 1, 0}, {2, 1, 0}, {0, 1, 0}}); }),
      "coupling: actuator 1 drives no joint"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>(
                           [&] { KdlChainModel(chain, "", {{0, 1, 0}, {0, NAN, 0}, {0, 1, 0}}); }),
                       "coupling[1].multiplier must be finite"));
  EXPECT_EQ(KdlChainModel(chain, "", {{0, 1, 0}, {0, -1, 0.5}, {1, 1, 0}}).n_joints(), 2);
}

// --- geometry a double cannot represent ---------------------------------------------

TEST(RobotGeometry, JointOriginOf1e300IsRefusedByName) {
  std::string xml = kSpinSlideUrdf;
  xml.replace(xml.find("<origin xyz=\"0.2 0 0\""), 21, "<origin xyz=\"1e300 0 0\"");
  EXPECT_TRUE(contains(
      error_message<std::invalid_argument>([&] { Robot::from_urdf_string(xml, "base", "tip", "far.urdf"); }),
      "joint 'slide' in 'far.urdf' has origin xyz (1.0000000000000001e+300, 0, 0)"));
}

TEST(RobotGeometry, ReachBeyondTheBoundIsRefusedWhenTheRobotIsBuilt) {
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { Robot::planar(6, 1e300); }),
                       "length must be at most 1000000 m (Robot::kMaxReach), got 1.0000000000000001e+300"));
  std::string xml = kSpinSlideUrdf;  // a prismatic stroke of 1e7 m
  xml.replace(xml.find("upper=\"0.5\""), 11, "upper=\"1e7\"");
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { Robot::from_urdf_string(xml, "base", "tip"); }),
                       "the reach bound of 'spin_slide' is 10000000.199999999 m, more than Robot::kMaxReach"));
  marl_ik::ArmDescription arm;
  arm.joint_names = {"joint1", "joint2"};
  arm.lower = arm.upper = Eigen::Vector2d::Zero();
  arm.reach = 2e6;
  const auto model = Robot::planar(2).model_ptr();
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { Robot::from_model(model, arm); }),
                       "reach must be finite and in [0, 1000000] m"));
  arm.reach.reset();
  arm.origin = Eigen::Vector3d(0.0, 3e6, 0.0);
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { Robot::from_model(model, arm); }),
                       "origin must be within 1000000 m"));
}

}  // namespace
