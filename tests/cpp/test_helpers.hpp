#pragma once
// Shared helpers of the GoogleTest suite: checking an exception's type and message,
// random poses of a robot, and a Baxter whose tip is measured with noise.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "marl_ik/models/function.hpp"
#include "marl_ik/robot.hpp"

namespace marl_ik::testing {

/// The what() of the E that f() throws; a test failure if it throws nothing.
template <typename E, typename F>
std::string error_message(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an exception";
  return "";
}

/// Succeeds if `text` contains `part`, and shows both otherwise.
inline ::testing::AssertionResult contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\"" << text << "\" does not contain \"" << part << "\"";
}

/// A uniform random pose within the limits, locked joints at rest.
inline Eigen::VectorXd random_pose(const Robot& robot, std::mt19937_64& rng) {
  Eigen::VectorXd q = robot.rest();
  for (int j : robot.active_joints()) {
    q[j] = std::uniform_real_distribution<double>(robot.lower()[j], robot.upper()[j])(rng);
  }
  return q;
}

/// `robot`'s joints, limits, rest pose, origin, reach and dims: the description of a
/// FunctionModel that wraps its fk.
inline marl_ik::ArmDescription description_of(const Robot& robot) {
  marl_ik::ArmDescription arm;
  arm.joint_names = robot.joint_names();
  arm.lower = robot.lower();
  arm.upper = robot.upper();
  arm.rest = robot.rest();
  arm.origin = robot.origin();
  arm.reach = robot.reach();
  arm.dims = robot.dims();
  return arm;
}

/// The Baxter's fk with seeded Gaussian noise `sigma` [m] per coordinate; every `nan_every`-th call (0: never) NaN.
inline Robot noisy_baxter(double sigma, int nan_every = 0, unsigned seed = 1) {
  const Robot baxter = Robot::baxter_left_arm();
  auto rng = std::make_shared<std::mt19937_64>(seed);
  auto calls = std::make_shared<long long>(0);
  auto fk = [baxter, rng, calls, sigma, nan_every](const Eigen::VectorXd& q) -> Eigen::VectorXd {
    std::normal_distribution<double> noise(0.0, sigma);
    Eigen::VectorXd p = baxter.fk(q);
    for (int i = 0; i < 3; ++i) p[i] += noise(*rng);
    if (nan_every > 0 && ++*calls % nan_every == 0) p[1] = NAN;
    return p;
  };
  return Robot::from_model(std::make_shared<marl_ik::FunctionModel>(7, fk, 3, "noisy_fk"), description_of(baxter))
      .with_locked({"left_w2"});
}

}  // namespace marl_ik::testing
