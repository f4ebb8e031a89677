#pragma once
/// \file robot_spec.hpp
/// One way to name a robot, shared by `marl_ik`, `python -m marl_ik_cpp` and the
/// experiment rows: the text of --robot ("planar", "planar:N", "planar:N:LENGTH",
/// "baxter", "continuum:PRESET", "perturbed:E:SEED:ROBOT", a URDF path) with its flags,
/// and a canonical JSON form that rebuilds the same robot. The kinds are one table in
/// robot_spec.cpp (kinds()): a new kind of arm is one entry there.
///
/// Also the state that rebuilds a Robot without any file (RobotState, robot_state.cpp),
/// behind pickle and copy in Python and the robot of a saved solver.

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

#include "marl_ik/robot.hpp"

namespace marl_ik {

/// What a command line says about the robot: --robot TEXT, --base-link, --tip-link,
/// --joints, --length, --lock.
struct RobotArgs {
  std::string robot;                ///< "planar[:N[:LENGTH]]", "baxter", a URDF path, ...
  std::string base_link;            ///< URDF robots only
  std::string tip_link;             ///< URDF robots only
  std::optional<int> n_joints;      ///< planar only, the same as planar:N
  std::optional<double> length;     ///< planar only [m], the same as planar:N:LENGTH
  std::vector<std::string> locked;  ///< joints to lock, besides the robot's own locks
};

/// A robot named by its kind and parameters. Plain data: build() makes the robot.
struct RobotSpec {
  std::string kind;                 ///< a name of robot_kind_names(): "planar", "baxter_left_arm", "urdf", ...
  int n_joints = 6;                 ///< planar
  double length = 1.0;              ///< planar [m]
  std::string path;                 ///< urdf: the file, absolute
  std::string xml;                  ///< urdf_string: the URDF text
  std::string preset;               ///< continuum: a ContinuumParams::preset name ("stiff_flop", "3x40", ...)
  int sections = 3;                 ///< continuum_params: number of sections
  double section_length = 0.04;     ///< continuum_params: [m] per section (rest length for tendons)
  std::string actuation = "bend";   ///< continuum_params: "bend" or "tendons"
  double bend_max = M_PI / 2;       ///< continuum_params: [rad] bend actuation's largest theta
  double tendon_radius = 0.01;      ///< continuum_params: [m] tendons' distance from the backbone
  double stretch = 0.2;             ///< continuum_params: tendon lengths in rest (1 -/+ stretch)
  std::string base_link;            ///< urdf, urdf_string
  std::string tip_link;             ///< urdf, urdf_string
  std::string nominal;              ///< perturbed: the nominal robot's spec, its canonical JSON (a nested object in to_json)
  double perturbation = 0.0;        ///< perturbed: the relative error e, in [0, kMaxPerturbation] (perturbation.hpp)
  int seed = 0;                     ///< perturbed: the seed of the errors' draws, >= 0
  std::vector<std::string> locked;  ///< joints locked besides the robot's own
  std::string fingerprint;          ///< urdf: Robot::fingerprint() of the robot when the spec was pinned; "" = unchecked

  /// Builds the robot. Throws FileNotFoundError / std::runtime_error for a missing or
  /// broken URDF file, std::invalid_argument for unknown links or joints, and
  /// std::invalid_argument if the robot's fingerprint is not `fingerprint` (the URDF
  /// file changed since the spec was pinned).
  Robot build() const;
  /// A copy with `fingerprint` set from build() (URDF files; other kinds unchanged).
  RobotSpec pinned() const;
  /// The canonical JSON object: "kind" and that kind's fields, in a fixed order;
  /// "locked" only when not empty, "fingerprint" only when set.
  std::string to_json() const;
  bool operator==(const RobotSpec& other) const { return to_json() == other.to_json(); }
};

/// Parses command-line robot arguments (nothing is loaded: see RobotSpec::build).
/// A kind name wins over a file of the same name; anything else must be an existing
/// URDF file (its path is made absolute). Throws std::invalid_argument naming the
/// argument ("robot", "base_link", "tip_link", "n_joints", "length") and
/// FileNotFoundError for a missing URDF path (one ending in .urdf or .xml, or
/// with a directory part).
RobotSpec parse_robot_spec(const RobotArgs& args);
/// The spec of a canonical JSON object (RobotSpec::to_json, or a row's "robot").
/// Throws std::invalid_argument naming `source` and the field that is missing,
/// unknown or of the wrong type.
RobotSpec robot_spec_from_json(const std::string& json, const std::string& source = "robot spec");
/// The kinds, as written in specs: "planar", "baxter_left_arm", "urdf", "urdf_string", ...
std::vector<std::string> robot_kind_names();
/// One line per kind of --robot text, for help texts ("planar[:N[:LENGTH]]  a planar arm ...").
std::string robot_spec_help();

/// Everything that rebuilds a robot without a file (pickle): the forward model's
/// kind and content, and the description around it.
struct RobotState {
  std::string model_kind;           ///< ForwardModel::kind()
  std::string content;              ///< ForwardModel::content(): the URDF text, the planar parameters, ...
  std::string name;                 ///< Robot::name()
  Eigen::VectorXd lower, upper;     ///< joint limits [rad or m], size n_joints
  Eigen::VectorXd rest;             ///< [rad or m], size n_joints
  std::vector<std::string> locked;  ///< names of the locked joints
};

/// The state of a robot. Throws std::invalid_argument for a model without content
/// (a Python function: its bindings pickle the callable instead).
RobotState robot_state(const Robot& robot);
/// The robot of a state: same fingerprint as the robot it came from. Throws
/// std::invalid_argument for a model kind or content it cannot rebuild.
Robot robot_from_state(const RobotState& state);

}  // namespace marl_ik
