// The commands of `marl_ik`: solve one target, sweep a target file (cli.hpp: run).
// The command line is parsed in cli_args.cpp, the help in cli_help.cpp, the output
// written by cli_output.cpp.

#include "cli.hpp"

#include <filesystem>
#include <ostream>

#include "marl_ik/log.hpp"
#include "marl_ik/output_file.hpp"
#include "marl_ik/pose.hpp"
#include "marl_ik/targets_file.hpp"

namespace marl_ik::cli {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------
// Commands
// ---------------------------------------------------------------------------

namespace {

/// Sends the libraries' messages to `err` while it lives (--verbose).
class VerboseLog {
 public:
  VerboseLog(bool enabled, std::ostream& err) : enabled_(enabled) {
    if (enabled_) {
      previous_ = set_log_callback([&err](LogLevel level, const std::string& message) {
        err << "marl_ik: " << to_string(level) << ": " << message << "\n";
      });
    }
  }
  ~VerboseLog() {
    if (enabled_) set_log_callback(previous_);
  }

 private:
  bool enabled_;
  LogCallback previous_;
};

Eigen::VectorXd vector_of(const std::vector<double>& values) {
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

/// Every row must suit the robot (the core's Solver::check_target, and for poses its
/// task: an arm with frames); the message names the file and line. Returns the pose
/// rows as targets (empty for position rows).
std::vector<Target> check_rows_fit_robot(const TargetRows& rows, const Solver& solver) {
  if (rows.poses()) {
    std::vector<Target> targets = targets_of_rows(rows);
    for (std::size_t i = 0; i < targets.size(); ++i) {
      try {
        solver.task(solver.check_target(targets[i], "target"));
      } catch (const std::invalid_argument& e) {
        throw UsageError(rows.where(static_cast<Eigen::Index>(i)) + ": " + e.what());
      }
    }
    return targets;
  }
  for (Eigen::Index i = 0; i < rows.targets.rows(); ++i) {
    try {
      solver.check_target(rows.targets.row(i).transpose(), "target");
    } catch (const std::invalid_argument& e) {
      throw UsageError(rows.where(i) + ": " + e.what());
    }
  }
  return {};
}

void run_solve(const Options& o, std::ostream& out) {
  const Robot robot = parse_robot_spec(o.robot).build();
  const Solver solver(robot, make_config(robot, o.settings));
  const Eigen::VectorXd target = vector_of(o.target);
  SolveResult result;
  if (o.orientation.empty() && o.direction.empty()) {
    result = solver.solve(target, o.seed);
  } else {  // checked by parse_args: a unit quaternion or a direction, and a 3-D position
    Target t;
    t.position = target;
    if (!o.orientation.empty()) t.rotation = rotation_from_quaternion(vector_of(o.orientation), "--orientation");
    if (!o.direction.empty()) t.direction = check_direction(vector_of(o.direction), "--direction");
    result = solver.solve(t, o.seed);  // an arm without frames is refused by name
  }
  out << (o.json ? format_solve_json(robot.name(), o.seed, result, solver.config())
                 : format_solve_text(robot.name(), o.seed, result));
}

void run_sweep(const Options& o, std::ostream& out) {
  TargetFileReader reader(o.targets_path);
  check_out(o.out_path, o.targets_path);
  const Robot robot = parse_robot_spec(o.robot).build();
  const Solver solver(robot, make_config(robot, o.settings));
  TargetRows rows;
  // A file read twice: every row is checked before the first solve, so a bad last
  // line fails at once. A pipe is read once, each block checked before it is solved.
  std::error_code ec;
  const bool rereadable = fs::is_regular_file(o.targets_path, ec);
  if (rereadable) {
    TargetFileReader check(o.targets_path);
    while (check.next(kSweepBlock, rows)) check_rows_fit_robot(rows, solver);
  }
  OutputFile file(o.out_path, "--out", o.targets_path, "--targets");
  bool header = false;
  SweepSummary summary;
  while (reader.next(kSweepBlock, rows)) {
    if (!header) {  // the reader knows the columns once it has read a row
      file.write(sweep_csv_header(robot.n_joints(), rows.poses()));
      header = true;
    }
    const std::vector<Target> poses = rows.poses() ? targets_of_rows(rows) : std::vector<Target>{};
    if (!rereadable) check_rows_fit_robot(rows, solver);
    const uint64_t first_seed = o.seed + static_cast<uint64_t>(summary.targets);
    const std::vector<SolveResult> results = rows.poses() ? solver.solve_many(poses, first_seed, o.threads)
                                                          : solver.solve_many(rows.targets, first_seed, o.threads);
    std::string csv;
    for (std::size_t i = 0; i < results.size(); ++i) {
      const Eigen::Index row = static_cast<Eigen::Index>(i);
      csv += rows.poses() ? sweep_csv_row(summary.targets, first_seed + i, results[i],
                                          rows.targets.row(row).segment<4>(3).transpose())
                          : sweep_csv_row(summary.targets, first_seed + i, results[i]);
      summary.add(results[i]);
    }
    file.write(csv);
  }
  file.commit();
  out << summary.text(o.out_path);
}

}  // namespace

void run(const Options& options, std::ostream& out, std::ostream& err) {
  const VerboseLog log(options.verbose, err);
  switch (options.command) {
    case Command::Help: out << help_text(options.help_topic); return;
    case Command::Version: out << version_text() << "\n"; return;
    case Command::Solve: run_solve(options, out); return;
    case Command::Sweep: run_sweep(options, out); return;
  }
}

}  // namespace marl_ik::cli
