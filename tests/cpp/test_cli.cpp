// Tests of the marl_ik command-line pieces in cpp/apps/cli.hpp: argument
// parsing, target CSV parsing and output formatting.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"

namespace cli = marl_ik::cli;
using cli::Command;
using cli::Options;
using cli::UsageError;

namespace {

/// The message of the UsageError that parse_args throws for `args` (fails if none).
std::string parse_error(const std::vector<std::string>& args) {
  try {
    cli::parse_args(args);
  } catch (const UsageError& e) {
    return e.what();
  }
  ADD_FAILURE() << "parse_args did not throw UsageError";
  return "";
}

/// The message of the UsageError that parse_targets_csv throws for `text`.
std::string csv_error(const std::string& text) {
  std::istringstream in(text);
  try {
    cli::parse_targets_csv(in, "targets.csv");
  } catch (const UsageError& e) {
    return e.what();
  }
  ADD_FAILURE() << "parse_targets_csv did not throw UsageError";
  return "";
}

cli::TargetTable parse_csv(const std::string& text) {
  std::istringstream in(text);
  return cli::parse_targets_csv(in, "targets.csv");
}

/// A small, fast planar solve result.
marl_ik::SolveResult quick_planar_result() {
  marl_ik::SolverConfig config = marl_ik::SolverConfig::paper_planar();
  config.episodes = 5;
  const marl_ik::Solver solver(marl_ik::Robot::planar(3, 1.0), config);
  return solver.solve(Eigen::Vector2d(0.5, 0.3), 7);
}

}  // namespace

// --- commands, help and version ---

TEST(CliParse, HelpAndVersionNeedNoOtherArguments) {
  EXPECT_EQ(cli::parse_args({"--help"}).command, Command::Help);
  EXPECT_EQ(cli::parse_args({"-h"}).help_topic, Command::Help);
  EXPECT_EQ(cli::parse_args({"--version"}).command, Command::Version);
}

TEST(CliParse, HelpAfterACommandSelectsThatCommandsHelp) {
  const Options o = cli::parse_args({"solve", "--robot", "nonsense", "--help"});
  EXPECT_EQ(o.command, Command::Help);
  EXPECT_EQ(o.help_topic, Command::Solve);
  EXPECT_EQ(cli::parse_args({"sweep", "-h"}).help_topic, Command::Sweep);
}

TEST(CliParse, HelpTextsMentionTheirFlags) {
  EXPECT_NE(cli::help_text(Command::Help).find("--version"), std::string::npos);
  EXPECT_NE(cli::help_text(Command::Solve).find("--json"), std::string::npos);
  EXPECT_NE(cli::help_text(Command::Sweep).find("--targets"), std::string::npos);
  EXPECT_NE(cli::help_text(Command::Solve).find("RangeMode::Estimate"), std::string::npos);
}

TEST(CliParse, VersionTextIsTheCoreVersion) {
  EXPECT_EQ(cli::version_text(), std::string("marl_ik ") + MARL_IK_VERSION);
}

TEST(CliParse, MissingOrUnknownCommandIsAnError) {
  EXPECT_NE(parse_error({}).find("no command"), std::string::npos);
  EXPECT_NE(parse_error({"solv"}).find("unknown command 'solv'"), std::string::npos);
  EXPECT_NE(parse_error({"--robot", "planar"}).find("unknown flag '--robot'"), std::string::npos);
}

// --- solve ---

TEST(CliParse, SolveWithDefaults) {
  const Options o = cli::parse_args({"solve", "--robot", "planar", "--target", "0.5", "0.3"});
  EXPECT_EQ(o.command, Command::Solve);
  EXPECT_EQ(o.robot.robot, "planar");
  EXPECT_EQ(o.target, (std::vector<double>{0.5, 0.3}));
  EXPECT_EQ(o.seed, 0u);
  EXPECT_FALSE(o.json);
  EXPECT_FALSE(o.overrides.episodes.has_value());
}

TEST(CliParse, SolveTargetTakesThreeNumbersIncludingNegativeOnes) {
  const Options o = cli::parse_args(
      {"solve", "--robot", "baxter", "--target", "-0.6", "0.5", "-2e-1", "--seed", "42", "--json"});
  EXPECT_EQ(o.target, (std::vector<double>{-0.6, 0.5, -0.2}));
  EXPECT_EQ(o.seed, 42u);
  EXPECT_TRUE(o.json);
}

TEST(CliParse, SeedTakesTheFullUnsigned64BitRange) {
  const Options o = cli::parse_args(
      {"solve", "--robot", "planar", "--target", "1", "0", "--seed", "18446744073709551615"});
  EXPECT_EQ(o.seed, 18446744073709551615ull);
}

TEST(CliParse, TargetNeedsTwoOrThreeNumbers) {
  EXPECT_NE(parse_error({"solve", "--robot", "planar", "--target", "0.5"}).find("--target needs 2 or 3 numbers"),
            std::string::npos);
  EXPECT_NE(parse_error({"solve", "--robot", "planar", "--target", "0.5", "--json"}).find("got 1"),
            std::string::npos);
  EXPECT_NE(parse_error({"solve", "--robot", "baxter", "--target", "1", "2", "3", "4"}).find("at most 3"),
            std::string::npos);
  EXPECT_EQ(parse_error({"solve", "--robot", "planar", "--target", "0.5", "0.3x"}),
            "--target expects a number, got '0.3x'");
}

TEST(CliParse, SolveWithoutTargetOrRobotIsAnError) {
  EXPECT_EQ(parse_error({"solve", "--robot", "planar"}), "missing --target X Y [Z]");
  EXPECT_EQ(parse_error({"solve", "--target", "1", "0"}), "missing --robot planar|baxter|PATH.urdf");
}

// --- robots ---

TEST(CliParse, PlanarTakesJointsAndLength) {
  const Options o = cli::parse_args(
      {"solve", "--robot", "planar", "--joints", "4", "--length", "2.5", "--target", "1", "1"});
  EXPECT_EQ(o.robot.joints, 4);
  EXPECT_EQ(o.robot.length, 2.5);
}

TEST(CliParse, JointsAndLengthAreOnlyForPlanar) {
  EXPECT_EQ(parse_error({"solve", "--robot", "baxter", "--joints", "4", "--target", "1", "1", "1"}),
            "--joints applies only to --robot planar");
  EXPECT_EQ(parse_error({"solve", "--robot", "baxter", "--length", "1", "--target", "1", "1", "1"}),
            "--length applies only to --robot planar");
}

TEST(CliParse, UrdfRobotNeedsBaseAndTip) {
  const Options o = cli::parse_args({"solve", "--robot", "arm.urdf", "--base", "b", "--tip", "t",
                                     "--lock", "j1", "--lock", "j2", "--target", "1", "1", "1"});
  EXPECT_EQ(o.robot.base, "b");
  EXPECT_EQ(o.robot.tip, "t");
  EXPECT_EQ(o.robot.locked, (std::vector<std::string>{"j1", "j2"}));
  EXPECT_EQ(parse_error({"solve", "--robot", "arm.urdf", "--tip", "t", "--target", "1", "1", "1"}),
            "--robot arm.urdf needs --base LINK");
  EXPECT_EQ(parse_error({"solve", "--robot", "arm.urdf", "--base", "b", "--target", "1", "1", "1"}),
            "--robot arm.urdf needs --tip LINK");
  EXPECT_EQ(parse_error({"solve", "--robot", "planar", "--base", "b", "--target", "1", "1"}),
            "--base applies only to --robot PATH.urdf");
}

TEST(CliParse, UnknownRobotIsAnError) {
  EXPECT_NE(parse_error({"solve", "--robot", "puma", "--target", "1", "1", "1"}).find("got 'puma'"),
            std::string::npos);
  EXPECT_THROW(cli::robot_kind(".urdf"), UsageError);
  EXPECT_EQ(cli::robot_kind("models/arm.urdf"), cli::RobotKind::Urdf);
}

// --- config overrides ---

TEST(CliParse, ConfigOverridesAreParsed) {
  const Options o = cli::parse_args(
      {"solve", "--robot", "planar", "--target", "0.5", "0.3", "--episodes", "50", "--steps", "80",
       "--tilings", "8", "--alpha", "0.2", "--epsilon", "0.05", "--lambda", "0.8", "--gamma", "0.99",
       "--radius", "0.01", "--traces", "accumulating", "--no-reward-guided", "--threads", "2"});
  EXPECT_EQ(o.overrides.episodes, 50);
  EXPECT_EQ(o.overrides.steps, 80);
  EXPECT_EQ(o.overrides.tilings, 8);
  EXPECT_EQ(o.overrides.alpha, 0.2);
  EXPECT_EQ(o.overrides.epsilon, 0.05);
  EXPECT_EQ(o.overrides.lambda, 0.8);
  EXPECT_EQ(o.overrides.gamma, 0.99);
  EXPECT_EQ(o.overrides.radius, 0.01);
  EXPECT_EQ(o.overrides.trace_mode, marl_ik::TraceMode::Accumulating);
  EXPECT_TRUE(o.overrides.no_reward_guided);
  EXPECT_EQ(o.threads, 2);
}

TEST(CliParse, NumbersMustParseFully) {
  const std::vector<std::string> base{"solve", "--robot", "planar", "--target", "0.5", "0.3"};
  auto with = [&](const std::string& flag, const std::string& value) {
    std::vector<std::string> args = base;
    args.push_back(flag);
    args.push_back(value);
    return parse_error(args);
  };
  EXPECT_EQ(with("--alpha", "1.5x"), "--alpha expects a number, got '1.5x'");
  EXPECT_EQ(with("--radius", ""), "--radius expects a number, got ''");
  EXPECT_EQ(with("--episodes", "1.5"), "--episodes expects an integer, got '1.5'");
  EXPECT_EQ(with("--steps", "ten"), "--steps expects an integer, got 'ten'");
  EXPECT_EQ(with("--tilings", "99999999999"), "--tilings is out of range, got '99999999999'");
  EXPECT_EQ(with("--seed", "-1"), "--seed expects a non-negative integer, got '-1'");
  EXPECT_EQ(with("--seed", "1e3"), "--seed expects a non-negative integer, got '1e3'");
  EXPECT_EQ(with("--threads", "-2"), "--threads expects a non-negative integer, got '-2'");
  EXPECT_EQ(with("--traces", "dutch"), "--traces must be 'accumulating' or 'replacing', got 'dutch'");
}

TEST(CliParse, MissingValuesAreErrors) {
  EXPECT_EQ(parse_error({"solve", "--robot", "planar", "--target", "1", "0", "--episodes"}),
            "missing value for --episodes N");
  EXPECT_EQ(parse_error({"solve", "--robot", "--target", "1", "0"}),
            "missing value for --robot planar|baxter|PATH.urdf");
  EXPECT_EQ(parse_error({"sweep", "--robot", "planar", "--targets", "in.csv", "--out"}),
            "missing value for --out FILE.csv");
}

TEST(CliParse, UnknownFlagsAreErrorsNamingTheFlag) {
  const std::vector<std::string> solve{"solve", "--robot", "planar", "--target", "1", "0"};
  auto with = [&](const std::string& extra) {
    std::vector<std::string> args = solve;
    args.push_back(extra);
    return parse_error(args);
  };
  EXPECT_EQ(with("--episode"), "unknown flag '--episode' for 'solve'");
  EXPECT_EQ(with("-x"), "unknown flag '-x' for 'solve'");
  EXPECT_EQ(with("--episodes=5"), "unknown flag '--episodes=5'; write '--episodes 5' instead");
  EXPECT_EQ(with("--targets"), "--targets is a flag of 'sweep', not of 'solve'");
  EXPECT_EQ(parse_error({"solve", "stray", "--robot", "planar", "--target", "1", "0"}),
            "unexpected argument 'stray' for 'solve'");
  // After two target numbers a non-flag is read as Z, and must be a number.
  EXPECT_EQ(with("stray"), "--target expects a number, got 'stray'");
  EXPECT_EQ(parse_error({"sweep", "--robot", "planar", "--targets", "a.csv", "--out", "b.csv", "--json"}),
            "--json is a flag of 'solve', not of 'sweep'");
}

TEST(CliConfig, PresetsFollowTheRobot) {
  cli::RobotOptions planar;
  planar.robot = "planar";
  planar.length = 2.0;
  const marl_ik::SolverConfig p = cli::make_config(planar, {});
  EXPECT_EQ(p.tiles, marl_ik::SolverConfig::paper_planar().tiles);
  EXPECT_EQ(p.r_max, 2.0);

  cli::RobotOptions urdf;
  urdf.robot = "arm.urdf";
  const marl_ik::SolverConfig u = cli::make_config(urdf, {});
  EXPECT_EQ(u.ranges, marl_ik::RangeMode::Estimate);
  EXPECT_EQ(u.actions, marl_ik::SolverConfig::paper_baxter().actions);
}

TEST(CliConfig, OverridesReplacePresetValues) {
  cli::RobotOptions baxter;
  baxter.robot = "baxter";
  cli::ConfigOverrides o;
  o.episodes = 7;
  o.radius = 0.02;
  o.trace_mode = marl_ik::TraceMode::Accumulating;
  o.no_reward_guided = true;
  const marl_ik::SolverConfig c = cli::make_config(baxter, o);
  EXPECT_EQ(c.episodes, 7);
  EXPECT_EQ(c.target_radius, 0.02);
  EXPECT_EQ(c.trace_mode, marl_ik::TraceMode::Accumulating);
  EXPECT_FALSE(c.reward_guided);
  EXPECT_EQ(c.steps, marl_ik::SolverConfig::paper_baxter().steps);
}

TEST(CliConfig, OutOfRangeValuesAreLeftToTheCoresValidation) {
  cli::RobotOptions planar;
  planar.robot = "planar";
  cli::ConfigOverrides o;
  o.alpha = 1.5;
  const marl_ik::SolverConfig c = cli::make_config(planar, o);  // no throw here
  try {
    marl_ik::Solver(cli::make_robot(planar), c);
    FAIL() << "the Solver accepted alpha = 1.5";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("alpha"), std::string::npos) << e.what();
  }
}

TEST(CliRobot, LockAddsToTheRobotsOwnLocks) {
  cli::RobotOptions baxter;
  baxter.robot = "baxter";
  baxter.locked = {"left_e0"};
  const marl_ik::Robot robot = cli::make_robot(baxter);
  EXPECT_EQ(robot.n_active(), robot.n_joints() - 2);  // left_w2 and left_e0
}

TEST(CliRobot, MissingUrdfFileIsARuntimeError) {
  cli::RobotOptions urdf;
  urdf.robot = "/nonexistent/arm.urdf";
  urdf.base = "base";
  urdf.tip = "tip";
  EXPECT_THROW(cli::make_robot(urdf), std::runtime_error);
}

// --- sweep and the targets CSV ---

TEST(CliParse, SweepNeedsTargetsAndOut) {
  const Options o = cli::parse_args(
      {"sweep", "--robot", "planar", "--targets", "in.csv", "--out", "out.csv", "--threads", "0"});
  EXPECT_EQ(o.command, Command::Sweep);
  EXPECT_EQ(o.targets_path, "in.csv");
  EXPECT_EQ(o.out_path, "out.csv");
  EXPECT_EQ(parse_error({"sweep", "--robot", "planar", "--out", "o.csv"}), "missing --targets FILE.csv");
  EXPECT_EQ(parse_error({"sweep", "--robot", "planar", "--targets", "i.csv"}), "missing --out FILE.csv");
}

TEST(CliCsv, ParsesTwoAndThreeColumnFiles) {
  const cli::TargetTable xy = parse_csv("x,y\n0.5,0.3\n-0.2,0.4\n");
  ASSERT_EQ(xy.targets.rows(), 2);
  ASSERT_EQ(xy.targets.cols(), 2);
  EXPECT_EQ(xy.targets(1, 0), -0.2);
  EXPECT_EQ(xy.lines, (std::vector<int>{2, 3}));

  const cli::TargetTable xyz = parse_csv(" X , Y , Z \r\n0.6, 0.5 ,0.2\r\n");
  ASSERT_EQ(xyz.targets.cols(), 3);
  EXPECT_EQ(xyz.targets(0, 2), 0.2);
}

TEST(CliCsv, SkipsBlankAndCommentLinesAndIgnoresALeadingIdColumn) {
  const cli::TargetTable t = parse_csv("# targets for a test\n\nid,x,y\n# first\na,1,2\n\n  \nb,3,4\n");
  ASSERT_EQ(t.targets.rows(), 2);
  EXPECT_EQ(t.targets(1, 1), 4.0);
  EXPECT_EQ(t.lines, (std::vector<int>{5, 8}));
}

TEST(CliCsv, SkipsAByteOrderMark) {
  EXPECT_EQ(parse_csv("\xEF\xBB\xBFx,y\n1,2\n").targets.rows(), 1);
}

TEST(CliCsv, BadNumberNamesFileLineAndColumn) {
  EXPECT_EQ(csv_error("x,y,z\n1,2,3\n\n1,abc,3\n"), "targets.csv:4: column 'y': 'abc' is not a number");
  EXPECT_EQ(csv_error("x,y\n1.5x,2\n"), "targets.csv:2: column 'x': '1.5x' is not a number");
  EXPECT_EQ(csv_error("x,y\n1,nan\n"), "targets.csv:2: column 'y': 'nan' is not a finite number");
  EXPECT_EQ(csv_error("x,y\n1,\n"), "targets.csv:2: column 'y' is empty");
}

TEST(CliCsv, WrongColumnCountNamesTheLine) {
  EXPECT_EQ(csv_error("x,y\n1,2\n1,2,3\n"), "targets.csv:3: expected 2 columns (x,y), got 3");
  EXPECT_EQ(csv_error("id,x,y,z\n1,2,3\n"), "targets.csv:2: expected 4 columns (id,x,y,z), got 3");
}

TEST(CliCsv, BadHeaderIsAnError) {
  EXPECT_NE(csv_error("x,y,z,w\n1,2,3,4\n").find("targets.csv:1: the header must be x,y or x,y,z"),
            std::string::npos);
  EXPECT_NE(csv_error("\n# c\n1,2\n").find("targets.csv:3: the header must be"), std::string::npos);
  EXPECT_NE(csv_error("y,x\n1,2\n").find("got 'y,x'"), std::string::npos);
}

TEST(CliCsv, FileWithoutTargetsIsAnError) {
  EXPECT_EQ(csv_error(""), "targets.csv: no header line; expected x,y or x,y,z");
  EXPECT_EQ(csv_error("# only comments\n\n"), "targets.csv: no header line; expected x,y or x,y,z");
  EXPECT_EQ(csv_error("x,y\n# nothing\n"), "targets.csv: no targets after the header");
}

TEST(CliCsv, MissingFileIsAUsageErrorNamingIt) {
  try {
    cli::read_targets_file("/nonexistent/targets.csv");
    FAIL() << "no error for a missing file";
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()), "--targets file not found: '/nonexistent/targets.csv'");
  }
}

// --- output ---

TEST(CliOutput, DoublesRoundTrip) {
  for (const double v : {0.1, 1.0 / 3.0, -2.5e-17, 123456789.123456789}) {
    EXPECT_EQ(std::stod(cli::format_double(v)), v);
  }
}

TEST(CliOutput, SolveJsonHasEveryField) {
  const marl_ik::SolveResult r = quick_planar_result();
  const std::string json = cli::format_solve_json("planar-3", 7, r);
  for (const char* key : {"\"robot\":\"planar-3\"", "\"target\":[0.5,", "\"seed\":7", "\"status\":\"",
                          "\"reached\":", "\"error\":", "\"q\":[", "\"position\":[", "\"episodes\":",
                          "\"actions\":", "\"fk_evaluations\":"}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << " not in " << json;
  }
  EXPECT_EQ(json.front(), '{');
  EXPECT_EQ(json.substr(json.size() - 2), "}\n");
  EXPECT_NE(json.find("\"status\":\"" + marl_ik::to_string(r.status) + "\""), std::string::npos);
}

TEST(CliOutput, SolveJsonEscapesTheRobotName) {
  const std::string json = cli::format_solve_json("arm \"x\"\\y", 0, quick_planar_result());
  EXPECT_NE(json.find("\"robot\":\"arm \\\"x\\\"\\\\y\""), std::string::npos) << json;
}

TEST(CliOutput, SolveTextReportsErrorInMillimetres) {
  const marl_ik::SolveResult r = quick_planar_result();
  const std::string text = cli::format_solve_text("planar-3", 7, r);
  EXPECT_NE(text.find("status:         " + marl_ik::to_string(r.status) + "\n"), std::string::npos);
  EXPECT_NE(text.find(" mm\n"), std::string::npos);
  EXPECT_NE(text.find("[rad]"), std::string::npos);
}

TEST(CliOutput, SweepCsvHasOneRowPerTargetAndOneColumnPerJoint) {
  const marl_ik::SolveResult r = quick_planar_result();
  const std::string csv = cli::format_sweep_csv({r, r}, 10, 3);
  std::istringstream in(csv);
  std::string header, row0, row1, extra;
  std::getline(in, header);
  std::getline(in, row0);
  std::getline(in, row1);
  EXPECT_FALSE(std::getline(in, extra));
  EXPECT_EQ(header, "index,x,y,z,seed,status,reached,error,episodes,actions,q0,q1,q2");
  EXPECT_EQ(row0.rfind("0,0.5,", 0), 0u) << row0;
  EXPECT_NE(row1.find(",11," + marl_ik::to_string(r.status) + ","), std::string::npos) << row1;
}

TEST(CliOutput, SweepSummaryCountsReachedTargets) {
  marl_ik::SolveResult hit, miss;
  hit.reached = true;
  hit.error = 0.002;
  miss.error = 0.004;
  EXPECT_EQ(cli::format_sweep_summary({hit, miss}, "out.csv"),
            "reached 1 of 2 targets, mean error 3.000 mm, wrote out.csv\n");
}

// --- files ---

TEST(CliFiles, OutputPathMustBeInAnExistingFolder) {
  EXPECT_THROW(cli::check_output_path("/nonexistent-folder/out.csv"), UsageError);
  EXPECT_THROW(cli::check_output_path(std::filesystem::temp_directory_path().string()), UsageError);
  EXPECT_NO_THROW(cli::check_output_path("out.csv"));
}

TEST(CliFiles, AtomicWriteReplacesTheFileAndLeavesNoTemporary) {
  const std::filesystem::path folder = std::filesystem::temp_directory_path() / "marl_ik_test_cli_atomic";
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  const std::string path = (folder / "out.csv").string();
  cli::write_file_atomically(path, "old\n");
  cli::write_file_atomically(path, "new\n");
  std::ifstream in(path);
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(content, "new\n");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(folder), std::filesystem::directory_iterator()), 1);
  std::filesystem::remove_all(folder);
}

// --- run ---

TEST(CliRun, SolveRunsAndPrintsJson) {
  const Options o = cli::parse_args(
      {"solve", "--robot", "planar", "--joints", "3", "--target", "0.5", "0.3", "--episodes", "5", "--json"});
  std::ostringstream out;
  cli::run(o, out);
  EXPECT_EQ(out.str().rfind("{\"robot\":\"planar-3\"", 0), 0u) << out.str();
}

TEST(CliRun, TargetSizeErrorComesFromTheCore) {
  const Options o = cli::parse_args({"solve", "--robot", "baxter", "--target", "0.5", "0.3"});
  std::ostringstream out;
  try {
    cli::run(o, out);
    FAIL() << "a 2-number target was accepted for baxter";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("target"), std::string::npos) << e.what();
  }
}
