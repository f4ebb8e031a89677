// RobotState: everything that rebuilds a Robot without a file (robot_spec.hpp), behind
// pickle and copy in Python and the robot of a saved solver.

#include <cstdint>
#include <sstream>
#include <string>

#include "marl_ik/models/continuum.hpp"
#include "marl_ik/perturbation.hpp"
#include "marl_ik/robot_spec.hpp"
#include "validation.hpp"

namespace marl_ik {

using detail::fail;

RobotState robot_state(const Robot& robot) {
  RobotState s;
  s.model_kind = robot.model().kind();
  s.content = robot.model().content();
  if (s.content.empty()) fail("a robot of model kind '", s.model_kind, "' has no content to rebuild it from");
  s.name = robot.name();
  s.lower = robot.lower();
  s.upper = robot.upper();
  s.rest = robot.rest();
  for (int i = 0; i < robot.n_joints(); ++i) {
    if (robot.locked()[i]) s.locked.push_back(robot.joint_names()[i]);
  }
  return s;
}

namespace {

/// The robot of a KdlChainModel's content (models/kdl_chain.cpp writes it):
/// "urdf\nBASE\nTIP\nXML" or "planar N LENGTH", or (perturbation.cpp)
/// "perturbed E SEED\n" and the nominal chain's content.
Robot kdl_robot_from_content(const std::string& content, const std::string& name) {
  if (content.rfind("perturbed ", 0) == 0) {
    const std::string::size_type line_end = content.find('\n');
    std::istringstream head(content.substr(0, line_end));
    std::string word;
    double e = 0.0;
    std::uint64_t seed = 0;
    if (line_end == std::string::npos || !(head >> word >> e >> seed)) fail("robot state: malformed perturbed content");
    return perturbed_robot(kdl_robot_from_content(content.substr(line_end + 1), name), e, seed);
  }
  if (content.rfind("urdf\n", 0) == 0) {
    const std::string::size_type base_end = content.find('\n', 5);
    const std::string::size_type tip_end =
        base_end == std::string::npos ? std::string::npos : content.find('\n', base_end + 1);
    if (tip_end == std::string::npos) fail("robot state: malformed URDF content");
    return Robot::from_urdf_string(content.substr(tip_end + 1), content.substr(5, base_end - 5),
                                   content.substr(base_end + 1, tip_end - base_end - 1), name);
  }
  std::istringstream in(content);
  std::string word;
  int n = 0;
  double length = 0.0;
  if (in >> word >> n >> length && word == "planar") return Robot::planar(n, length);
  fail("robot state: unknown kdl_chain content");
}

/// The robot of a ContinuumModel's content (models/continuum.cpp writes it):
/// "continuum ACTUATION sections N lengths L1 .. LN [tendon_radius D] [length_scale S1 .. SN]
/// [phi_offset P1 .. PN]". The limits,
/// which bend_max and stretch set, come from the state.
Robot continuum_robot_from_content(const std::string& content, const std::string& name) {
  std::istringstream in(content);
  std::string word, actuation, key;
  ContinuumParams p;
  if (!(in >> word >> actuation >> key >> p.sections) || word != "continuum" || key != "sections" ||
      !(in >> key) || key != "lengths" || p.sections < 1 || p.sections > ContinuumParams::kMaxSections) {
    fail("robot state: malformed continuum content");
  }
  p.actuation = parse_continuum_actuation(actuation);
  p.lengths.resize(static_cast<std::size_t>(p.sections));
  for (double& l : p.lengths) {
    if (!(in >> l)) fail("robot state: malformed continuum content");
  }
  while (in >> key) {  // optional: tendon_radius D, length_scale S1 .. SN, phi_offset P1 .. PN
    if (key == "tendon_radius") {
      if (!(in >> p.tendon_radius)) fail("robot state: malformed continuum content");
    } else if (key == "length_scale" || key == "phi_offset") {
      std::vector<double>& values = key == "length_scale" ? p.length_scale : p.phi_offset;
      values.resize(static_cast<std::size_t>(p.sections));
      for (double& v : values) {
        if (!(in >> v)) fail("robot state: malformed continuum content");
      }
    } else {
      fail("robot state: malformed continuum content");
    }
  }
  p.section_length = p.lengths.front();
  p.name = name;
  if (p.actuation == ContinuumActuation::Tendons) p.stretch = 0.999;  // the state's limits narrow them
  return Robot::continuum(p);
}

}  // namespace

Robot robot_from_state(const RobotState& s) {
  Robot robot = [&] {
    if (s.model_kind == "kdl_chain") return kdl_robot_from_content(s.content, s.name);
    if (s.model_kind == "continuum") return continuum_robot_from_content(s.content, s.name);
    fail("robot state: cannot rebuild a robot of model kind '", s.model_kind, "'");
  }();
  const auto differs = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return a.size() != b.size() || a != b;
  };
  if (differs(robot.lower(), s.lower) || differs(robot.upper(), s.upper)) robot = robot.with_limits(s.lower, s.upper);
  if (differs(robot.rest(), s.rest)) robot = robot.with_rest(s.rest);
  return robot.with_locked(s.locked).with_name(s.name);
}

}  // namespace marl_ik
