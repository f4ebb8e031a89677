#pragma once
// Shared helpers of the GoogleTest suite: checking an exception's type and message, and
// random poses of a robot.

#include <gtest/gtest.h>

#include <random>
#include <string>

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

}  // namespace marl_ik::testing
