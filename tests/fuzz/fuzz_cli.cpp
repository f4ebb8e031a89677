/// \file fuzz_cli.cpp
/// Fuzz target: the `marl_ik` executable's argument and target-file parsing
/// (cpp/apps/cli.hpp). Every input goes through both parsers:
///
///  1. split at ASCII whitespace into argv tokens (argv[1..]) for parse_args;
///     usage_hint(args) always, as main() prints it with every error. When
///     parsing succeeds, what run() does before it opens a file or starts a
///     solve: help_text, robot_kind and make_config, and for the robots that
///     need no file (planar, baxter) make_robot, the Solver constructor (the
///     config's validation, the tile coder), check_target on --target, and the
///     tile coder's feature count that every solve starts with;
///  2. as the text of a targets CSV file for parse_targets_csv.
///
/// Documented errors: UsageError (a std::invalid_argument) from both parsers;
/// std::invalid_argument and std::runtime_error from the core. Anything else
/// escaping, a crash, a hang, a sanitizer report, or a parsed table that
/// breaks parse_targets_csv's contract (checked below) is a finding.
///
/// Caps of this harness (not of marl_ik): the robot and solver are built only
/// for --joints <= kMaxJoints and --tilings <= kMaxTilings, and learner_bytes()
/// (which allocates one agent) only for at most kMaxFeatures features. marl_ik
/// accepts any int there and then allocates in proportion (docs/reliability.md,
/// "Findings"); without the caps every fuzz run would end in out-of-memory.
///
/// Built with libFuzzer (.ci/fuzz.sh) and with replay_main.cpp as a plain
/// program replaying the corpus and regression files in ctest.

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "marl_ik/solver.hpp"

namespace {

namespace cli = marl_ik::cli;

constexpr int kMaxJoints = 64;
constexpr int kMaxTilings = 1 << 22;  // enough to overflow an int feature count, ~100 MB of offsets
constexpr long long kMaxFeatures = 1 << 20;

[[noreturn]] void contract_broken(const char* what) {
  std::fprintf(stderr, "fuzz_cli: contract broken: %s\n", what);
  std::abort();
}

std::vector<std::string> split_tokens(const std::string& text) {
  std::vector<std::string> tokens;
  std::string token;
  for (const char c : text) {
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f') {
      if (!token.empty()) tokens.push_back(token);
      token.clear();
    } else {
      token += c;
    }
  }
  if (!token.empty()) tokens.push_back(token);
  return tokens;
}

/// What run() does with parsed options before any file or solve, for robots without a file.
void prepare_solve(const cli::Options& options) {
  const cli::RobotKind kind = cli::robot_kind(options.robot.robot);  // parse_args accepted it
  const marl_ik::SolverConfig config = cli::make_config(options.robot, options.overrides);
  if (kind == cli::RobotKind::Urdf) return;
  if (options.robot.joints.value_or(6) > kMaxJoints || config.tilings > kMaxTilings) return;
  try {
    const marl_ik::Solver solver(cli::make_robot(options.robot), config);
    if (options.command == cli::Command::Solve) {
      (void)solver.check_target(Eigen::Map<const Eigen::VectorXd>(
          options.target.data(), static_cast<Eigen::Index>(options.target.size())),
          "target");
    }
    const marl_ik::TileCoder& coder = solver.tile_coder();
    // Solver::solve's first step (its Workspace). Documented as tilings() *
    // tiles_per_tiling(); checked in 64 bits so that an overflow shows without UBSan too.
    const volatile auto features = coder.n_features();
    const long long expected = static_cast<long long>(coder.tilings()) * coder.tiles_per_tiling();
    if (static_cast<long long>(features) != expected) {
      contract_broken("TileCoder::n_features() != tilings() * tiles_per_tiling() (int overflow?)");
    }
    if (expected <= kMaxFeatures) {
      (void)solver.learner_bytes();
    }
  } catch (const std::invalid_argument&) {
  } catch (const std::runtime_error&) {
  }
}

void fuzz_arguments(const std::string& text) {
  const std::vector<std::string> args = split_tokens(text);
  (void)cli::usage_hint(args);
  try {
    const cli::Options options = cli::parse_args(args);
    switch (options.command) {
      case cli::Command::Help: (void)cli::help_text(options.help_topic); break;
      case cli::Command::Version: (void)cli::version_text(); break;
      case cli::Command::Solve:
      case cli::Command::Sweep: prepare_solve(options); break;
    }
  } catch (const cli::UsageError&) {
  }
}

void fuzz_targets_csv(const std::string& text) {
  std::istringstream in(text);
  try {
    const cli::TargetTable table = cli::parse_targets_csv(in, "<fuzz input>");
    const Eigen::Index rows = table.targets.rows();
    if (rows < 1) contract_broken("parse_targets_csv: no rows returned without an error");
    if (table.targets.cols() != 2 && table.targets.cols() != 3) {
      contract_broken("parse_targets_csv: not 2 or 3 columns");
    }
    if (static_cast<std::size_t>(rows) != table.lines.size()) {
      contract_broken("parse_targets_csv: lines.size() != rows");
    }
    for (std::size_t i = 0; i < table.lines.size(); ++i) {
      if (table.lines[i] < 2 || (i > 0 && table.lines[i] <= table.lines[i - 1])) {
        contract_broken("parse_targets_csv: line numbers not increasing from 2");
      }
    }
    if (!table.targets.allFinite()) contract_broken("parse_targets_csv: non-finite coordinate accepted");
  } catch (const cli::UsageError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  fuzz_arguments(text);
  fuzz_targets_csv(text);
  return 0;
}
