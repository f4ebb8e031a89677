// The commands of `marl_ik`: solve one target, sweep a target file (cli.hpp: run).
// The command line is parsed in cli_args.cpp, the help in cli_help.cpp, the output
// written by cli_output.cpp.

#include "cli.hpp"

#include <filesystem>
#include <ostream>

#include "marl_ik/log.hpp"
#include "marl_ik/output_file.hpp"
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

/// Every row must suit the robot (the core's Solver::check_target); the message names the file and line.
void check_rows_fit_robot(const TargetRows& rows, const Solver& solver) {
  for (Eigen::Index i = 0; i < rows.targets.rows(); ++i) {
    try {
      solver.check_target(rows.targets.row(i).transpose(), "target");
    } catch (const std::invalid_argument& e) {
      throw UsageError(rows.where(i) + ": " + e.what());
    }
  }
}

void run_solve(const Options& o, std::ostream& out) {
  const Robot robot = parse_robot_spec(o.robot).build();
  const Solver solver(robot, make_config(robot, o.settings));
  const Eigen::VectorXd target =
      Eigen::Map<const Eigen::VectorXd>(o.target.data(), static_cast<Eigen::Index>(o.target.size()));
  const SolveResult result = solver.solve(target, o.seed);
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
  file.write(sweep_csv_header(robot.n_joints()));
  SweepSummary summary;
  while (reader.next(kSweepBlock, rows)) {
    if (!rereadable) check_rows_fit_robot(rows, solver);
    const uint64_t first_seed = o.seed + static_cast<uint64_t>(summary.targets);
    const std::vector<SolveResult> results = solver.solve_many(rows.targets, first_seed, o.threads);
    std::string csv;
    for (std::size_t i = 0; i < results.size(); ++i) {
      csv += sweep_csv_row(summary.targets, first_seed + i, results[i]);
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
