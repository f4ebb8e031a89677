#pragma once
// Shared helpers of the GoogleTest suite: checking an exception's type and message.

#include <gtest/gtest.h>

#include <string>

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

}  // namespace marl_ik::testing
