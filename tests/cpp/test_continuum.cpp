// Tests of the constant-curvature continuum arm (models/continuum.hpp) against closed
// forms and an independent product of homogeneous transforms, and of FunctionModel
// (models/function.hpp): an arm behind a callable.

#include <gtest/gtest.h>

#include "test_helpers.hpp"

#include <array>
#include <atomic>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "marl_ik/config.hpp"
#include "marl_ik/models/continuum.hpp"
#include "marl_ik/models/function.hpp"
#include "marl_ik/pose.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/solver.hpp"

namespace {

using marl_ik::ArcParams;
using marl_ik::ContinuumActuation;
using marl_ik::ContinuumParams;
using marl_ik::FunctionModel;
using marl_ik::Robot;
using marl_ik::testing::contains;
using marl_ik::testing::error_message;

constexpr double kTol = 1e-9;  // [m], the acceptance tolerance of issue 10

// --- an independent implementation ------------------------------------------
// Webster & Jones (2010), eq. 3 / CRVisToolkit's arc_transform: a section is the
// in-plane arc (in the x-z plane: rotation Ry(theta), translation
// r (1 - cos theta, 0, sin theta), r = 1 / kappa) conjugated by the rotation Rz(phi)
// of its bending plane. Plain 4 x 4 arrays, no Eigen, no series: only small angles
// that divide safely are used against it.

using H = std::array<std::array<double, 4>, 4>;

H identity() {
  H h{};
  for (int i = 0; i < 4; ++i) h[i][i] = 1.0;
  return h;
}

H mul(const H& a, const H& b) {
  H c{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) c[i][j] += a[i][k] * b[k][j];
  return c;
}

H rot_z(double a) {
  H h = identity();
  h[0][0] = std::cos(a);
  h[0][1] = -std::sin(a);
  h[1][0] = std::sin(a);
  h[1][1] = std::cos(a);
  return h;
}

H planar_arc(double kappa, double length) {
  H h = identity();
  if (kappa == 0.0) {
    h[2][3] = length;
    return h;
  }
  const double t = kappa * length, r = 1.0 / kappa;
  h[0][0] = std::cos(t);
  h[0][2] = std::sin(t);
  h[2][0] = -std::sin(t);
  h[2][2] = std::cos(t);
  h[0][3] = r * (1.0 - std::cos(t));
  h[2][3] = r * std::sin(t);
  return h;
}

/// Tip frame of sections (kappa_i, phi_i, l_i) chained from the base.
H reference_frame(const std::vector<std::array<double, 3>>& sections) {
  H t = identity();
  for (const auto& [kappa, phi, l] : sections) t = mul(t, mul(rot_z(phi), mul(planar_arc(kappa, l), rot_z(-phi))));
  return t;
}

/// Tip of sections (kappa_i, phi_i, l_i) chained from the base.
Eigen::Vector3d reference_tip(const std::vector<std::array<double, 3>>& sections) {
  const H t = reference_frame(sections);
  return {t[0][3], t[1][3], t[2][3]};
}

/// The largest entry of |m - h|.
double max_difference(const Eigen::Matrix4d& m, const H& h) {
  double out = 0.0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) out = std::max(out, std::abs(m(i, j) - h[i][j]));
  return out;
}

Robot bend_arm(int sections, double length = 0.04) {
  ContinuumParams p;
  p.sections = sections;
  p.section_length = length;
  return Robot::continuum(p);
}

std::string continuum_error(ContinuumParams p) {
  return error_message<std::invalid_argument>([&] { Robot::continuum(p); });
}

// --- closed forms -------------------------------------------------------------

TEST(Continuum, StraightArmPointsAlongZWithTheSumOfItsLengths) {
  const Robot arm = bend_arm(3);
  EXPECT_TRUE(arm.fk(Eigen::VectorXd::Zero(6)).isApprox(Eigen::Vector3d(0, 0, 0.12), 1e-15));
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q << 0, 1.0, 0, -2.0, 0, 3.0;  // phi does not move a straight section
  EXPECT_LT((arm.fk(q) - Eigen::Vector3d(0, 0, 0.12)).norm(), kTol);
}

TEST(Continuum, QuarterCircleEndsAtRadiusTimesOneZeroOne) {
  const double l = 0.04, r = l / (M_PI / 2);
  const Robot arm = bend_arm(1, l);
  EXPECT_LT((arm.fk(Eigen::Vector2d(M_PI / 2, 0.0)) - Eigen::Vector3d(r, 0, r)).norm(), kTol);
  EXPECT_LT((arm.fk(Eigen::Vector2d(M_PI / 2, M_PI / 2)) - Eigen::Vector3d(0, r, r)).norm(), kTol);
  EXPECT_LT((arm.fk(Eigen::Vector2d(M_PI / 2, M_PI)) - Eigen::Vector3d(-r, 0, r)).norm(), kTol);
}

TEST(Continuum, TwoQuarterCirclesInOnePlaneMakeASemicircle) {
  const double l = 0.04, r = l / (M_PI / 2);
  const Robot arm = bend_arm(2, l);
  Eigen::VectorXd q(4);
  q << M_PI / 2, 0.3, M_PI / 2, 0.3;
  EXPECT_LT((arm.fk(q) - Eigen::Vector3d(2 * r * std::cos(0.3), 2 * r * std::sin(0.3), 0)).norm(), kTol);
}

TEST(Continuum, SectionTransformRotatesTheTangentByTheta) {
  const ArcParams arc{0.7, 0.4, 0.05};
  const Eigen::Isometry3d t = marl_ik::arc_transform(arc);
  const Eigen::Vector3d tangent = t.linear().col(2);
  EXPECT_NEAR(std::acos(tangent.z()), 0.7, 1e-12);
  EXPECT_NEAR(std::atan2(tangent.y(), tangent.x()), 0.4, 1e-12);
  // twist-free: Rz(phi) Ry(theta) Rz(-phi) is a rotation about (-sin phi, cos phi, 0)
  const Eigen::AngleAxisd aa(t.linear());
  EXPECT_NEAR(aa.angle(), 0.7, 1e-12);
  EXPECT_LT((aa.axis() - Eigen::Vector3d(-std::sin(0.4), std::cos(0.4), 0)).norm(), 1e-12);
}

TEST(ContinuumFrame, StraightArmFrameIsTheBaseFrameMovedAlongZ) {
  const Robot arm = bend_arm(3);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q << 0, 1.0, 0, -2.0, 0, 3.0;  // phi does not turn a straight section: twist-free
  const Eigen::Matrix4d m = arm.fk_pose(q);
  EXPECT_LT((m.topLeftCorner<3, 3>() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((m.topRightCorner<3, 1>() - Eigen::Vector3d(0, 0, 0.12)).norm(), 1e-15);
}

TEST(ContinuumFrame, OneSectionTurnsByThetaAboutTheNormalOfItsBendingPlane) {
  const Robot arm = bend_arm(1, 0.05);
  for (const auto& [theta, phi] : {std::pair{0.7, 0.4}, std::pair{M_PI / 2, -2.0}, std::pair{1e-7, 1.0}}) {
    const Eigen::Matrix3d r = arm.fk_pose(Eigen::Vector2d(theta, phi)).topLeftCorner<3, 3>();
    const Eigen::Matrix3d expected =
        Eigen::AngleAxisd(theta, Eigen::Vector3d(-std::sin(phi), std::cos(phi), 0)).toRotationMatrix();
    EXPECT_LT((r - expected).cwiseAbs().maxCoeff(), 1e-15) << "theta " << theta << ", phi " << phi;
    // the tool axis +z becomes the tangent at the tip
    EXPECT_LT((r.col(2) - Eigen::Vector3d(std::cos(phi) * std::sin(theta), std::sin(phi) * std::sin(theta),
                                          std::cos(theta))).norm(), 1e-15);
  }
}

TEST(ContinuumFrame, TwoQuarterCirclesInOnePlaneEndUpsideDown) {
  const double l = 0.04, r = l / (M_PI / 2);
  const Robot arm = bend_arm(2, l);
  Eigen::VectorXd q(4);
  q << M_PI / 2, 0.0, M_PI / 2, 0.0;
  const Eigen::Matrix4d m = arm.fk_pose(q);
  // a half turn about y: x -> -x, z -> -z
  EXPECT_LT((m.topLeftCorner<3, 3>() - Eigen::Vector3d(-1, 1, -1).asDiagonal().toDenseMatrix()).cwiseAbs().maxCoeff(),
            1e-15);
  EXPECT_LT((m.topRightCorner<3, 1>() - Eigen::Vector3d(2 * r, 0, 0)).norm(), kTol);
}

TEST(ContinuumFrame, FrameIsTheLastOfTheSectionFramesAndItsTranslationTheTip) {
  const auto model = std::make_shared<marl_ik::ContinuumModel>(ContinuumParams::bend_40mm(3));
  Eigen::VectorXd q(6);
  q << 0.3, -1.0, 1.2, 2.0, 0.4, 0.1;
  const Eigen::Isometry3d frame = model->frame(q);
  EXPECT_EQ(frame.linear(), model->section_frames(q).back().linear());
  EXPECT_LT((frame.translation() - model->section_frames(q).back().translation()).norm(), 1e-16);
  EXPECT_EQ(frame.translation(), model->tip(q));
}

// --- against the independent implementation -----------------------------------

/// The sections (kappa, phi, l) of the independent implementation for q of `arm`: bend
/// actuators directly, tendon lengths through arc_from_tendons (checked on its own above).
std::vector<std::array<double, 3>> reference_sections(const Robot& arm, const Eigen::VectorXd& q) {
  const ContinuumParams& p = *marl_ik::continuum_params(arm);
  std::vector<std::array<double, 3>> out;
  for (int i = 0; i < p.sections; ++i) {
    const ArcParams a = p.actuation == ContinuumActuation::Bend
                            ? ArcParams{q[2 * i], q[2 * i + 1], p.length(i)}
                            : marl_ik::arc_from_tendons(q[3 * i], q[3 * i + 1], q[3 * i + 2], p.tendon_radius);
    out.push_back({a.theta / a.length, a.phi, a.length});
  }
  return out;
}

TEST(ContinuumFrame, FramesMatchTheProductOfHomogeneousTransforms) {
  ContinuumParams uneven;
  uneven.sections = 3;
  uneven.lengths = {0.04, 0.03, 0.05};
  std::mt19937_64 rng(17);
  for (const Robot& arm : {Robot::continuum(uneven), Robot::continuum(ContinuumParams::stiff_flop())}) {
    for (int trial = 0; trial < 200; ++trial) {
      const Eigen::VectorXd q = marl_ik::testing::random_pose(arm, rng);
      EXPECT_LT(max_difference(arm.fk_pose(q), reference_frame(reference_sections(arm, q))), kTol)
          << arm.name() << ", trial " << trial;
    }
  }
}

TEST(Continuum, BendArmMatchesTheProductOfHomogeneousTransforms) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> theta(0.0, M_PI / 2), phi(-M_PI, M_PI);
  ContinuumParams p;
  p.sections = 3;
  p.lengths = {0.04, 0.03, 0.05};
  const Robot arm = Robot::continuum(p);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd q(6);
    std::vector<std::array<double, 3>> sections;
    for (int i = 0; i < 3; ++i) {
      q[2 * i] = theta(rng);
      q[2 * i + 1] = phi(rng);
      sections.push_back({q[2 * i] / p.lengths[i], q[2 * i + 1], p.lengths[i]});
    }
    EXPECT_LT((arm.fk(q) - reference_tip(sections)).norm(), kTol) << "trial " << trial;
  }
}

TEST(Continuum, SmallBendsApproachTheStraightArmWithoutJumps) {
  const Robot arm = bend_arm(2);
  for (const double t : {1e-2, 1e-3, 1.0001e-4, 1e-4, 0.9999e-4, 1e-5, 1e-8, 1e-12, 1e-300, 0.0}) {
    Eigen::VectorXd q(4);
    q << t, 0.5, t, -1.0;
    const Eigen::Vector3d p = arm.fk(q);
    EXPECT_TRUE(p.allFinite()) << t;
    if (t > 0.0 && t >= 1e-12) {
      const std::vector<std::array<double, 3>> s = {{t / 0.04, 0.5, 0.04}, {t / 0.04, -1.0, 0.04}};
      EXPECT_LT((p - reference_tip(s)).norm(), kTol) << "theta " << t;
    }
    // kappa -> 0: the chord of a bend t differs from the straight section by O(l t)
    EXPECT_LT((p - Eigen::Vector3d(0, 0, 0.08)).norm(), 0.08 * t + kTol) << "theta " << t;
  }
  // kappa = 0 exactly: the reference's straight branch
  EXPECT_LT((arm.fk(Eigen::VectorXd::Zero(4)) - reference_tip({{0.0, 0.5, 0.04}, {0.0, -1.0, 0.04}})).norm(), kTol);
}

TEST(Continuum, SeriesAndClosedFormAgreeAtTheirBorder) {
  for (const double t : {0.99999e-4, 1.00001e-4}) {
    const Eigen::Isometry3d a = marl_ik::arc_transform({t, 0.3, 0.05});
    const double r = 0.05 / t;
    // r (1 - cos t) = 2 r sin^2(t / 2) and r sin t, evaluated in long double
    const long double h = std::sin(static_cast<long double>(t) / 2);
    const long double v = 2.0L * static_cast<long double>(r) * h * h;
    EXPECT_NEAR(a.translation().x(), static_cast<double>(v * std::cos(0.3L)), 1e-17);
    EXPECT_NEAR(a.translation().z(), static_cast<double>(r * std::sin(static_cast<long double>(t))), 1e-17);
  }
}

// --- tendons -------------------------------------------------------------------

TEST(Continuum, TendonLengthsOfTheIssueFormulaMapBackToTheArc) {
  const double d = 0.01;
  for (const ArcParams arc : {ArcParams{0.0, 0.0, 0.05}, ArcParams{0.8, 0.3, 0.05}, ArcParams{1.2, -2.5, 0.045},
                              ArcParams{0.1, 2.0 * M_PI / 3, 0.06}}) {
    // l_i = l (1 - kappa d cos(sigma_i - phi)), sigma_i = 2 pi (i - 1) / 3
    double l[3];
    for (int i = 0; i < 3; ++i) l[i] = arc.length * (1.0 - arc.kappa() * d * std::cos(2 * M_PI * i / 3 - arc.phi));
    const ArcParams back = marl_ik::arc_from_tendons(l[0], l[1], l[2], d);
    EXPECT_NEAR(back.length, arc.length, 1e-15);
    EXPECT_NEAR(back.theta, arc.theta, 1e-12);
    if (arc.theta > 0.0) {
      EXPECT_NEAR(back.phi, arc.phi, 1e-12);
    }
    const Eigen::Vector3d again = marl_ik::tendons_from_arc(back, d);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(again[i], l[i], 1e-15);
  }
}

TEST(Continuum, ShorterFirstTendonBendsTowardsItsSide) {
  const ArcParams arc = marl_ik::arc_from_tendons(0.045, 0.055, 0.055, 0.01);
  EXPECT_NEAR(arc.length, 0.155 / 3, 1e-15);
  EXPECT_NEAR(arc.phi, 0.0, 1e-15);
  EXPECT_NEAR(arc.theta, (0.055 + 0.055 - 2 * 0.045) / 3 / 0.01, 1e-12);
}

TEST(Continuum, StiffFlopArmMatchesTheReferenceThroughTendonLengths) {
  const Robot arm = Robot::continuum(ContinuumParams::stiff_flop());
  ASSERT_EQ(arm.n_joints(), 9);
  EXPECT_EQ(arm.joint_names()[4], "section2_l2");
  EXPECT_NEAR(arm.lower()[0], 0.04, 1e-15);
  EXPECT_NEAR(arm.upper()[0], 0.06, 1e-15);
  std::mt19937_64 rng(3);
  const double d = 0.01;
  for (int trial = 0; trial < 100; ++trial) {
    Eigen::VectorXd q(9);
    std::vector<std::array<double, 3>> sections;
    for (int i = 0; i < 3; ++i) {
      // a random arc, then its tendon lengths by the issue's formula
      const double l = std::uniform_real_distribution<double>(0.045, 0.055)(rng);
      const double kappa = std::uniform_real_distribution<double>(0.0, 20.0)(rng);
      const double phi = std::uniform_real_distribution<double>(-M_PI, M_PI)(rng);
      for (int k = 0; k < 3; ++k) q[3 * i + k] = l * (1.0 - kappa * d * std::cos(2 * M_PI * k / 3 - phi));
      sections.push_back({kappa, phi, l});
    }
    EXPECT_LT((arm.fk(q) - reference_tip(sections)).norm(), kTol) << "trial " << trial;
  }
  EXPECT_LT((arm.fk(arm.rest()) - Eigen::Vector3d(0, 0, 0.15)).norm(), 1e-15);
}

// --- shape, reach, fingerprint ---------------------------------------------------

TEST(Continuum, PointsFollowEachArcAndEndAtTheTip) {
  const double l = 0.04, r = l / (M_PI / 2);
  const Robot one = bend_arm(1, l);
  const Eigen::Matrix3Xd p = one.points(Eigen::Vector2d(M_PI / 2, 0.0), 2);
  ASSERT_EQ(p.cols(), 3);
  EXPECT_LT(p.col(0).norm(), 1e-15);
  EXPECT_LT((p.col(1) - Eigen::Vector3d(r * (1 - std::cos(M_PI / 4)), 0, r * std::sin(M_PI / 4))).norm(), kTol);
  EXPECT_LT((p.col(2) - Eigen::Vector3d(r, 0, r)).norm(), kTol);

  const Robot arm = bend_arm(3);
  Eigen::VectorXd q(6);
  q << 1.0, 0.2, 0.5, -1.0, 1.4, 2.0;
  const Eigen::Matrix3Xd shape = arm.points(q, 8);
  ASSERT_EQ(shape.cols(), 1 + 3 * 8);
  EXPECT_LT((shape.col(shape.cols() - 1) - arm.fk(q)).norm(), 1e-15);
  EXPECT_EQ(arm.points(q, 1).cols(), 4);  // base and the three section ends
  for (int j = 1; j < shape.cols(); ++j) {  // 8 chords per 40 mm arc: each shorter than 5 mm
    EXPECT_LE((shape.col(j) - shape.col(j - 1)).norm(), 0.005 + 1e-12);
  }
}

TEST(Continuum, ReachIsTheSumOfLengthsAndBoundsEverySample) {
  const Robot bend = bend_arm(3);
  EXPECT_DOUBLE_EQ(bend.reach(), 0.12);
  EXPECT_FALSE(bend.reach_estimated());
  EXPECT_EQ(bend.origin(), Eigen::Vector3d::Zero());
  const Robot tendons = Robot::continuum(ContinuumParams::stiff_flop());
  EXPECT_NEAR(tendons.reach(), 3 * 0.06, 1e-15);  // the longest tendon lengths
  std::mt19937_64 rng(11);
  for (const Robot* arm : {&bend, &tendons}) {
    for (int s = 0; s < 2000; ++s) {
      Eigen::VectorXd q(arm->n_joints());
      for (int j = 0; j < q.size(); ++j) {
        q[j] = std::uniform_real_distribution<double>(arm->lower()[j], arm->upper()[j])(rng);
      }
      EXPECT_LE(arm->fk(q).norm(), arm->reach() + 1e-15);
    }
  }
}

TEST(Continuum, FingerprintDependsOnTheParameters) {
  ContinuumParams a = ContinuumParams::stiff_flop();
  ContinuumParams b = a;
  b.tendon_radius = 0.011;
  EXPECT_EQ(Robot::continuum(a).fingerprint(), Robot::continuum(a).fingerprint());
  EXPECT_NE(Robot::continuum(a).fingerprint(), Robot::continuum(b).fingerprint());
  EXPECT_EQ(Robot::continuum(a).model().kind(), "continuum");
}

TEST(Continuum, PresetsAreNamed) {
  EXPECT_EQ(Robot::continuum(ContinuumParams::preset("stiff_flop")).name(), "stiff_flop");
  const Robot three = Robot::continuum(ContinuumParams::preset("3x40"));
  EXPECT_EQ(three.name(), "continuum-3x40mm");
  EXPECT_EQ(three.n_joints(), 6);
  EXPECT_DOUBLE_EQ(three.upper()[0], M_PI / 2);
  EXPECT_DOUBLE_EQ(three.lower()[1], -M_PI);
  EXPECT_EQ(Robot::continuum(ContinuumParams::preset("2x40")).n_joints(), 4);
  EXPECT_EQ(three.joint_names()[3], "section2_phi");
}

// --- validation ----------------------------------------------------------------

TEST(ContinuumValidation, EveryParameterIsNamedInItsError) {
  ContinuumParams p;
  p.sections = 0;
  EXPECT_TRUE(contains(continuum_error(p), "sections must be in [1, 1024], got 0"));
  p = {};
  p.section_length = -0.01;
  EXPECT_TRUE(contains(continuum_error(p), "section_length must be > 0, got -0.01"));
  p = {};
  p.section_length = NAN;
  EXPECT_TRUE(contains(continuum_error(p), "section_length must be finite"));
  p = {};
  p.lengths = {0.04, 0.04};
  EXPECT_TRUE(contains(continuum_error(p), "lengths must have size 3, got 2"));
  p.lengths = {0.04, -1.0, 0.04};
  EXPECT_TRUE(contains(continuum_error(p), "lengths[1] must be finite and > 0, got -1"));
  p = {};
  p.bend_max = 0.0;
  EXPECT_TRUE(contains(continuum_error(p), "bend_max must be in (0, 2 pi], got 0"));
  p.bend_max = 7.0;
  EXPECT_TRUE(contains(continuum_error(p), "bend_max must be in (0, 2 pi], got 7"));
  p = ContinuumParams::stiff_flop();
  p.tendon_radius = 0.0;
  EXPECT_TRUE(contains(continuum_error(p), "tendon_radius must be > 0, got 0"));
  p = ContinuumParams::stiff_flop();
  p.stretch = 1.0;
  EXPECT_TRUE(contains(continuum_error(p), "stretch must be in (0, 1), got 1"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { marl_ik::parse_continuum_actuation("cables"); }),
                       "actuation must be 'bend' or 'tendons', got 'cables'"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { ContinuumParams::preset("octopus"); }),
                       "preset must be 'stiff_flop', '2x40' or '3x40', got 'octopus'"));
}

TEST(ContinuumValidation, TendonLimitsMustStayPositive) {
  const Robot arm = Robot::continuum(ContinuumParams::stiff_flop());
  Eigen::VectorXd lower = arm.lower();
  lower[4] = 0.0;
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { arm.with_limits(lower, arm.upper()); }),
                       "lower[4] (section2_l2) = 0: a tendon length must stay > 0"));
}

// --- the solver on a continuum arm --------------------------------------------

TEST(ContinuumSolver, ForRobotPresetReachesAReachableTarget) {
  const Robot arm = Robot::continuum(ContinuumParams::preset("3x40"));
  Eigen::VectorXd q(6);
  q << 0.9, 0.4, 0.6, -1.2, 1.1, 2.0;
  const marl_ik::Solver solver(arm, marl_ik::SolverConfig::for_robot(arm));
  const marl_ik::SolveResult res = solver.solve(arm.fk(q), 1);
  EXPECT_TRUE(res.reached) << res.error;
}

// --- FunctionModel ---------------------------------------------------------------

Robot function_robot(FunctionModel::Fk fk, int n, int dims = 3) {
  marl_ik::ArmDescription arm;
  for (int i = 0; i < n; ++i) arm.joint_names.push_back("q" + std::to_string(i));
  arm.lower = Eigen::VectorXd::Constant(n, -1.0);
  arm.upper = Eigen::VectorXd::Constant(n, 1.0);
  arm.dims = dims;
  arm.origin = Eigen::Vector3d::Zero();
  arm.reach = 10.0;
  return Robot::from_model(std::make_shared<FunctionModel>(n, std::move(fk), dims, "my_fk"), arm);
}

TEST(FunctionModel, WrappingTheBaxterGivesItsResultsBitForBit) {
  const Robot baxter = Robot::baxter_left_arm();
  auto fk = [baxter](const Eigen::VectorXd& q) -> Eigen::VectorXd { return baxter.fk(q); };
  const Robot wrapped =
      Robot::from_model(std::make_shared<FunctionModel>(7, fk), marl_ik::testing::description_of(baxter))
          .with_locked({"left_w2"});
  EXPECT_FALSE(wrapped.concurrent());
  EXPECT_EQ(wrapped.fingerprint(), "");
  marl_ik::SolverConfig c = marl_ik::SolverConfig::paper_baxter();
  c.episodes = 40;
  const Eigen::Vector3d target(0.6, 0.5, 0.2);
  const marl_ik::SolveResult a = marl_ik::Solver(baxter, c).solve(target, 3);
  const marl_ik::SolveResult b = marl_ik::Solver(wrapped, c).solve(target, 3);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.error, b.error);
  EXPECT_EQ(a.actions, b.actions);
  EXPECT_EQ(a.status, b.status);
}

TEST(FunctionModel, ReturnsOfTheWrongSizeOrNotFiniteNameTheFunction) {
  const Robot four = function_robot([](const Eigen::VectorXd&) { return Eigen::VectorXd::Zero(4).eval(); }, 2);
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { four.fk(Eigen::Vector2d(0, 0)); }),
                       "fk function 'my_fk' returned 4 values; it must return the tip position (x, y, z) [m]"));
  const Robot nan = function_robot([](const Eigen::VectorXd&) { return Eigen::Vector3d(0, NAN, 0).eval(); }, 2);
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { nan.fk(Eigen::Vector2d(0, 0)); }),
                       "fk function 'my_fk' returned a non-finite value nan at index 1"));
  const Robot lifted =
      function_robot([](const Eigen::VectorXd&) { return Eigen::Vector3d(1, 0, 0.5).eval(); }, 2, 2);
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { lifted.fk(Eigen::Vector2d(0, 0)); }),
                       "returned z = 0.5 for a planar arm (dims = 2): z must be 0"));
  const Robot flat = function_robot([](const Eigen::VectorXd& q) { return Eigen::Vector2d(q[0], 1).eval(); }, 2, 2);
  EXPECT_EQ(flat.fk(Eigen::Vector2d(0.5, 0)), Eigen::Vector3d(0.5, 1, 0));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { FunctionModel(0, [](const Eigen::VectorXd& q) { return q; }); }),
                       "n_joints (the size of lower and upper) must be >= 1, got 0"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { FunctionModel(2, nullptr); }),
                       "fk must be a callable"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { FunctionModel(2, [](const Eigen::VectorXd& q) { return q; }, 4); }),
                       "dims must be 2 or 3, got 4"));
}

TEST(FunctionModel, ExceptionsOfTheFunctionEndTheSolveUnchanged) {
  const Robot arm = function_robot([](const Eigen::VectorXd& q) -> Eigen::VectorXd {
    if (q[0] > 0.05) throw std::runtime_error("the arm hit its cage");
    return Eigen::Vector3d(q[0], q[1], 0.0);
  }, 2);
  marl_ik::SolverConfig c = marl_ik::SolverConfig::paper_baxter();
  c.ranges = marl_ik::RangeMode::Given;
  const marl_ik::Solver solver(arm, c);
  EXPECT_EQ(error_message<std::runtime_error>([&] { solver.solve(Eigen::Vector3d(0.5, 0.5, 0), 0); }),
            "the arm hit its cage");
}

/// A pose function arm around `fk` (one joint, robot 'arm', function 'my_pose').
Robot pose_function_robot(FunctionModel::PoseFk fk) {
  marl_ik::ArmDescription arm;
  arm.joint_names = {"q0"};
  arm.lower = Eigen::VectorXd::Constant(1, -1.0);
  arm.upper = Eigen::VectorXd::Constant(1, 1.0);
  arm.origin = Eigen::Vector3d::Zero();
  arm.reach = 10.0;
  arm.name = "arm";
  return Robot::from_model(FunctionModel::returning_pose(1, std::move(fk), "my_pose", "arm"), arm);
}

std::string frame_error(const Eigen::MatrixXd& m) {
  const Robot robot = pose_function_robot([m](const Eigen::VectorXd&) { return m; });
  return error_message<std::invalid_argument>([&] { robot.fk_pose(Eigen::VectorXd::Constant(1, 0.5)); });
}

TEST(FunctionModel, WrappingTheBaxterFramesGivesItsFkPoseBitForBit) {
  const Robot baxter = Robot::baxter_left_arm();
  const marl_ik::ArmDescription arm = marl_ik::testing::description_of(baxter);
  const auto model = FunctionModel::returning_pose(
      7, [baxter](const Eigen::VectorXd& q) -> Eigen::MatrixXd { return baxter.fk_pose(q); }, "baxter_pose");
  const Robot wrapped = Robot::from_model(model, arm).with_locked({"left_w2"});
  EXPECT_TRUE(wrapped.has_orientation());
  EXPECT_EQ(model->returns(), marl_ik::FunctionReturns::Pose);
  EXPECT_FALSE(model->function());
  std::mt19937_64 rng(23);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd q = marl_ik::testing::random_pose(baxter, rng);
    EXPECT_EQ(wrapped.fk_pose(q), baxter.fk_pose(q)) << "trial " << trial;
    EXPECT_EQ(wrapped.fk(q), baxter.fk(q)) << "trial " << trial;
  }
  // Position solves see the same tips, so they are the same solves.
  marl_ik::SolverConfig c = marl_ik::SolverConfig::paper_baxter();
  c.episodes = 40;
  const Eigen::Vector3d target(0.6, 0.5, 0.2);
  const marl_ik::SolveResult a = marl_ik::Solver(baxter, c).solve(target, 3);
  const marl_ik::SolveResult b = marl_ik::Solver(wrapped, c).solve(target, 3);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.actions, b.actions);
  EXPECT_EQ(a.status, b.status);
}

TEST(FunctionModel, PoseFunctionIsCalledOncePerEvaluation) {
  int calls = 0;
  const Robot robot = pose_function_robot([&](const Eigen::VectorXd& q) -> Eigen::MatrixXd {
    ++calls;
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m(0, 3) = q[0];
    return m;
  });
  marl_ik::ForwardKinematics fk(robot);
  EXPECT_EQ(fk.position(Eigen::VectorXd::Constant(1, 0.25)), Eigen::Vector3d(0.25, 0, 0));
  EXPECT_EQ(fk.pose(Eigen::VectorXd::Constant(1, 0.5)).translation(), Eigen::Vector3d(0.5, 0, 0));
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(fk.evaluations(), 2);
  EXPECT_EQ(robot.points(Eigen::VectorXd::Constant(1, 0.5)).col(1), Eigen::Vector3d(0.5, 0, 0));
}

TEST(FunctionModel, BadFramesNameTheFunctionTheRobotAndTheRule) {
  const std::string prefix = "fk function 'my_pose' of robot 'arm' returned a bad tip frame for q = [0.5]: ";
  EXPECT_EQ(frame_error(Eigen::MatrixXd::Identity(3, 4)),
            prefix + "frame must be a 4 x 4 homogeneous transform, got shape (3, 4)");
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 3) = NAN;
  EXPECT_EQ(frame_error(m), prefix + "frame[0, 3] must be finite, got nan");
  m = Eigen::Matrix4d::Identity();
  m(3, 0) = 1.0;
  EXPECT_EQ(frame_error(m), prefix + "frame[3, :] (the last row) must be (0, 0, 0, 1), got (1, 0, 0, 1)");
  m = Eigen::Matrix4d::Identity();
  m(1, 1) = 1.001;
  EXPECT_TRUE(contains(frame_error(m), prefix + "frame[:3, :3] is not a rotation: its columns are not orthonormal"));
  m = Eigen::Matrix4d::Identity();
  m(0, 0) = -1.0;
  EXPECT_EQ(frame_error(m),
            prefix + "frame[:3, :3] is a reflection, not a rotation: its determinant is -1 (a rotation's is +1)");
  // Within the documented tolerance (kRotationTolerance) a frame passes unchanged.
  m = Eigen::Matrix4d::Identity();
  m(1, 1) = 1.0 + 0.4 * marl_ik::kRotationTolerance;
  const Robot robot = pose_function_robot([m](const Eigen::VectorXd&) -> Eigen::MatrixXd { return m; });
  EXPECT_EQ(robot.fk_pose(Eigen::VectorXd::Zero(1)), m);
}

TEST(FunctionModel, PoseModelArgumentsAreChecked) {
  EXPECT_EQ(error_message<std::invalid_argument>([] { FunctionModel::returning_pose(2, nullptr); }),
            "fk must be a callable, got an empty function");
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] {
                         FunctionModel::returning_pose(0, [](const Eigen::VectorXd&) -> Eigen::MatrixXd {
                           return Eigen::Matrix4d::Identity();
                         });
                       }),
                       "n_joints (the size of lower and upper) must be >= 1, got 0"));
  EXPECT_EQ(marl_ik::parse_function_returns("pose"), marl_ik::FunctionReturns::Pose);
  EXPECT_EQ(marl_ik::to_string(marl_ik::FunctionReturns::Position), "position");
  EXPECT_EQ(error_message<std::invalid_argument>([] { marl_ik::parse_function_returns("frame"); }),
            "returns must be 'position' (fk returns the tip position) or 'pose' (the 4 x 4 tip frame), got 'frame'");
}

TEST(FunctionModel, SolveManyOnANonConcurrentArmEvaluatesOnePoseAtATime) {
  std::atomic<int> inside{0}, most{0};
  const Robot arm = function_robot([&](const Eigen::VectorXd& q) -> Eigen::VectorXd {
    const int now = ++inside;
    int seen = most.load();
    while (now > seen && !most.compare_exchange_weak(seen, now)) {
    }
    std::this_thread::yield();
    --inside;
    return Eigen::Vector3d(q[0], q[1], 0.0);
  }, 2);
  marl_ik::SolverConfig c = marl_ik::SolverConfig::paper_baxter();
  c.ranges = marl_ik::RangeMode::Given;
  c.episodes = 5;
  const marl_ik::Solver solver(arm, c);
  Eigen::MatrixXd targets(4, 3);
  targets << 0.5, 0.5, 0, -0.5, 0.2, 0, 0.1, 0.9, 0, 0.3, -0.3, 0;
  const auto many = solver.solve_many(targets, 5, 2);
  EXPECT_EQ(most.load(), 1);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(many[i].q, solver.solve(targets.row(i).transpose(), 5 + i).q);
}

}  // namespace
