/// \file fuzz_urdf.cpp
/// Fuzz target: URDF loading, Robot::from_urdf_string on arbitrary text.
///
/// The input is the URDF text. Each input is loaded with a few (base, tip)
/// pairs: the first and last link names declared in the input itself (in both
/// directions) and two pairs from a fixed list of common names. A loaded robot
/// is then exercised: FK at its rest pose and limits, and locking a joint.
///
/// The documented errors are std::invalid_argument and std::runtime_error
/// (FileNotFoundError derives from it); they are caught here. Anything else
/// escaping, a crash, a hang or a sanitizer report is a finding.
///
/// Each input without a NUL byte also checks the core's nesting scan
/// (models/xml_nesting.hpp), which refuses URDFs nested deeper than
/// Robot::kMaxUrdfNesting before TinyXML's recursive parse sees them: where the
/// scan lets a text through, TinyXML must nest it exactly as deep as the scan says
/// (tinyxml_depth.hpp); else it aborts.
///
/// Built two ways (tests/fuzz/CMakeLists.txt): with libFuzzer (clang,
/// .ci/fuzz.sh), and with replay_main.cpp as a plain program that replays the
/// corpus and regression files in the normal ctest suite.

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "marl_ik/robot.hpp"
#include "models/xml_nesting.hpp"
#include "tinyxml_depth.hpp"

namespace {

/// Link names commonly used as chain ends; the seed corpus uses them.
const char* const kCommonLinks[] = {"base", "tip", "base_link", "tool0", "world", "left_gripper"};
constexpr std::size_t kCommonLinkCount = sizeof kCommonLinks / sizeof kCommonLinks[0];

/// The values of name="..." (or name='...') in the first `max` <link elements of `xml`.
/// A plain text scan, not XML parsing: it only has to find plausible names.
std::vector<std::string> declared_links(const std::string& xml, std::size_t max) {
  std::vector<std::string> names;
  std::size_t at = 0;
  while (names.size() < max && (at = xml.find("<link", at)) != std::string::npos) {
    at += 5;
    const std::size_t close = xml.find('>', at);
    const std::size_t name = xml.find("name=", at);
    if (name == std::string::npos || (close != std::string::npos && name > close)) continue;
    const std::size_t open_quote = name + 5;
    if (open_quote >= xml.size() || (xml[open_quote] != '"' && xml[open_quote] != '\'')) continue;
    const std::size_t end_quote = xml.find(xml[open_quote], open_quote + 1);
    if (end_quote == std::string::npos) break;
    names.push_back(xml.substr(open_quote + 1, end_quote - open_quote - 1));
    at = end_quote;
  }
  return names;
}

/// Loads the chain base -> tip and uses the robot; the documented errors are fine.
void try_chain(const std::string& xml, const std::string& base, const std::string& tip) {
  try {
    const marl_ik::Robot robot = marl_ik::Robot::from_urdf_string(xml, base, tip, "<fuzz input>");
    (void)robot.fk(robot.rest());  // throws std::invalid_argument for a non-finite rest
    marl_ik::ForwardKinematics fk(robot);
    (void)fk.position(robot.lower());
    (void)fk.position(robot.upper());
    (void)robot.reach();
    // Locking the first joint: fine, or std::invalid_argument if it was the only one.
    (void)robot.with_locked({robot.joint_names().front()});
  } catch (const std::invalid_argument&) {
  } catch (const std::runtime_error&) {
  }
}

/// Aborts if TinyXML nests `xml` differently from the scan (only where the scan
/// found it shallow enough to parse without overflowing the stack). Text with a NUL
/// byte is skipped: the core refuses it before the scan runs, and TinyXML can step
/// over a NUL inside a UTF-8 sequence into the rest, which the scan does not follow.
void check_nesting_scan(const std::string& xml) {
  if (xml.find('\0') != std::string::npos) return;
  const int scanned = marl_ik::detail::xml_nesting_depth(xml, marl_ik::Robot::kMaxUrdfNesting);
  if (scanned > marl_ik::Robot::kMaxUrdfNesting) return;
  const int parsed = marl_ik::testing::tinyxml_depth(xml);
  if (parsed != scanned) {
    std::fprintf(stderr, "nesting scan says %d, TinyXML nests %d deep\n", scanned, parsed);
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  check_nesting_scan(xml);
  std::vector<std::pair<std::string, std::string>> chains;
  const std::vector<std::string> links = declared_links(xml, 64);
  if (!links.empty()) {
    chains.emplace_back(links.front(), links.back());
    chains.emplace_back(links.back(), links.front());
  }
  // Two fixed pairs, chosen by the input's size so that both ends vary over the corpus.
  chains.emplace_back(kCommonLinks[0], kCommonLinks[1 + size % (kCommonLinkCount - 1)]);
  chains.emplace_back(kCommonLinks[2 + size % (kCommonLinkCount - 2)], kCommonLinks[size % 2]);
  for (const auto& [base, tip] : chains) try_chain(xml, base, tip);
  return 0;
}
