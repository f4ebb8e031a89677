// Tests of the marl_ik command-line pieces in cpp/apps/cli.hpp: argument
// parsing, the config from --set, the output formats, the --out file and runs.
// The robot spec, target files and result text are the core's (test_io.cpp).

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <future>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "marl_ik/output_file.hpp"
#include "marl_ik/pose.hpp"
#include "marl_ik/result_format.hpp"
#include "marl_ik/robot_spec.hpp"
#include "test_helpers.hpp"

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

/// The message of the std::invalid_argument that `f` throws (fails if none).
template <typename F>
std::string error_of(F&& f) {
  return marl_ik::testing::error_message<std::invalid_argument>(std::forward<F>(f));
}

/// The parse error of a planar solve with one more flag and its value.
std::string solve_error_with(const std::string& flag, const std::string& value) {
  return parse_error({"solve", "--robot", "planar", "--target", "0.5", "0.3", flag, value});
}

/// A fresh, empty folder under the temporary directory.
std::filesystem::path fresh_folder(const std::string& name) {
  const std::filesystem::path folder = std::filesystem::temp_directory_path() / ("marl_ik_test_cli_" + name);
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  return folder;
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_file(const std::filesystem::path& path, const std::string& text) { std::ofstream(path) << text; }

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
  EXPECT_NE(cli::help_text(Command::Solve).find("SolverConfig::for_robot"), std::string::npos);
  EXPECT_NE(cli::help_text(Command::Sweep).find("--set KEY=VALUE"), std::string::npos);
  EXPECT_NE(cli::help_text(Command::Sweep).find("planar[:N[:LENGTH]]"), std::string::npos);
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
  EXPECT_TRUE(o.settings.empty());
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
  EXPECT_EQ(parse_error({"solve", "--target", "1", "0"}),
            "missing --robot ROBOT (planar[:N[:LENGTH]], baxter or a URDF file)");
}

TEST(CliParse, OrientationIsAUnitQuaternionAndDirectionANonZeroVector) {
  const std::vector<std::string> solve = {"solve", "--robot", "baxter", "--target", "0.6", "0.2", "0.1"};
  auto with = [&](std::vector<std::string> more) {
    std::vector<std::string> args = solve;
    args.insert(args.end(), more.begin(), more.end());
    return args;
  };
  const Options pose = cli::parse_args(with({"--orientation", "0.7071", "0", "-0.7071", "0"}));
  EXPECT_EQ(pose.orientation, (std::vector<double>{0.7071, 0, -0.7071, 0}));
  EXPECT_TRUE(pose.direction.empty());
  EXPECT_EQ(cli::parse_args(with({"--direction", "0", "0", "-2", "--json"})).direction,
            (std::vector<double>{0, 0, -2}));
  EXPECT_EQ(parse_error(with({"--orientation", "1", "0", "0"})), "--orientation needs 4 numbers (QW QX QY QZ), got 3");
  EXPECT_EQ(parse_error(with({"--orientation", "1", "0", "0", "0", "0"})),
            "--orientation needs 4 numbers (QW QX QY QZ), got more");
  EXPECT_EQ(parse_error(with({"--orientation", "1", "1", "0", "0"})),
            "--orientation (w, x, y, z) must be a unit quaternion: its norm is 1.4142135623730951, more than "
            "kQuaternionNormTolerance = 0.001 from 1");
  EXPECT_EQ(parse_error(with({"--orientation", "1", "0", "0", "x"})), "--orientation expects a number, got 'x'");
  EXPECT_EQ(parse_error(with({"--direction", "0", "0", "0"})),
            "--direction must be a direction, got a vector of length 0");
  EXPECT_EQ(parse_error(with({"--direction", "0", "0", "1", "--orientation", "1", "0", "0", "0"})),
            "--orientation and --direction exclude each other: a target has a full orientation or a tool direction");
  EXPECT_EQ(parse_error({"solve", "--robot", "planar", "--target", "0.5", "0.3", "--orientation", "1", "0", "0", "0"}),
            "--orientation needs a 3-D --target X Y Z");
  EXPECT_EQ(parse_error({"sweep", "--robot", "baxter", "--targets", "t.csv", "--out", "o.csv", "--direction", "0",
                         "0", "1"}),
            "--direction is a flag of 'solve', not of 'sweep'");
}

// --- robots: the flags are collected here, the core's robot spec reads them ---

TEST(CliParse, RobotFlagsAndTheirOldSpellingsAreCollected) {
  const Options o = cli::parse_args({"solve", "--robot", "arm.urdf", "--base", "b", "--tip-link", "t", "--lock",
                                     "j1", "--lock", "j2", "--target", "1", "1", "1"});
  EXPECT_EQ(o.robot.base_link, "b");
  EXPECT_EQ(o.robot.tip_link, "t");
  EXPECT_EQ(o.robot.locked, (std::vector<std::string>{"j1", "j2"}));
  const Options p = cli::parse_args(
      {"solve", "--robot", "planar", "--joints", "4", "--length", "2.5", "--target", "1", "1"});
  EXPECT_EQ(p.robot.n_joints, 4);
  EXPECT_EQ(p.robot.length, 2.5);
}

TEST(CliRun, RobotErrorsComeFromTheCoresSpecParser) {
  auto run_error = [](const std::vector<std::string>& args) {
    const Options o = cli::parse_args(args);
    std::ostringstream out, err;
    return error_of([&] { cli::run(o, out, err); });
  };
  EXPECT_EQ(run_error({"solve", "--robot", "baxter", "--joints", "4", "--target", "1", "1", "1"}),
            "n_joints (--joints) applies only to planar robots, not to 'baxter'");
  EXPECT_EQ(run_error({"solve", "--robot", "planar", "--base", "b", "--target", "1", "1"}),
            "base_link (--base-link) applies only to URDF robots, not to 'planar'");
  EXPECT_NE(run_error({"solve", "--robot", "puma", "--target", "1", "1", "1"}).find("got 'puma'"),
            std::string::npos);
}

// --- settings: --set and its aliases ---

TEST(CliParse, SettingsKeepTheirOrderAndFlag) {
  const Options o = cli::parse_args({"solve", "--robot", "planar", "--target", "0.5", "0.3", "--episodes", "50",
                                     "--set", "r_min=1.5", "--no-reward-guided", "--set", "r_max=2", "--lambda",
                                     "0.8", "--traces", "accumulating", "--threads", "2"});
  ASSERT_EQ(o.settings.size(), 6u);
  EXPECT_EQ(o.settings[0].field, "episodes");
  EXPECT_EQ(o.settings[0].flag, "--episodes 50");
  EXPECT_EQ(o.settings[1].field, "r_min");
  EXPECT_EQ(o.settings[1].text, "1.5");
  EXPECT_EQ(o.settings[2].field, "reward_guided");
  EXPECT_EQ(o.settings[2].text, "false");
  EXPECT_EQ(o.settings[4].field, "lambda_");
  EXPECT_EQ(o.settings[5].field, "trace_mode");
  EXPECT_EQ(o.threads, 2);
}

TEST(CliParse, SettingsAreCheckedByTheirFieldsRuleNamingTheFlag) {
  const auto with = solve_error_with;
  EXPECT_EQ(with("--alpha", "1.5x"), "--alpha 1.5x: alpha must be a number, got '1.5x'");
  EXPECT_EQ(with("--alpha", "1.5"), "--alpha 1.5: alpha must be in (0, 1], got 1.5");
  EXPECT_EQ(with("--set", "alpha=1.5"), "--set alpha=1.5: alpha must be in (0, 1], got 1.5");
  EXPECT_EQ(with("--episodes", "1.5"), "--episodes 1.5: episodes must be an integer, got '1.5'");
  EXPECT_EQ(with("--set", "tilings=1.5"), "--set tilings=1.5: tilings must be an integer, got '1.5'");
  EXPECT_NE(with("--traces", "dutch").find("--traces dutch: trace_mode must be one of"), std::string::npos);
  EXPECT_NE(with("--set", "nope=1").find("--set nope=1: SolverConfig has no field 'nope'; fields: tilings"),
            std::string::npos);
  EXPECT_EQ(with("--set", "alpha"), "--set expects KEY=VALUE, got 'alpha'");
  EXPECT_EQ(with("--set", "=1"), "--set expects KEY=VALUE, got '=1'");
}

TEST(CliParse, CountsAndSeedsMustParseFully) {
  const auto with = solve_error_with;
  EXPECT_EQ(with("--joints", "4.5"), "--joints expects an integer, got '4.5'");
  EXPECT_EQ(with("--length", "1m"), "--length expects a number, got '1m'");
  EXPECT_EQ(with("--seed", "-1"), "--seed expects a non-negative integer, got '-1'");
  EXPECT_EQ(with("--seed", "1e3"), "--seed expects a non-negative integer, got '1e3'");
  EXPECT_EQ(with("--threads", "-2"), "--threads expects a non-negative integer, got '-2'");
}

TEST(CliParse, MissingValuesAreErrors) {
  EXPECT_EQ(parse_error({"solve", "--robot", "planar", "--target", "1", "0", "--episodes"}),
            "missing value for --episodes N");
  EXPECT_EQ(parse_error({"solve", "--robot", "--target", "1", "0"}), "missing value for --robot ROBOT");
  EXPECT_EQ(parse_error({"solve", "--robot", "planar", "--target", "1", "0", "--set"}),
            "missing value for --set KEY=VALUE");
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

// --- config: SolverConfig::for_robot, then the settings in order ---

TEST(CliConfig, PresetIsForRobotWhateverTheRobot) {
  const marl_ik::Robot planar = marl_ik::Robot::planar(6, 2.0);
  EXPECT_EQ(marl_ik::to_json(cli::make_config(planar, {})),
            marl_ik::to_json(marl_ik::SolverConfig::for_robot(planar)));
  EXPECT_NEAR(cli::make_config(planar, {}).r_max, 2.0, 1e-12);  // the arm's reach, not the paper's 1 m
  const marl_ik::Robot urdf =
      marl_ik::Robot::from_urdf_string(marl_ik::Robot::baxter_left_arm_urdf(), "base", "left_wrist");
  EXPECT_EQ(marl_ik::to_json(cli::make_config(urdf, {})), marl_ik::to_json(marl_ik::SolverConfig::for_robot(urdf)));
}

TEST(CliConfig, SettingsApplyInOrderAndRulesBetweenFieldsWaitForTheSolver) {
  const marl_ik::Robot planar = marl_ik::Robot::planar(6, 1.0);
  // r_min = 1.5 alone is above the preset's r_max = 1: fine until the Solver checks the whole config.
  const marl_ik::SolverConfig c =
      cli::make_config(planar, {{"r_min", "1.5", "--set r_min=1.5"}, {"r_max", "2", "--set r_max=2"},
                                {"episodes", "7", "--episodes 7"}, {"episodes", "9", "--set episodes=9"}});
  EXPECT_EQ(c.r_min, 1.5);
  EXPECT_EQ(c.r_max, 2.0);
  EXPECT_EQ(c.episodes, 9);
  EXPECT_NO_THROW(marl_ik::Solver(planar, c));
  const marl_ik::SolverConfig bad = cli::make_config(planar, {{"r_min", "1.5", "--set r_min=1.5"}});
  EXPECT_NE(error_of([&] { marl_ik::Solver(planar, bad); }).find("r_max"), std::string::npos);
}

// --- sweep ---

TEST(CliParse, SweepNeedsTargetsAndOut) {
  const Options o = cli::parse_args(
      {"sweep", "--robot", "planar", "--targets", "in.csv", "--out", "out.csv", "--threads", "0"});
  EXPECT_EQ(o.command, Command::Sweep);
  EXPECT_EQ(o.targets_path, "in.csv");
  EXPECT_EQ(o.out_path, "out.csv");
  EXPECT_EQ(parse_error({"sweep", "--robot", "planar", "--out", "o.csv"}), "missing --targets FILE");
  EXPECT_EQ(parse_error({"sweep", "--robot", "planar", "--targets", "i.csv"}), "missing --out FILE.csv");
}

// --- output ---

TEST(CliOutput, SolveJsonIsTheCoresJsonWithRobotSeedAndConfig) {
  const marl_ik::SolveResult r = quick_planar_result();
  const marl_ik::SolverConfig config = marl_ik::SolverConfig::paper_planar();
  const std::string json = cli::format_solve_json("planar-3", 7, r, config);
  const std::string core = marl_ik::to_json(r);
  EXPECT_EQ(json, "{\"robot\":\"planar-3\",\"seed\":7," + core.substr(1, core.size() - 2) +
                      ",\"config\":" + marl_ik::to_json(config) + "}\n");
}

TEST(CliOutput, SolveJsonEscapesTheRobotName) {
  const std::string json = cli::format_solve_json("arm \"x\"\\y", 0, quick_planar_result(), {});
  EXPECT_NE(json.find("\"robot\":\"arm \\\"x\\\"\\\\y\""), std::string::npos) << json;
}

TEST(CliOutput, SolveTextIsTheCoresTextAfterRobotAndSeed) {
  const marl_ik::SolveResult r = quick_planar_result();
  EXPECT_EQ(cli::format_solve_text("planar-3", 7, r),
            "robot:           planar-3\nseed:            7\n" + marl_ik::to_string(r));
}

TEST(CliOutput, SweepCsvHasOneColumnPerJointAndRoundTrippingNumbers) {
  const marl_ik::SolveResult r = quick_planar_result();
  EXPECT_EQ(cli::sweep_csv_header(3), "index,x,y,z,seed,status,reached,error,episodes,actions,q0,q1,q2\n");
  const std::string row = cli::sweep_csv_row(4, 11, r);
  EXPECT_EQ(row.rfind("4,0.5,0.3,0,11," + marl_ik::to_string(r.status) + ",", 0), 0u) << row;
  std::istringstream cells(row);
  std::vector<std::string> items;
  for (std::string c; std::getline(cells, c, ',');) items.push_back(c);
  ASSERT_EQ(items.size(), 13u);
  EXPECT_EQ(std::stod(items[7]), r.error);
  EXPECT_EQ(std::stod(items[12]), r.q[2]);
}

TEST(CliOutput, SweepCsvOfPosesHasTheQuaternionAndTheAngleError) {
  marl_ik::SolveResult r = quick_planar_result();
  r.oriented = true;
  r.angle_error = 0.0025;
  EXPECT_EQ(cli::sweep_csv_header(2, true),
            "index,x,y,z,qw,qx,qy,qz,seed,status,reached,error,angle_error,episodes,actions,q0,q1\n");
  const std::string row = cli::sweep_csv_row(4, 11, r, Eigen::Vector4d(0.5, -0.5, 0.5, 0.5));
  EXPECT_EQ(row.rfind("4,0.5,0.3,0,0.5,-0.5,0.5,0.5,11," + marl_ik::to_string(r.status) + ",", 0), 0u) << row;
  std::istringstream cells(row);
  std::vector<std::string> items;
  for (std::string c; std::getline(cells, c, ',');) items.push_back(c);
  ASSERT_EQ(items.size(), 18u);
  EXPECT_EQ(std::stod(items[11]), r.error);
  EXPECT_EQ(std::stod(items[12]), 0.0025);
  EXPECT_EQ(std::stod(items[17]), r.q[2]);
}

TEST(CliOutput, SweepSummaryOfPosesAddsTheMeanAngleError) {
  marl_ik::SolveResult a, b;
  a.oriented = b.oriented = true;
  a.error = 0.001;
  b.error = 0.003;
  a.angle_error = 0.01;
  b.angle_error = 0.03;
  b.reached = true;
  cli::SweepSummary s;
  s.add(a);
  s.add(b);
  EXPECT_EQ(s.text("out.csv"), "reached 1 of 2 targets, mean error 2.000 mm and 1.146 deg, wrote out.csv\n");
}

TEST(CliOutput, SweepSummaryCountsReachedTargets) {
  marl_ik::SolveResult hit, miss;
  hit.reached = true;
  hit.error = 0.002;
  miss.error = 0.004;
  cli::SweepSummary s;
  s.add(hit);
  s.add(miss);
  EXPECT_EQ(s.text("out.csv"), "reached 1 of 2 targets, mean error 3.000 mm, wrote out.csv\n");
}

// --- the --out file never destroys anything ---

TEST(CliOutputFile, PathMustBeANewOrWritableFileInAnExistingFolder) {
  EXPECT_EQ(error_of([] { cli::check_out("/nonexistent-folder/out.csv", ""); }),
            "--out '/nonexistent-folder/out.csv': folder '/nonexistent-folder' does not exist");
  const std::string tmp = std::filesystem::temp_directory_path().string();
  EXPECT_EQ(error_of([&] { cli::check_out(tmp, ""); }), "--out '" + tmp + "' is a directory");
  EXPECT_EQ(error_of([] { cli::check_out("", ""); }), "--out must not be empty");
  EXPECT_NO_THROW(cli::check_out("out.csv", ""));
}

TEST(CliOutputFile, RegularFileIsReplacedAtOnceAndAFailedRunLeavesIt) {
  const auto folder = fresh_folder("regular");
  const std::string path = (folder / "out.csv").string();
  write_file(path, "old\n");
  ::chmod(path.c_str(), 0640);
  {
    marl_ik::OutputFile out(path, "--out");
    EXPECT_TRUE(out.atomic());
    out.write("half");
  }  // no commit: a failed run
  EXPECT_EQ(read_file(path), "old\n");
  {
    marl_ik::OutputFile out(path, "--out");
    out.write("new\n");
    EXPECT_EQ(read_file(path), "old\n");  // not yet
    out.commit();
  }
  EXPECT_EQ(read_file(path), "new\n");
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);  // the replaced file's permissions
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(folder), std::filesystem::directory_iterator()), 1);
  std::filesystem::remove_all(folder);
}

TEST(CliOutputFile, SymlinkIsWrittenThroughToItsTarget) {
  const auto folder = fresh_folder("symlink");
  const auto target = folder / "real.csv";
  const auto link = folder / "link.csv";
  write_file(target, "old\n");
  std::filesystem::create_symlink(target, link);
  marl_ik::OutputFile out(link.string(), "--out");
  out.write("new\n");
  out.commit();
  EXPECT_TRUE(std::filesystem::is_symlink(link));
  EXPECT_EQ(read_file(target), "new\n");
  std::filesystem::remove_all(folder);
}

TEST(CliOutputFile, DeviceIsWrittenThroughAndStaysADevice) {
  {
    marl_ik::OutputFile out("/dev/null", "--out");
    EXPECT_FALSE(out.atomic());
    out.write("rows\n");
    out.commit();
  }
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
}

TEST(CliOutputFile, FifoIsWrittenThroughToItsReader) {
  const auto folder = fresh_folder("fifo");
  const std::string fifo = (folder / "rows").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto reader = std::async(std::launch::async, [&] { return read_file(fifo); });
  {
    marl_ik::OutputFile out(fifo, "--out");  // opens when the reader has
    EXPECT_FALSE(out.atomic());
    out.write("a,b\n1,2\n");
    out.commit();
  }
  EXPECT_EQ(reader.get(), "a,b\n1,2\n");
  struct stat st {};
  ASSERT_EQ(::stat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  std::filesystem::remove_all(folder);
}

TEST(CliOutputFile, OutThatIsTheTargetsFileIsRefusedAlsoThroughALink) {
  const auto folder = fresh_folder("same");
  const auto targets = folder / "t.csv";
  write_file(targets, "x,y\n0.5,0.3\n");
  std::filesystem::create_symlink(targets, folder / "link.csv");
  const std::string t = targets.string();
  EXPECT_EQ(error_of([&] { cli::check_out(t, t); }),
            "--out '" + t + "' is the same file as --targets '" + t + "': writing it would overwrite --targets");
  const std::string link = (folder / "link.csv").string();
  EXPECT_NE(error_of([&] { cli::check_out(link, t); }).find("is the same file as --targets"),
            std::string::npos);
  std::filesystem::create_hard_link(targets, folder / "hard.csv");
  EXPECT_NE(error_of([&] { cli::check_out((folder / "hard.csv").string(), t); }).find("same file"),
            std::string::npos);
  EXPECT_EQ(read_file(targets), "x,y\n0.5,0.3\n");
  std::filesystem::remove_all(folder);
}

// --- run ---

TEST(CliRun, SolveRunsAndPrintsJson) {
  const Options o = cli::parse_args({"solve", "--robot", "planar:3", "--target", "0.5", "0.3", "--episodes", "5",
                                     "--json"});
  std::ostringstream out, err;
  cli::run(o, out, err);
  EXPECT_EQ(out.str().rfind("{\"robot\":\"planar-3\"", 0), 0u) << out.str();
}

TEST(CliRun, TargetSizeErrorComesFromTheCore) {
  const Options o = cli::parse_args({"solve", "--robot", "baxter", "--target", "0.5", "0.3"});
  std::ostringstream out, err;
  EXPECT_NE(error_of([&] { cli::run(o, out, err); }).find("target"), std::string::npos);
}

TEST(CliRun, SweepInBlocksEqualsSolvingEachTargetWithItsSeed) {
  const auto folder = fresh_folder("sweep");
  std::string csv = "x,y\n";
  const int n = static_cast<int>(cli::kSweepBlock) + 3;  // two blocks
  for (int i = 0; i < n; ++i) csv += std::to_string(0.2 + 0.5 * i / n) + ",0.3\n";
  write_file(folder / "t.csv", csv);
  const std::string out_path = (folder / "o.csv").string();
  const Options o = cli::parse_args({"sweep", "--robot", "planar:3", "--targets", (folder / "t.csv").string(),
                                     "--out", out_path, "--episodes", "1", "--seed", "5", "--threads", "2"});
  std::ostringstream out, err;
  cli::run(o, out, err);
  EXPECT_NE(out.str().find(" of " + std::to_string(n) + " targets"), std::string::npos) << out.str();
  const std::string rows = read_file(out_path);
  EXPECT_EQ(std::count(rows.begin(), rows.end(), '\n'), n + 1);
  marl_ik::SolverConfig c = marl_ik::SolverConfig::for_robot(marl_ik::Robot::planar(3, 1.0));
  c.episodes = 1;
  const marl_ik::Solver solver(marl_ik::Robot::planar(3, 1.0), c);
  const int last = n - 1;
  const marl_ik::SolveResult r = solver.solve(Eigen::Vector2d(std::stod(std::to_string(0.2 + 0.5 * last / n)), 0.3),
                                              5 + static_cast<uint64_t>(last));
  EXPECT_NE(rows.find("\n" + cli::sweep_csv_row(last, 5 + static_cast<uint64_t>(last), r)), std::string::npos);
  std::filesystem::remove_all(folder);
}

namespace {

/// A reachable frame of the CLI's "baxter" (left_w2 locked): the middle of every other joint's range.
Eigen::Matrix4d baxter_mid_frame(double shift) {
  const marl_ik::Robot arm = marl_ik::Robot::baxter_left_arm();
  Eigen::VectorXd q = arm.rest();
  for (const int j : arm.active_joints()) q[j] = 0.5 * (arm.lower()[j] + arm.upper()[j]) + shift;
  return arm.fk_pose(q);
}

std::string numbers(const Eigen::VectorXd& v, const char* separator) {
  std::string out;
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? separator : "") + marl_ik::format_double(v[i]);
  return out;
}

}  // namespace

TEST(CliRun, SolveWithOrientationReachesThePoseAndPrintsTheAngleError) {
  const Eigen::Matrix4d frame = baxter_mid_frame(0.0);
  const Eigen::Vector4d q = marl_ik::quaternion_from_rotation(frame.topLeftCorner<3, 3>());
  std::vector<std::string> args = {"solve", "--robot", "baxter", "--radius", "0.001", "--json", "--target"};
  for (int k = 0; k < 3; ++k) args.push_back(marl_ik::format_double(frame(k, 3)));
  args.push_back("--orientation");
  for (int k = 0; k < 4; ++k) args.push_back(marl_ik::format_double(q[k]));
  std::ostringstream out, err;
  cli::run(cli::parse_args(args), out, err);
  EXPECT_NE(out.str().find("\"reached\":true"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("\"angle_error\":"), std::string::npos) << out.str();

  marl_ik::SolverConfig c = marl_ik::SolverConfig::for_robot(marl_ik::Robot::baxter_left_arm());
  c.target_radius = 0.001;
  const marl_ik::Solver solver(marl_ik::Robot::baxter_left_arm(), c);
  marl_ik::Target t;
  t.position = frame.topRightCorner<3, 1>();
  t.rotation = marl_ik::rotation_from_quaternion(q);
  const marl_ik::SolveResult r = solver.solve(t, 0);
  EXPECT_TRUE(r.reached);
  EXPECT_LE(r.angle_error, c.orientation_tolerance);
  args.erase(std::find(args.begin(), args.end(), "--json"));  // the text report of the same solve
  std::ostringstream text;
  cli::run(cli::parse_args(args), text, err);
  const std::string expected = cli::format_solve_text(solver.robot().name(), 0, r);  // seconds differ
  const std::string::size_type at = expected.find("angle_error");
  ASSERT_NE(at, std::string::npos) << expected;
  EXPECT_NE(text.str().find(expected.substr(at, expected.find('\n', at) - at)), std::string::npos) << text.str();
}

TEST(CliRun, OrientationOnAnArmWithoutFramesIsRefusedByTheCore) {
  const Options o = cli::parse_args({"solve", "--robot", "planar:3", "--target", "0.5", "0.3", "0",
                                     "--orientation", "1", "0", "0", "0"});
  std::ostringstream out, err;
  EXPECT_EQ(error_of([&] { cli::run(o, out, err); }), "'planar-3' is a planar arm: it takes position targets only");
}

TEST(CliRun, SweepOfPosesSolvesEachPoseWithItsSeed) {
  const auto folder = fresh_folder("poses");
  std::string csv = "x,y,z,qw,qx,qy,qz\n";
  std::vector<marl_ik::Target> targets;
  std::vector<Eigen::Vector4d> quaternions;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Matrix4d frame = baxter_mid_frame(0.1 * i);
    const Eigen::Vector4d q = marl_ik::quaternion_from_rotation(frame.topLeftCorner<3, 3>());
    csv += numbers(frame.topRightCorner<3, 1>(), ",") + "," + numbers(q, ",") + "\n";
    marl_ik::Target t;
    t.position = frame.topRightCorner<3, 1>();
    t.rotation = marl_ik::rotation_from_quaternion(q);
    targets.push_back(t);
    quaternions.push_back(q);
  }
  write_file(folder / "t.csv", csv);
  const std::string out_path = (folder / "o.csv").string();
  const Options o = cli::parse_args({"sweep", "--robot", "baxter", "--targets", (folder / "t.csv").string(),
                                     "--out", out_path, "--radius", "0.001", "--seed", "3", "--threads", "2"});
  std::ostringstream out, err;
  cli::run(o, out, err);
  EXPECT_NE(out.str().find("reached 3 of 3 targets, mean error "), std::string::npos) << out.str();
  EXPECT_NE(out.str().find(" deg, wrote "), std::string::npos) << out.str();
  const std::string rows = read_file(out_path);
  EXPECT_EQ(rows.rfind(cli::sweep_csv_header(7, true), 0), 0u) << rows;  // 7 joints, left_w2 locked
  marl_ik::SolverConfig c = marl_ik::SolverConfig::for_robot(marl_ik::Robot::baxter_left_arm());
  c.target_radius = 0.001;
  const marl_ik::Solver solver(marl_ik::Robot::baxter_left_arm(), c);
  const marl_ik::SolveResult r = solver.solve(targets[2], 5);
  EXPECT_NE(rows.find("\n" + cli::sweep_csv_row(2, 5, r, quaternions[2])), std::string::npos) << rows;
  std::filesystem::remove_all(folder);
}

TEST(CliRun, PoseFileOnAPlanarArmFailsBeforeAnySolveNamingFileAndLine) {
  const auto folder = fresh_folder("planarposes");
  write_file(folder / "t.txt", "# poses\n0.5 0.3 0 1 0 0 0\n");
  const Options o = cli::parse_args(
      {"sweep", "--robot", "planar", "--targets", (folder / "t.txt").string(), "--out", (folder / "o.csv").string()});
  std::ostringstream out, err;
  EXPECT_EQ(error_of([&] { cli::run(o, out, err); }),
            (folder / "t.txt").string() + ":2: 'planar-6' is a planar arm: it takes position targets only");
  EXPECT_FALSE(std::filesystem::exists(folder / "o.csv"));
  std::filesystem::remove_all(folder);
}

TEST(CliRun, BadTargetRowFailsBeforeAnySolveNamingFileAndLine) {
  const auto folder = fresh_folder("badrow");
  write_file(folder / "t.csv", "x,y\n0.5,0.3\n0.4,0.2,0.1\n");
  const std::string out_path = (folder / "o.csv").string();
  write_file(out_path, "previous\n");
  const Options o = cli::parse_args(
      {"sweep", "--robot", "planar", "--targets", (folder / "t.csv").string(), "--out", out_path});
  std::ostringstream out, err;
  EXPECT_EQ(error_of([&] { cli::run(o, out, err); }),
            (folder / "t.csv").string() + ":3: expected 2 values (x,y), got 3");
  EXPECT_EQ(read_file(out_path), "previous\n");
  std::filesystem::remove_all(folder);
}

TEST(CliRun, VerbosePrintsTheWarningsOfLoadingAUrdfAndQuietDoesNot) {
  const auto folder = fresh_folder("verbose");
  write_file(folder / "arm.urdf", read_file(MARL_IK_TEST_DATA_DIR "/root_inertia.urdf"));
  const std::string urdf = (folder / "arm.urdf").string();
  for (const bool verbose : {false, true}) {
    std::vector<std::string> args = {"solve", "--robot", urdf, "--base-link", "base", "--tip-link", "tip",
                                     "--target", "0.3", "0", "0.1", "--episodes", "1"};
    if (verbose) args.push_back("--verbose");
    std::ostringstream out, err;
    testing::internal::CaptureStderr();
    cli::run(cli::parse_args(args), out, err);
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
    EXPECT_EQ(err.str().find("marl_ik: warning: The root link base has an inertia") != std::string::npos, verbose)
        << err.str();
  }
  std::filesystem::remove_all(folder);
}
