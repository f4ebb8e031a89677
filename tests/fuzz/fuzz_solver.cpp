/// \file fuzz_solver.cpp
/// Fuzz target: the solver-file loader, Solver::from_json (what Solver::load parses) on
/// arbitrary text.
///
/// A text that loads must keep the format's contract: to_json() of the loaded solver
/// loads again and gives the same text (a round trip), its experience's poses are within
/// the robot's limits, and it is no larger than Solver::kMaxFileBytes. Every message of
/// a refused text must be valid UTF-8 (Python decodes it): bytes of the file are quoted
/// as \xNN.
///
/// The documented errors are std::invalid_argument and std::runtime_error (the robot's
/// URDF errors, FileNotFoundError); they are caught here. Anything else escaping, a
/// crash, a hang, more memory than -rss_limit_mb or a sanitizer report is a finding.
///
/// Built as fuzz_urdf.cpp is (tests/fuzz/CMakeLists.txt): with libFuzzer (.ci/fuzz.sh)
/// and with replay_main.cpp as the ctest fuzz_replay_solver.

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "marl_ik/solver.hpp"

namespace {

/// True if `text` is valid UTF-8 (no overlong forms, surrogates or code points past U+10FFFF).
bool valid_utf8(const std::string& text) {
  for (std::size_t i = 0; i < text.size();) {
    const auto b = static_cast<unsigned char>(text[i]);
    std::size_t n = b < 0x80 ? 1 : (b >= 0xC2 && b <= 0xDF) ? 2 : (b >= 0xE0 && b <= 0xEF) ? 3
                                                         : (b >= 0xF0 && b <= 0xF4) ? 4 : 0;
    if (n == 0 || i + n > text.size()) return false;
    unsigned long cp = n == 1 ? b : b & (0xFF >> (n + 1));
    for (std::size_t k = 1; k < n; ++k) {
      const auto c = static_cast<unsigned char>(text[i + k]);
      if ((c & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (c & 0x3F);
    }
    if ((n == 3 && cp < 0x800) || (n == 4 && (cp < 0x10000 || cp > 0x10FFFF)) || (cp >= 0xD800 && cp < 0xE000)) {
      return false;
    }
    i += n;
  }
  return true;
}

[[noreturn]] void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_solver: %s: %s\n", what, detail.substr(0, 400).c_str());
  std::abort();
}

void check_loaded(const marl_ik::Solver& solver) {
  const std::string text = solver.to_json();
  if (text.size() > marl_ik::Solver::kMaxFileBytes) finding("to_json beyond kMaxFileBytes", "");
  const marl_ik::Solver again = marl_ik::Solver::from_json(text, "round trip");
  if (again.to_json() != text) finding("the round trip changed the text", text);
  const marl_ik::Experience e = again.experience();
  const marl_ik::Robot& robot = again.robot();
  for (std::size_t i = 0; i < e.memory.size(); ++i) {
    const Eigen::VectorXd& q = e.memory.at(i).q;
    const double slack = 1e-6;
    if (((q - robot.lower()).array() < -slack).any() || ((q - robot.upper()).array() > slack).any()) {
      finding("a remembered pose outside the limits", text);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    check_loaded(marl_ik::Solver::from_json(text, "fuzz.solver"));
  } catch (const std::invalid_argument& e) {
    if (!valid_utf8(e.what())) finding("a message that is not valid UTF-8", e.what());
  } catch (const std::runtime_error& e) {
    if (!valid_utf8(e.what())) finding("a message that is not valid UTF-8", e.what());
  }
  return 0;
}
