// Tests of the shared I/O of the core: robot specs (robot_spec.hpp), target
// files (targets_file.hpp), the result formats (result_format.hpp) and the log
// callback of library messages (log.hpp).

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "marl_ik/errors.hpp"
#include "marl_ik/log.hpp"
#include "marl_ik/models/continuum.hpp"
#include "marl_ik/result_format.hpp"
#include "marl_ik/robot_spec.hpp"
#include "marl_ik/solver.hpp"
#include "marl_ik/targets_file.hpp"
#include "test_helpers.hpp"

using marl_ik::RobotArgs;
using marl_ik::RobotSpec;
using marl_ik::TargetFormat;
using marl_ik::TargetRows;
using marl_ik::testing::contains;
using marl_ik::testing::error_message;

namespace {

namespace fs = std::filesystem;

const std::string kDataDir = MARL_IK_TEST_DATA_DIR;

RobotSpec parse(const std::string& robot, const std::string& base = "", const std::string& tip = "") {
  RobotArgs args;
  args.robot = robot;
  args.base_link = base;
  args.tip_link = tip;
  return marl_ik::parse_robot_spec(args);
}

std::string spec_error(const RobotArgs& args) {
  return error_message<std::invalid_argument>([&] { marl_ik::parse_robot_spec(args); });
}

RobotArgs args_of(const std::string& robot) {
  RobotArgs a;
  a.robot = robot;
  return a;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_file(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

fs::path fresh_folder(const std::string& name) {
  const fs::path folder = fs::temp_directory_path() / ("marl_ik_test_io_" + name);
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

TargetRows text(const std::string& content) { return marl_ik::parse_targets(content, TargetFormat::Text, "t.csv"); }
TargetRows json(const std::string& content) { return marl_ik::parse_targets(content, TargetFormat::Json, "t.json"); }

std::string text_error(const std::string& content) {
  return error_message<std::invalid_argument>([&] { text(content); });
}
std::string json_error(const std::string& content) {
  return error_message<std::invalid_argument>([&] { json(content); });
}

/// An NPY file's bytes: format 1.0, the given dtype and shape, then `data`.
std::string npy(const std::string& descr, const std::string& shape, const std::string& data,
                const std::string& order = "False") {
  std::string header = "{'descr': '" + descr + "', 'fortran_order': " + order + ", 'shape': " + shape + ", }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY\x01";
  out += '\0';
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  return out + header + data;
}

template <typename T>
std::string bytes_of(const std::vector<T>& values) {
  return std::string(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
}

marl_ik::SolveResult quick_result() {
  marl_ik::SolverConfig config = marl_ik::SolverConfig::paper_planar();
  config.episodes = 4;
  return marl_ik::Solver(marl_ik::Robot::planar(3, 1.0), config).solve(Eigen::Vector2d(0.5, 0.3), 3);
}

}  // namespace

// --------------------------------------------------------------------------- robot specs

TEST(RobotSpec, PlanarSpellingsAndTheirAliases) {
  EXPECT_EQ(parse("planar").to_json(), "{\"kind\":\"planar\",\"n_joints\":6,\"length\":1.0}");
  EXPECT_EQ(parse("planar:4").n_joints, 4);
  const RobotSpec p = parse("planar:6:2.0");
  EXPECT_EQ(p.length, 2.0);
  RobotArgs a = args_of("planar");
  a.n_joints = 4;
  a.length = 2.5;
  EXPECT_EQ(marl_ik::parse_robot_spec(a), parse("planar:4:2.5"));
}

TEST(RobotSpec, PlanarFieldsGivenTwiceOrMalformedAreRefusedNamingTheText) {
  RobotArgs a = args_of("planar:4");
  a.n_joints = 5;
  EXPECT_EQ(spec_error(a), "n_joints (--joints) is given twice: by --joints and by 'planar:4'");
  EXPECT_EQ(spec_error(args_of("planar:x")), "robot 'planar:x': N must be an integer, got 'x'");
  EXPECT_EQ(spec_error(args_of("planar:6:")), "robot 'planar:6:': LENGTH must be a finite number, got ''");
  EXPECT_EQ(spec_error(args_of("planar:6:1:3")), "robot 'planar:6:1:3': a planar arm is planar[:N[:LENGTH]]");
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { parse("planar:0").build(); }), "n_joints"));
}

TEST(RobotSpec, BaxterHasTwoSpellingsAndNoFields) {
  EXPECT_EQ(parse("baxter"), parse("baxter_left_arm"));
  EXPECT_EQ(parse("baxter").to_json(), "{\"kind\":\"baxter_left_arm\"}");
  EXPECT_EQ(spec_error(args_of("baxter:1")), "robot 'baxter:1' takes no ':' fields");
}

TEST(RobotSpec, UrdfPathIsMadeAbsoluteAndNeedsBothLinks) {
  const fs::path folder = fresh_folder("urdf_path");
  write_file(folder / "arm.urdf", read_file(kDataDir + "/spin_slide.urdf"));
  const fs::path cwd = fs::current_path();
  fs::current_path(folder);
  const RobotSpec s = parse("arm.urdf", "base", "tip");
  fs::current_path(cwd);
  EXPECT_EQ(s.kind, "urdf");
  EXPECT_EQ(s.path, (folder / "arm.urdf").string());
  EXPECT_EQ(s.to_json(), "{\"kind\":\"urdf\",\"path\":\"" + s.path + "\",\"base_link\":\"base\",\"tip_link\":\"tip\"}");
  RobotArgs a = args_of((folder / "arm.urdf").string());
  a.base_link = "base";
  EXPECT_TRUE(contains(spec_error(a), "needs base_link and tip_link (--base-link LINK --tip-link LINK)"));
  fs::remove_all(folder);
}

TEST(RobotSpec, UnknownRobotsMissingFilesAndFoldersAreRefused) {
  EXPECT_EQ(spec_error(args_of("puma")),
            "robot must be planar[:N[:LENGTH]], baxter, continuum:PRESET, perturbed:E:SEED:ROBOT or a URDF file, "
            "got 'puma'");
  EXPECT_EQ(error_message<marl_ik::FileNotFoundError>([] { parse("/no/such/arm.urdf", "a", "b"); }),
            "URDF file not found: '/no/such/arm.urdf'");
  EXPECT_EQ(error_message<marl_ik::FileNotFoundError>([] { parse("arm.xml", "a", "b"); }),
            "URDF file not found: 'arm.xml'");
  EXPECT_EQ(spec_error(args_of(kDataDir)), "robot '" + kDataDir + "' is a directory, not a URDF file");
  EXPECT_TRUE(contains(spec_error(args_of("")), "robot must be planar[:N[:LENGTH]]"));
}

TEST(RobotSpec, FlagsOfOtherKindsAreRefused) {
  RobotArgs a = args_of("baxter");
  a.length = 1.0;
  EXPECT_EQ(spec_error(a), "length (--length) applies only to planar robots, not to 'baxter'");
  RobotArgs b = args_of("planar");
  b.tip_link = "tip";
  EXPECT_EQ(spec_error(b), "tip_link (--tip-link) applies only to URDF robots, not to 'planar'");
}

TEST(RobotSpec, LocksAddToTheRobotsOwnAndAppearInTheJson) {
  RobotArgs a = args_of("baxter");
  a.locked = {"left_e0"};
  const RobotSpec s = marl_ik::parse_robot_spec(a);
  EXPECT_EQ(s.to_json(), "{\"kind\":\"baxter_left_arm\",\"locked\":[\"left_e0\"]}");
  const marl_ik::Robot robot = s.build();
  EXPECT_EQ(robot.n_active(), robot.n_joints() - 2);  // left_w2 and left_e0
  RobotArgs bad = args_of("planar:3");
  bad.locked = {"elbow"};
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { marl_ik::parse_robot_spec(bad).build(); }),
                       "locked joint 'elbow' is not a movable joint"));
}

TEST(RobotSpec, JsonRoundTripsAndRebuildsTheSameRobot) {
  RobotArgs locked = args_of("baxter");
  locked.locked = {"left_s0"};
  for (const RobotSpec& s : {parse("planar:5:0.7"), parse("baxter"), marl_ik::parse_robot_spec(locked),
                             parse(kDataDir + "/spin_slide.urdf", "base", "tip").pinned()}) {
    const RobotSpec back = marl_ik::robot_spec_from_json(s.to_json());
    EXPECT_EQ(back, s) << s.to_json();
    EXPECT_EQ(back.build().fingerprint(), s.build().fingerprint());
  }
  EXPECT_EQ(marl_ik::robot_spec_from_json("{\"kind\":\"planar\"}").n_joints, 6);  // defaults, as rows of old
}

TEST(RobotSpec, JsonErrorsNameTheField) {
  using marl_ik::robot_spec_from_json;
  auto error = [](const std::string& j) {
    return error_message<std::invalid_argument>([&] { robot_spec_from_json(j, "row 3 robot"); });
  };
  EXPECT_EQ(error("[1]"), "row 3 robot must be a JSON object, got a list");
  EXPECT_EQ(error("{}"), "row 3 robot needs \"kind\", a string");
  EXPECT_EQ(error("{\"kind\":\"puma\"}"),
            "row 3 robot: unknown kind 'puma'; kinds: planar, baxter_left_arm, continuum, continuum_params, "
            "perturbed, urdf, urdf_string");
  EXPECT_EQ(error("{\"kind\":\"planar\",\"joints\":3}"),
            "row 3 robot: kind 'planar' has no field 'joints'; fields: kind, n_joints, length, locked");
  EXPECT_EQ(error("{\"kind\":\"planar\",\"n_joints\":\"3\"}"), "row 3 robot: \"n_joints\" must be a number, got a string");
  EXPECT_EQ(error("{\"kind\":\"planar\",\"n_joints\":2.5}"), "row 3 robot: \"n_joints\" must be an integer, got 2.5");
  EXPECT_EQ(error("{\"kind\":\"urdf\",\"path\":\"a.urdf\"}"), "row 3 robot: kind 'urdf' needs \"base_link\"");
  EXPECT_EQ(error("{\"kind\":\"planar\",\"locked\":[1]}"), "row 3 robot: \"locked\" must be a list of joint names");
  EXPECT_TRUE(contains(error("{\"kind\":"), "row 3 robot:1: invalid JSON"));
}

TEST(RobotSpec, PinnedUrdfSpecRefusesAChangedFile) {
  const fs::path folder = fresh_folder("changed");
  const fs::path file = folder / "arm.urdf";
  const std::string original = read_file(kDataDir + "/spin_slide.urdf");
  write_file(file, original);
  const RobotSpec pinned = parse(file.string(), "base", "tip").pinned();
  ASSERT_EQ(pinned.fingerprint.size(), 16u);
  EXPECT_NO_THROW(pinned.build());
  std::string changed = original;
  changed.replace(changed.find("0.2 0 0"), 7, "0.3 0 0");  // another joint origin, same path
  write_file(file, changed);
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { pinned.build(); }),
                       "the URDF file '" + file.string() + "' has changed since this robot spec was made"));
  EXPECT_NO_THROW(parse(file.string(), "base", "tip").build());  // an unpinned spec takes the file as it is
  fs::remove_all(folder);
}

TEST(RobotSpec, HelpListsEveryKindThatHasASpelling) {
  const std::string help = marl_ik::robot_spec_help();
  EXPECT_TRUE(contains(help, "planar[:N[:LENGTH]]"));
  EXPECT_TRUE(contains(help, "baxter"));
  EXPECT_TRUE(contains(help, "PATH"));
}

// --------------------------------------------------------------------------- robot state (pickle)

TEST(RobotState, RebuildsRobotsWithTheSameFingerprintAndName) {
  const marl_ik::Robot urdf = marl_ik::Robot::from_urdf(kDataDir + "/spin_slide.urdf", "base", "tip");
  Eigen::VectorXd lower = urdf.lower(), upper = urdf.upper();
  lower[1] = 0.1;
  upper[1] = 0.3;
  for (const marl_ik::Robot& r : {marl_ik::Robot::planar(4, 2.0).with_locked({"joint2"}),
                                  marl_ik::Robot::baxter_left_arm(), urdf, urdf.with_limits(lower, upper)}) {
    const marl_ik::Robot back = marl_ik::robot_from_state(marl_ik::robot_state(r));
    EXPECT_EQ(back.fingerprint(), r.fingerprint()) << r.name();
    EXPECT_EQ(back.name(), r.name());
    EXPECT_EQ(back.rest(), r.rest());
  }
}

TEST(RobotState, ModelWithoutContentCannotBeRebuilt) {
  struct Line : marl_ik::ForwardModel {
    struct Ws : marl_ik::ForwardModelWorkspace {
      Eigen::Vector3d tip(const Eigen::VectorXd& q) override { return {q[0], 0.0, 0.0}; }
      Eigen::Matrix3Xd points(const Eigen::VectorXd& q, int) override { return tip(q); }
    };
    int n_joints() const override { return 1; }
    std::unique_ptr<marl_ik::ForwardModelWorkspace> workspace() const override { return std::make_unique<Ws>(); }
    std::string kind() const override { return "function"; }
  };
  marl_ik::ArmDescription arm;
  arm.joint_names = {"x"};
  arm.lower = Eigen::VectorXd::Constant(1, -1.0);
  arm.upper = Eigen::VectorXd::Constant(1, 1.0);
  const marl_ik::Robot robot = marl_ik::Robot::from_model(std::make_shared<Line>(), arm);
  EXPECT_EQ(error_message<std::invalid_argument>([&] { marl_ik::robot_state(robot); }),
            "a robot of model kind 'function' has no content to rebuild it from");
  marl_ik::RobotState s;
  s.model_kind = "function";
  s.content = "x";
  EXPECT_EQ(error_message<std::invalid_argument>([&] { marl_ik::robot_from_state(s); }),
            "robot state: cannot rebuild a robot of model kind 'function'");
}

// --------------------------------------------------------------------------- target files: text

TEST(TargetsText, HeaderIsOptionalAndTheIdColumnIsIgnored) {
  const TargetRows xy = text("x,y\n0.5,0.3\n-0.2,0.4\n");
  ASSERT_EQ(xy.targets.rows(), 2);
  ASSERT_EQ(xy.targets.cols(), 2);
  EXPECT_EQ(xy.targets(1, 0), -0.2);
  EXPECT_EQ(xy.lines, (std::vector<long long>{2, 3}));
  const TargetRows bare = text("0.6 0.5 0.2\n0.1\t0.2  0.3\n");
  ASSERT_EQ(bare.targets.cols(), 3);
  EXPECT_EQ(bare.targets(1, 2), 0.3);
  const TargetRows id = text("# targets\n\nID, X , Y , Z \r\n# first\na,1,2,3\n\n  \nb,4,5,6 # last\n");
  ASSERT_EQ(id.targets.rows(), 2);
  EXPECT_EQ(id.targets(1, 2), 6.0);
  EXPECT_EQ(id.lines, (std::vector<long long>{5, 8}));
}

TEST(TargetsText, ByteOrderMarkIsSkippedWithOrWithoutHeader) {
  const TargetRows headed = text("\xEF\xBB\xBFx,y\n1,2\n");
  EXPECT_EQ(headed.targets.rows(), 1);
  const TargetRows bare = text("\xEF\xBB\xBF" "1,2\n3,4\n");  // the first target is kept
  ASSERT_EQ(bare.targets.rows(), 2);
  EXPECT_EQ(bare.targets(0, 0), 1.0);
}

TEST(TargetsText, EmptyCellIsRefusedNotShifted) {
  EXPECT_EQ(text_error("x,y,z\n1,,3\n"), "t.csv:2: column 'y' is empty");
  EXPECT_EQ(text_error("1,2,\n"), "t.csv:1: value 3 is empty");
  EXPECT_EQ(text_error("1,2,3\n,2,3\n"), "t.csv:2: value 1 is empty");
}

TEST(TargetsText, RowsMustHaveAsManyValuesAsTheHeaderOrTheFirstRow) {
  EXPECT_EQ(text_error("x,y\n1,2\n1,2,3\n"), "t.csv:3: expected 2 values (x,y), got 3");
  EXPECT_EQ(text_error("id,x,y,z\n1,2,3\n"), "t.csv:2: expected 4 values (id,x,y,z), got 3");
  EXPECT_EQ(text_error("1 2 3\n\n4 5\n"), "t.csv:3: expected 3 values like line 1, got 2");  // no silent z = 0
  EXPECT_EQ(text_error("1,2,3,4\n"), "t.csv:1: a target has 2 (x,y), 3 (x,y,z) or 7 (x,y,z,qw,qx,qy,qz) values, got 4");
}

TEST(TargetsText, SemicolonLinesAreRefusedNotTakenForAHeader) {
  EXPECT_EQ(text_error("0.1;0.2\n0.3;0.4\n"),
            "t.csv:1: ';' does not separate values here; use commas or whitespace, got '0.1;0.2'");
  EXPECT_EQ(text_error("x;y\n0.1;0.2\n"),
            "t.csv:1: ';' does not separate values here; use commas or whitespace, got 'x;y'");
}

TEST(TargetsText, ValuesMustBeFiniteNumbers) {
  EXPECT_EQ(text_error("x,y,z\n1,2,3\n\n1,abc,3\n"), "t.csv:4: column 'y': 'abc' is not a number");
  EXPECT_EQ(text_error("x,y\n1,nan\n"), "t.csv:2: column 'y': 'nan' is not a finite number");
  EXPECT_EQ(text_error("1 inf\n"), "t.csv:1: value 2: 'inf' is not a finite number");
  EXPECT_EQ(text_error("1 1e999\n"), "t.csv:1: value 2: '1e999' is not a finite number");
  EXPECT_EQ(text_error("0.1,abc\n"), "t.csv:1: value 2: 'abc' is not a number");  // not a header either
}

TEST(TargetsText, BadHeaderAndNoTargetsAreRefused) {
  EXPECT_EQ(text_error("x,y,z,w\n1,2,3,4\n"),
            "t.csv:1: the header must be x,y or x,y,z or x,y,z,qw,qx,qy,qz (optionally after an id column), "
            "got 'x,y,z,w'");
  EXPECT_TRUE(contains(text_error("y,x\n1,2\n"), "got 'y,x'"));
  EXPECT_EQ(text_error(""), "t.csv: no targets");
  EXPECT_EQ(text_error("# only comments\n\n"), "t.csv: no targets");
  EXPECT_EQ(text_error("x,y\n# nothing\n"), "t.csv: no targets after the header");
}

// --------------------------------------------------------------------------- target files: JSON, NPY

TEST(TargetsJson, ListOrObjectWithTargets) {
  const TargetRows list = json("[[0.1, 0.2], [0.3, 0.4]]");
  ASSERT_EQ(list.targets.rows(), 2);
  EXPECT_EQ(list.targets(1, 1), 0.4);
  const TargetRows obj = json("{\"name\": \"set\",\n \"targets\": [\n[1, 2, 3],\n[4, 5, 6]]}");
  ASSERT_EQ(obj.targets.cols(), 3);
  EXPECT_EQ(obj.lines, (std::vector<long long>{3, 4}));
}

TEST(TargetsJson, BadTargetsNameTheLineAndIndex) {
  EXPECT_EQ(json_error("[[1, 2, 3],\n [1, 2]]"), "t.json:2: targets[1] has 2 values, targets[0] has 3");
  EXPECT_EQ(json_error("[[1, 2], 3]"),
            "t.json:1: targets[1] must be a list [x, y], [x, y, z] or [x, y, z, qw, qx, qy, qz], got a number");
  EXPECT_EQ(json_error("[[1, \"2\"]]"), "t.json:1: targets[0][1] must be a number, got a string");
  EXPECT_EQ(json_error("[[1, 2, 3, 4]]"),
            "t.json:1: targets[0] has 4 values; a target has 2 (x, y), 3 (x, y, z) or 7 (x, y, z, qw, qx, qy, qz)");
  EXPECT_EQ(json_error("[]"), "t.json: no targets");
  EXPECT_EQ(json_error("{\"points\": []}"), "t.json: a JSON object must hold a \"targets\" list");
  EXPECT_EQ(json_error("[[0.1, 0.2],\n"), "t.json:2: invalid JSON: unexpected end of the text");
  EXPECT_EQ(json_error("[[NaN, 1]]"), "t.json:1: invalid JSON: unexpected character 'N'");
  EXPECT_EQ(json_error("[[1e999, 1]]"), "t.json:1: invalid JSON: the number 1e999 is too large for a double");
}

TEST(TargetsNpy, Float64AndFloat32InCOrder) {
  const TargetRows f8 = marl_ik::parse_targets(npy("<f8", "(2, 3)", bytes_of<double>({1, 2, 3, 4, 5, 6.5})),
                                               TargetFormat::Npy, "t.npy");
  ASSERT_EQ(f8.targets.rows(), 2);
  EXPECT_EQ(f8.targets(1, 2), 6.5);
  EXPECT_EQ(f8.where(1), "t.npy: row 1");
  const TargetRows f4 = marl_ik::parse_targets(npy("<f4", "(1, 2)", bytes_of<float>({0.5f, 0.25f})),
                                               TargetFormat::Npy, "t.npy");
  EXPECT_EQ(f4.targets(0, 1), 0.25);
}

TEST(TargetsNpy, OtherArraysAreRefusedByName) {
  auto error = [](const std::string& bytes) {
    return error_message<std::invalid_argument>([&] { marl_ik::parse_targets(bytes, TargetFormat::Npy, "t.npy"); });
  };
  const std::string six = bytes_of<double>({1, 2, 3, 4, 5, 6});
  EXPECT_EQ(error(npy("<i8", "(2, 3)", six)),
            "t.npy: dtype '<i8' is not float64 or float32 (little-endian '<f8' or '<f4')");
  EXPECT_EQ(error(npy("<f8", "(3, 2)", six, "True")),
            "t.npy: the array is in Fortran order; save a C-order array (numpy.ascontiguousarray)");
  EXPECT_EQ(error(npy("<f8", "(6,)", six)), "t.npy: the array must have shape (N, 2), (N, 3) or (N, 7), got (6,)");
  EXPECT_EQ(error(npy("<f8", "(1, 6)", six)),
            "t.npy: the array must have shape (N, 2), (N, 3) or (N, 7), got (1, 6)");
  EXPECT_EQ(error(npy("<f8", "(0, 3)", "")), "t.npy: no targets");
  EXPECT_EQ(error(npy("<f8", "(3, 3)", six)), "t.npy: truncated: the header says 3 rows, the data ends within row 2");
  EXPECT_EQ(error(npy("<f8", "(1, 2)", bytes_of<double>({1, NAN}))), "t.npy: row 0: value 1 is not finite");
  EXPECT_EQ(error("PK\x03\x04 not numpy"), "t.npy: not an NPY file (no \\x93NUMPY magic)");
}

// --------------------------------------------------------------------------- target files: poses

namespace {

/// The message rotation_from_quaternion gives for a quaternion of norm `norm`.
std::string norm_message(const std::string& norm) {
  return "quaternion (w, x, y, z) must be a unit quaternion: its norm is " + norm +
         ", more than kQuaternionNormTolerance = 0.001 from 1";
}

}  // namespace

TEST(TargetsPoses, TextWithHeaderIdColumnOrNoHeaderHasSevenColumns) {
  const TargetRows headed = text("x,y,z,qw,qx,qy,qz\n0.1,0.2,0.3,1,0,0,0\n0.4,0.5,0.6,0.7071,0.7071,0,0\n");
  ASSERT_EQ(headed.targets.rows(), 2);
  ASSERT_EQ(headed.targets.cols(), 7);
  EXPECT_TRUE(headed.poses());
  EXPECT_EQ(headed.targets(1, 4), 0.7071);  // kept as written
  const TargetRows with_id = text("id,x,y,z,qw,qx,qy,qz\na,1,2,3,0,0,0,1\n");
  EXPECT_EQ(with_id.targets.cols(), 7);
  EXPECT_EQ(with_id.targets(0, 6), 1.0);
  const TargetRows bare = text("1 2 3 0 1 0 0\n4 5 6 0 0 1 0\n");
  EXPECT_EQ(bare.targets.cols(), 7);
  EXPECT_EQ(bare.targets(1, 5), 1.0);
  EXPECT_FALSE(text("1 2 3\n").poses());
}

TEST(TargetsPoses, QuaternionThatIsNotUnitIsRefusedNamingTheLine) {
  EXPECT_EQ(text_error("x,y,z,qw,qx,qy,qz\n0,0,0,1,0,0,0\n0,0,0,1,1,0,0\n"), "t.csv:3: " + norm_message("1.4142135623730951"));
  EXPECT_EQ(text_error("1 2 3 0 0 0 0\n"), "t.csv:1: " + norm_message("0"));
  EXPECT_EQ(text_error("1 2 3 0.5 0.5 0.5 0.5\n1 2 3 1 0 0\n"), "t.csv:2: expected 7 values like line 1, got 6");
  EXPECT_EQ(text_error("x,y,z,qw,qx,qy,qz\n1,2,3,1,0,0,nan\n"), "t.csv:2: column 'qz': 'nan' is not a finite number");
  EXPECT_EQ(text_error("1 2 3 4 5 6\n"), "t.csv:1: a target has 2 (x,y), 3 (x,y,z) or 7 (x,y,z,qw,qx,qy,qz) values, got 6");
  EXPECT_EQ(text_error("x,y,z,qx,qy,qz,qw\n1,2,3,0,0,0,1\n"),
            "t.csv:1: the header must be x,y or x,y,z or x,y,z,qw,qx,qy,qz (optionally after an id column), "
            "got 'x,y,z,qx,qy,qz,qw'");
}

TEST(TargetsPoses, JsonListsOfSevenAndTheirQuaternionChecks) {
  const TargetRows rows = json("{\"targets\": [\n[0.1, 0.2, 0.3, 1, 0, 0, 0],\n[0, 0, 1, 0, 0, 0, -1]]}");
  ASSERT_EQ(rows.targets.cols(), 7);
  EXPECT_EQ(rows.targets(1, 6), -1.0);
  EXPECT_EQ(rows.lines, (std::vector<long long>{2, 3}));
  EXPECT_EQ(json_error("[[0, 0, 0, 1, 0, 0, 0],\n [0, 0, 0, 2, 0, 0, 0]]"),
            "t.json:2: targets[1]: " + norm_message("2"));
  EXPECT_EQ(json_error("[[0, 0, 0, 1, 0, 0, 0],\n [0, 0, 0]]"), "t.json:2: targets[1] has 3 values, targets[0] has 7");
}

TEST(TargetsPoses, NpyOfSevenColumnsAndTheRowOfABadQuaternion) {
  const TargetRows f8 = marl_ik::parse_targets(
      npy("<f8", "(2, 7)", bytes_of<double>({1, 2, 3, 1, 0, 0, 0, 4, 5, 6, 0, 0, 0.6, 0.8})), TargetFormat::Npy,
      "t.npy");
  ASSERT_EQ(f8.targets.cols(), 7);
  EXPECT_EQ(f8.targets(1, 6), 0.8);
  const std::string bad = npy("<f4", "(2, 7)", bytes_of<float>({1, 2, 3, 1, 0, 0, 0, 4, 5, 6, 0.5f, 0, 0, 0}));
  EXPECT_EQ(error_message<std::invalid_argument>([&] { marl_ik::parse_targets(bad, TargetFormat::Npy, "t.npy"); }),
            "t.npy: row 1: " + norm_message("0.5"));
}

TEST(TargetsPoses, RowsBecomeTargetsWithTheNormalisedQuaternionsRotation) {
  const TargetRows rows = text("0.1 0.2 0.3 0.7071 0 0 0.7071\n0.4 0.5 0.6 1 0 0 0\n");
  const std::vector<marl_ik::Target> targets = marl_ik::targets_of_rows(rows);
  ASSERT_EQ(targets.size(), 2u);
  EXPECT_EQ(targets[0].position, Eigen::Vector3d(0.1, 0.2, 0.3));
  ASSERT_TRUE(targets[0].rotation.has_value());
  Eigen::Matrix3d quarter_turn_about_z;
  quarter_turn_about_z << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_LT((*targets[0].rotation - quarter_turn_about_z).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(*targets[1].rotation, Eigen::Matrix3d::Identity());
  const std::vector<marl_ik::Target> planar = marl_ik::targets_of_rows(text("0.5 0.25\n"));
  EXPECT_EQ(planar[0].position, Eigen::Vector3d(0.5, 0.25, 0.0));
  EXPECT_FALSE(planar[0].oriented());
}

// --------------------------------------------------------------------------- the reader

TEST(TargetFileReader, ReadsInBlocksWithTheirLines) {
  marl_ik::TargetFileReader reader("x,y\n1,1\n2,2\n\n3,3\n", TargetFormat::Text, "t.csv");
  TargetRows block;
  ASSERT_TRUE(reader.next(2, block));
  EXPECT_EQ(block.targets.rows(), 2);
  EXPECT_EQ(reader.dims(), 2);
  ASSERT_TRUE(reader.next(2, block));
  EXPECT_EQ(block.targets.rows(), 1);
  EXPECT_EQ(block.targets(0, 0), 3.0);
  EXPECT_EQ(block.where(0), "t.csv:5");
  EXPECT_FALSE(reader.next(2, block));
  EXPECT_EQ(block.targets.rows(), 0);
}

TEST(TargetFileReader, FormatComesFromTheExtension) {
  const fs::path folder = fresh_folder("formats");
  write_file(folder / "t.JSON", "[[1, 2]]");
  write_file(folder / "t.npy", npy("<f8", "(1, 2)", bytes_of<double>({3, 4})));
  write_file(folder / "t.txt", "5 6\n");
  EXPECT_EQ(marl_ik::read_targets((folder / "t.JSON").string()).targets(0, 1), 2.0);
  EXPECT_EQ(marl_ik::read_targets((folder / "t.npy").string()).targets(0, 1), 4.0);
  EXPECT_EQ(marl_ik::read_targets((folder / "t.txt").string()).targets(0, 1), 6.0);
  fs::remove_all(folder);
}

TEST(TargetFileReader, MissingFileAndFolderAreRefusedByName) {
  EXPECT_EQ(error_message<marl_ik::FileNotFoundError>([] { marl_ik::read_targets("/nonexistent/t.csv"); }),
            "target file not found: '/nonexistent/t.csv'");
  EXPECT_EQ(error_message<std::invalid_argument>([] { marl_ik::read_targets(kDataDir); }),
            "target file '" + kDataDir + "' is a directory");
}

// --------------------------------------------------------------------------- result formats

TEST(ResultFormat, JsonHasEveryFieldAndTheHistoryOnRequest) {
  const marl_ik::SolveResult r = quick_result();
  const std::string j = marl_ik::to_json(r);
  std::string order;
  for (const char* key : {"status", "reached", "error", "q", "position", "target", "episodes", "actions",
                          "fk_evaluations", "goal_hits", "attempts", "target_distance", "reach", "seconds"}) {
    const std::string quoted = std::string("\"") + key + "\":";
    EXPECT_TRUE(contains(j, quoted));
    EXPECT_GT(j.find(quoted), order.empty() ? 0 : j.find(order)) << key;
    order = quoted;
  }
  EXPECT_EQ(j.find("history"), std::string::npos);
  const std::string h = marl_ik::to_json(r, true);
  EXPECT_TRUE(contains(h, ",\"history\":{\"accumulated_reward\":["));
  EXPECT_TRUE(contains(h, "\"attempt\":[0"));
  const std::string error_text = j.substr(j.find("\"error\":") + 8);
  EXPECT_EQ(std::strtod(error_text.c_str(), nullptr), r.error);  // reads back exactly
}

TEST(ResultFormat, NonFiniteNumbersAreNullInJson) {
  marl_ik::SolveResult r;
  r.error = INFINITY;
  r.q = Eigen::VectorXd::Constant(1, NAN);
  const std::string j = marl_ik::to_json(r);
  EXPECT_TRUE(contains(j, "\"error\":null"));
  EXPECT_TRUE(contains(j, "\"q\":[null]"));
}

TEST(ResultFormat, TextHasOneLinePerFieldAndAOneLineForm) {
  const marl_ik::SolveResult r = quick_result();
  const std::string lines = marl_ik::to_string(r);
  EXPECT_EQ(lines.rfind("status:          " + marl_ik::to_string(r.status) + "\n", 0), 0u) << lines;
  EXPECT_TRUE(contains(lines, "\ntarget_distance: "));
  EXPECT_TRUE(contains(lines, "\nhistory:         " + std::to_string(r.history.size()) + " episodes\n"));
  EXPECT_TRUE(contains(lines, "\nstages:          " + std::to_string(r.stages) + "\n"));
  EXPECT_TRUE(contains(lines, "\njoint_travel:    "));
  EXPECT_EQ(std::count(lines.begin(), lines.end(), '\n'), 17);
  const std::string one = marl_ik::to_string(r, marl_ik::TextLayout::OneLine);
  EXPECT_EQ(one.rfind("status=" + marl_ik::to_string(r.status) + ", reached=", 0), 0u) << one;
  EXPECT_EQ(one.find('\n'), std::string::npos);
}

TEST(ResultFormat, DoublesAreShortestRoundTrip) {
  EXPECT_EQ(marl_ik::format_double(0.1), "0.1");
  EXPECT_EQ(marl_ik::format_double(2.0), "2");
  for (const double v : {1.0 / 3.0, -2.5e-17, 123456789.123456789}) {
    EXPECT_EQ(std::stod(marl_ik::format_double(v)), v);
  }
}

// --------------------------------------------------------------------------- log

TEST(Log, UrdfWarningsGoToTheCallbackAndNotToStderr) {
  std::vector<std::string> seen;
  const marl_ik::LogCallback previous =
      marl_ik::set_log_callback([&](marl_ik::LogLevel level, const std::string& message) {
        seen.push_back(marl_ik::to_string(level) + ": " + message);
      });
  testing::internal::CaptureStderr();
  const marl_ik::Robot robot = marl_ik::Robot::from_urdf(kDataDir + "/root_inertia.urdf", "base", "tip");
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  marl_ik::set_log_callback(previous);
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_TRUE(contains(seen[0], "warning: The root link base has an inertia specified in the URDF, but KDL does "
                                "not support a root link with an inertia"));
  EXPECT_EQ(robot.n_joints(), 2);
}

TEST(Log, WithoutACallbackLoadingIsQuiet) {
  const marl_ik::LogCallback previous = marl_ik::set_log_callback({});
  testing::internal::CaptureStderr();
  (void)marl_ik::Robot::from_urdf(kDataDir + "/root_inertia.urdf", "base", "tip");
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  marl_ik::set_log_callback(previous);
}

// --- continuum arms in the one spec parser -----------------------------------------------

TEST(RobotSpec, ContinuumPresetsAndParametersAreSpecs) {
  marl_ik::RobotArgs args;
  args.robot = "continuum:3x40";
  const marl_ik::RobotSpec preset = marl_ik::parse_robot_spec(args);
  EXPECT_EQ(preset.kind, "continuum");
  EXPECT_EQ(preset.to_json(), "{\"kind\":\"continuum\",\"preset\":\"3x40\"}");
  EXPECT_EQ(preset.build().n_joints(), 6);
  args.robot = "continuum:2x50mm:tendons";
  const marl_ik::RobotSpec custom = marl_ik::parse_robot_spec(args);
  EXPECT_EQ(custom.kind, "continuum_params");
  const marl_ik::Robot arm = custom.build();
  EXPECT_EQ(arm.n_joints(), 6);  // three tendon lengths a section
  EXPECT_EQ(marl_ik::robot_spec_from_json(custom.to_json()).build().fingerprint(), arm.fingerprint());
  args.robot = "continuum:octopus";
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { marl_ik::parse_robot_spec(args); }), "octopus"));
  args.robot = "continuum:3x40mm:twist";
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { marl_ik::parse_robot_spec(args); }),
                       "continuum:NxLMM[:tendons]"));
}

TEST(RobotState, AContinuumArmRebuildsFromItsContent) {
  for (const char* name : {"stiff_flop", "3x40"}) {
    const marl_ik::Robot arm = marl_ik::Robot::continuum(marl_ik::ContinuumParams::preset(name));
    const marl_ik::Robot again = marl_ik::robot_from_state(marl_ik::robot_state(arm));
    EXPECT_EQ(again.fingerprint(), arm.fingerprint()) << name;
    EXPECT_EQ(again.lower(), arm.lower()) << name;
    EXPECT_EQ(again.upper(), arm.upper()) << name;
  }
}
