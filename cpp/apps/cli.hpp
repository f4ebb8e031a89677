#pragma once
/// \file cli.hpp
/// The parts of the `marl_ik` command-line program that can be tested without
/// a terminal: argument parsing, target CSV parsing, building the robot and
/// config, and formatting results. Every bad argument or input file throws
/// UsageError with a message naming the flag, or the file and line.

#include <Eigen/Core>

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "marl_ik/agent.hpp"
#include "marl_ik/config.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/solver.hpp"

namespace marl_ik::cli {

/// A bad command line or input file. main() prints it and exits with code 2.
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// What the program was asked to do.
enum class Command {
  Help,     ///< print a help text (Options::help_topic says which)
  Version,  ///< print the version
  Solve,    ///< solve one target
  Sweep,    ///< solve every target of a CSV file
};

/// The three kinds of robot that --robot accepts.
enum class RobotKind {
  Planar,  ///< "planar": Robot::planar(joints, length)
  Baxter,  ///< "baxter": Robot::baxter_left_arm()
  Urdf,    ///< a path ending in ".urdf": Robot::from_urdf(path, base, tip)
};

/// Which robot to build: --robot, --base, --tip, --joints, --length, --lock.
struct RobotOptions {
  std::string robot;                ///< "planar", "baxter" or a path ending in ".urdf"
  std::string base;                 ///< base link, URDF files only
  std::string tip;                  ///< tip link, URDF files only
  std::optional<int> joints;        ///< number of joints, planar only (default 6)
  std::optional<double> length;     ///< total arm length [m], planar only (default 1.0)
  std::vector<std::string> locked;  ///< joints to lock, added to the robot's own locks
};

/// Optional changes to the robot's preset SolverConfig. Unset fields keep the preset.
struct ConfigOverrides {
  std::optional<int> episodes;          ///< --episodes
  std::optional<int> steps;             ///< --steps
  std::optional<int> tilings;           ///< --tilings
  std::optional<double> alpha;          ///< --alpha
  std::optional<double> epsilon;        ///< --epsilon
  std::optional<double> lambda;         ///< --lambda
  std::optional<double> gamma;          ///< --gamma
  std::optional<double> radius;         ///< --radius, target_radius [m]
  std::optional<TraceMode> trace_mode;  ///< --traces accumulating|replacing
  bool no_reward_guided = false;        ///< --no-reward-guided
  std::optional<int> attempts;          ///< --attempts, fresh learners tried in turn
  std::optional<double> max_seconds;    ///< --max-seconds, time budget per solve [s]
};

/// A parsed command line.
struct Options {
  Command command = Command::Help;
  Command help_topic = Command::Help;  ///< with Command::Help: Help (general), Solve or Sweep
  RobotOptions robot;
  ConfigOverrides overrides;
  std::vector<double> target;  ///< solve: x y [z] [m], size 2 or 3
  uint64_t seed = 0;           ///< seed of the solve (sweep: target i gets seed + i)
  int threads = 0;             ///< sweep: worker threads, 0 = all cores (solve ignores it)
  bool json = false;           ///< solve: print one JSON object
  std::string targets_path;    ///< sweep: input CSV
  std::string out_path;        ///< sweep: output CSV
};

/// Parses the arguments after the program name (argv[1..argc)).
/// Throws UsageError naming the unknown, repeated-badly or malformed flag.
Options parse_args(const std::vector<std::string>& args);

/// The help text for a topic: Command::Help (general), Command::Solve or Command::Sweep.
std::string help_text(Command topic);
/// One line telling the user where to find help, fitted to the command in args.
std::string usage_hint(const std::vector<std::string>& args);
/// "marl_ik <MARL_IK_VERSION>".
std::string version_text();

/// The kind of robot a --robot value names; throws UsageError for anything else.
RobotKind robot_kind(const std::string& robot);
/// Builds the robot. Throws std::runtime_error (missing or broken URDF file) and
/// std::invalid_argument (unknown link or joint) from the core.
Robot make_robot(const RobotOptions& options);
/// The robot's preset (paper_planar or paper_baxter; URDF files use paper_baxter
/// with estimated ranges; planar arms get r_max = length) with the overrides applied.
/// Does not validate: the Solver constructor does.
SolverConfig make_config(const RobotOptions& options, const ConfigOverrides& overrides);

/// Targets read from a CSV file.
struct TargetTable {
  Eigen::MatrixXd targets;  ///< shape N x 2 (columns x,y) or N x 3 (x,y,z) [m]
  std::vector<int> lines;   ///< 1-based line of each row in the file, size N
};

/// Parses a targets CSV. The first line that is neither blank nor a '#' comment
/// is the header: x,y or x,y,z, optionally preceded by an id column that is
/// ignored. Blank and '#' lines are skipped everywhere. `source` names the
/// input in messages, which read "SOURCE:LINE: ...". Throws UsageError.
TargetTable parse_targets_csv(std::istream& in, const std::string& source);
/// Opens `path` and parses it with parse_targets_csv; throws UsageError if it cannot be read.
TargetTable read_targets_file(const std::string& path);

/// A double with enough digits to read back the same value (%.17g).
std::string format_double(double value);
/// The human-readable report of one solve, one "name: value" line each.
std::string format_solve_text(const std::string& robot_name, uint64_t seed,
                              const SolveResult& result);
/// The report of one solve as one JSON object on one line, followed by a newline.
std::string format_solve_json(const std::string& robot_name, uint64_t seed,
                              const SolveResult& result);
/// The sweep output CSV: a header and one row per result; row i used seed + i.
/// Columns: index,x,y,z,seed,status,reached,error,episodes,actions,q0..q{n_joints-1}.
std::string format_sweep_csv(const std::vector<SolveResult>& results, uint64_t seed,
                             int n_joints);
/// One line: how many targets were reached, the mean error [mm] and the output path.
std::string format_sweep_summary(const std::vector<SolveResult>& results,
                                 const std::string& out_path);

/// Throws UsageError naming --out if `path` cannot be a new file (its folder is
/// missing or it is a folder). Called before a sweep starts, so it fails fast.
void check_output_path(const std::string& path);
/// Writes `content` to a temporary file beside `path`, then renames it to `path`,
/// so a failed write never leaves half a file. Throws std::runtime_error.
void write_file_atomically(const std::string& path, const std::string& content);

/// Runs a parsed Command::Solve or Command::Sweep, writing its report to `out`.
/// Help and Version print their text. Throws on bad input (see main()).
void run(const Options& options, std::ostream& out);

}  // namespace marl_ik::cli
