/// \file fuzz_cli.cpp
/// Fuzz target: the `marl_ik` executable's argument parsing (cpp/apps/cli.hpp),
/// the core's robot specs and its target-file reader (targets_file.hpp). Every
/// input goes through:
///
///  1. split at ASCII whitespace into argv tokens (argv[1..]) for parse_args;
///     usage_hint(args) always, as main() prints it with every error. When
///     parsing succeeds, what run() does before it opens a file or starts a
///     solve: help_text, parse_robot_spec, and for the robots that need no
///     file (planar, baxter) RobotSpec::build, make_config, the Solver
///     constructor (the config's validation, the tile coder), check_target on
///     --target, and the tile coder's feature count that every solve starts with;
///  2. as the content of a target file, read as text (CSV/TXT), JSON and NPY.
///
/// Documented errors: UsageError (a std::invalid_argument) from the parser;
/// std::invalid_argument and std::runtime_error from the core. Anything else
/// escaping, a crash, a hang, a sanitizer report, or a parsed table that
/// breaks parse_targets's contract (checked below) is a finding.
///
/// Caps of this harness (not of marl_ik): the robot and solver are built only
/// for planar arms of at most kMaxJoints joints and --tilings <= kMaxTilings, and learner_bytes()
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
#include "marl_ik/pose.hpp"
#include "marl_ik/robot_spec.hpp"
#include "marl_ik/solver.hpp"
#include "marl_ik/targets_file.hpp"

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
  try {
    const marl_ik::RobotSpec spec = marl_ik::parse_robot_spec(options.robot);
    if (spec.kind == "urdf" || spec.kind == "urdf_string") return;  // loading files is fuzz_urdf's
    if (spec.kind == "planar" && spec.n_joints > kMaxJoints) return;
    const marl_ik::Robot robot = spec.build();
    const marl_ik::SolverConfig config = cli::make_config(robot, options.settings);
    if (config.tilings > kMaxTilings) return;
    const marl_ik::Solver solver(robot, config);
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

/// The core's target-file reader on `text` as `format`: a table that breaks its contract is a finding.
void fuzz_targets(const std::string& text, marl_ik::TargetFormat format) {
  try {
    const marl_ik::TargetRows table = marl_ik::parse_targets(text, format, "<fuzz input>");
    const Eigen::Index rows = table.targets.rows();
    if (rows < 1) contract_broken("parse_targets: no rows returned without an error");
    const Eigen::Index cols = table.targets.cols();
    if (cols != 2 && cols != 3 && cols != marl_ik::kPoseColumns) contract_broken("parse_targets: not 2, 3 or 7 columns");
    if (static_cast<std::size_t>(rows) != table.lines.size()) contract_broken("parse_targets: lines.size() != rows");
    for (std::size_t i = 0; i < table.lines.size(); ++i) {
      if (table.lines[i] < (table.numbered_rows ? 0 : 1) ||
          (i > 0 && format != marl_ik::TargetFormat::Json && table.lines[i] <= table.lines[i - 1])) {
        contract_broken("parse_targets: line numbers not increasing");
      }
    }
    if (!table.targets.allFinite()) contract_broken("parse_targets: non-finite coordinate accepted");
    if (table.poses()) {
      for (Eigen::Index i = 0; i < rows; ++i) {
        const double norm = table.targets.row(i).tail<4>().norm();
        if (!(std::abs(norm - 1.0) <= marl_ik::kQuaternionNormTolerance)) {
          contract_broken("parse_targets: a quaternion that is not of unit norm accepted");
        }
      }
      try {
        (void)marl_ik::targets_of_rows(table);
      } catch (const std::invalid_argument&) {
        contract_broken("targets_of_rows: refused rows parse_targets accepted");
      }
    }
  } catch (const std::invalid_argument&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  fuzz_arguments(text);
  fuzz_targets(text, marl_ik::TargetFormat::Text);
  fuzz_targets(text, marl_ik::TargetFormat::Json);
  fuzz_targets(text, marl_ik::TargetFormat::Npy);
  return 0;
}
