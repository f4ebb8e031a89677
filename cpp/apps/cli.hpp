#pragma once
/// \file cli.hpp
/// The parts of the `marl_ik` command-line program that can be tested without
/// a terminal: argument parsing and the config from --set (cli_args.cpp), the help
/// (cli_help.cpp), the output formats and the --out file (cli_output.cpp), and the
/// commands (cli.cpp). The robot spec (robot_spec.hpp), the target files
/// (targets_file.hpp) and the result text (result_format.hpp) come from the core,
/// shared with Python. Every bad argument throws UsageError naming the flag;
/// bad files throw std::invalid_argument naming the file and line.

#include <cstdint>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

#include "marl_ik/config.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/robot_spec.hpp"
#include "marl_ik/solver.hpp"

namespace marl_ik::cli {

/// A bad command line. main() prints it and exits with code 2.
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// What the program was asked to do.
enum class Command {
  Help,     ///< print a help text (Options::help_topic says which)
  Version,  ///< print the version
  Solve,    ///< solve one target
  Sweep,    ///< solve every target of a file
};

/// One config field set on the command line: `--set field=text`, or a flag that
/// is an alias of it (--alpha A is --set alpha=A).
struct Setting {
  std::string field;  ///< a name of config_field_names() (or "lambda")
  std::string text;   ///< the value as set_config_field reads it
  std::string flag;   ///< how it was written, for messages: "--set alpha=2", "--alpha 2"
};

/// A parsed command line.
struct Options {
  Command command = Command::Help;
  Command help_topic = Command::Help;  ///< with Command::Help: Help (general), Solve or Sweep
  RobotArgs robot;                     ///< --robot, --base-link, --tip-link, --joints, --length, --lock
  std::vector<Setting> settings;       ///< --set and its aliases, in command-line order
  std::vector<double> target;          ///< solve: x y [z] [m], size 2 or 3
  std::vector<double> orientation;     ///< solve --orientation: a unit quaternion w x y z, size 4, or empty
  std::vector<double> direction;       ///< solve --direction: the tool axis's direction x y z, size 3, or empty
  uint64_t seed = 0;                   ///< seed of the solve (sweep: target i gets seed + i)
  int threads = 0;                     ///< sweep: worker threads, 0 = all cores (solve ignores it)
  bool json = false;                   ///< solve: print one JSON object
  bool verbose = false;                ///< print the libraries' warnings (URDF loading) on stderr
  std::string targets_path;            ///< sweep: input target file
  std::string out_path;                ///< sweep: output CSV
};

/// Parses the arguments after the program name (argv[1..argc)). Each setting is
/// checked against its field's own rule here. Throws UsageError naming the
/// unknown, repeated-badly or malformed flag.
Options parse_args(const std::vector<std::string>& args);

/// The help text for a topic: Command::Help (general), Command::Solve or Command::Sweep.
std::string help_text(Command topic);
/// One line telling the user where to find help, fitted to the command in args.
std::string usage_hint(const std::vector<std::string>& args);
/// "marl_ik <MARL_IK_VERSION>".
std::string version_text();

/// SolverConfig::for_robot(robot) with the settings applied in order, each
/// checking its own field's rule (set_config_field); the rules between fields are
/// left to the Solver, so the order of the settings never matters. Throws
/// UsageError naming the setting's flag.
SolverConfig make_config(const Robot& robot, const std::vector<Setting>& settings);

/// The report of one solve: "robot:" and "seed:" lines, then to_string(result).
std::string format_solve_text(const std::string& robot_name, uint64_t seed, const SolveResult& result);
/// The report of one solve as one JSON object on one line and a newline: "robot"
/// (its name), "seed", every field of to_json(result), then "config".
std::string format_solve_json(const std::string& robot_name, uint64_t seed, const SolveResult& result,
                              const SolverConfig& config);

/// The sweep CSV's header: index,x,y,z,seed,status,reached,error,episodes,actions,q0..q{n_joints-1};
/// for pose targets (`poses`) index,x,y,z,qw,qx,qy,qz,seed,status,reached,error,angle_error,episodes,...
std::string sweep_csv_header(int n_joints, bool poses = false);
/// The sweep CSV's row of target `index` (0-based), solved with `seed` (error [m], q [rad]).
std::string sweep_csv_row(long long index, uint64_t seed, const SolveResult& result);
/// The row of a pose target: its quaternion (w, x, y, z) as the file gave it after z, and
/// the result's angle_error [rad] after error (the header of sweep_csv_header(n, true)).
std::string sweep_csv_row(long long index, uint64_t seed, const SolveResult& result,
                          const Eigen::Vector4d& quaternion);

/// The counts behind the sweep's summary line, added to result by result.
struct SweepSummary {
  long long targets = 0;
  long long reached = 0;
  double error_sum = 0.0;  ///< [m]
  long long oriented = 0;  ///< results of pose or direction targets
  double angle_sum = 0.0;  ///< [rad], over the oriented results
  void add(const SolveResult& result);
  /// "reached R of N targets, mean error E mm, wrote PATH\n"; with oriented results
  /// "mean error E mm and A deg".
  std::string text(const std::string& out_path) const;
};

/// Checks the --out path before a sweep starts (OutputFile::check, output_file.hpp,
/// with `input` the --targets file): throws UsageError naming --out for a path that
/// cannot be written (empty, a directory, in a missing or read-only folder, the targets).
void check_out(const std::string& path, const std::string& input);

/// Targets per block of a sweep: read, solved and written before the next, so
/// memory does not grow with the number of targets.
constexpr std::size_t kSweepBlock = 512;

/// Runs a parsed Command::Solve or Command::Sweep, writing its report to `out`
/// (and, with --verbose, the libraries' warnings to `err`). Help and Version
/// print their text. Throws on bad input (see main()).
void run(const Options& options, std::ostream& out, std::ostream& err);

}  // namespace marl_ik::cli
