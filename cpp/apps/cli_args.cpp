// The command line of `marl_ik`: numbers, flags and their values, the --set settings
// and the config they make (cli.hpp: parse_args, make_config).

#include "cli.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>

#include "marl_ik/pose.hpp"

namespace marl_ik::cli {

// ---------------------------------------------------------------------------
// Numbers
// ---------------------------------------------------------------------------

namespace {

/// True if the whole of `text` is a number strtod accepts (no spaces around it).
bool parses_as_double(const std::string& text, double& value) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) return false;
  char* end = nullptr;
  errno = 0;
  value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return false;
  return !(errno == ERANGE && std::isinf(value));  // overflow; underflow to ~0 is fine
}

/// `text` as a double; `what` names the flag or column in the error.
double parse_double(const std::string& text, const std::string& what) {
  double value = 0.0;
  if (!parses_as_double(text, value)) throw UsageError(what + " expects a number, got '" + text + "'");
  return value;
}

/// `text` as an int (decimal digits with an optional sign), naming `what` in errors.
int parse_int(const std::string& text, const std::string& what) {
  const bool well_formed = !text.empty() && (std::isdigit(static_cast<unsigned char>(text[0])) ||
                                             text[0] == '-' || text[0] == '+');
  char* end = nullptr;
  errno = 0;
  const long long value = well_formed ? std::strtoll(text.c_str(), &end, 10) : 0;
  if (!well_formed || end != text.c_str() + text.size() || end == text.c_str()) {
    throw UsageError(what + " expects an integer, got '" + text + "'");
  }
  if (errno == ERANGE || value < INT_MIN || value > INT_MAX) {
    throw UsageError(what + " is out of range, got '" + text + "'");
  }
  return static_cast<int>(value);
}

/// `text` as an int >= 0: a count, such as a number of threads, where "-1" is not a count.
int parse_count(const std::string& text, const std::string& what) {
  const int value = parse_int(text, what);
  if (value < 0) throw UsageError(what + " expects a non-negative integer, got '" + text + "'");
  return value;
}

/// `text` as an unsigned 64-bit integer (decimal digits only), naming `what` in errors.
uint64_t parse_uint64(const std::string& text, const std::string& what) {
  const bool digits_only = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c));
  });
  if (!digits_only) throw UsageError(what + " expects a non-negative integer, got '" + text + "'");
  errno = 0;
  const unsigned long long value = std::strtoull(text.c_str(), nullptr, 10);
  if (errno == ERANGE) throw UsageError(what + " is out of range (at most 2^64 - 1), got '" + text + "'");
  return static_cast<uint64_t>(value);
}

}  // namespace

// ---------------------------------------------------------------------------
// Command line
// ---------------------------------------------------------------------------

namespace {

/// A token that is a flag rather than a value: "--x", or "-x" that is not a number.
bool looks_like_flag(const std::string& token) {
  if (token.size() < 2 || token[0] != '-') return false;
  if (token[1] == '-') return true;
  double ignored = 0.0;
  return !parses_as_double(token, ignored);
}

/// Walks through the arguments, handing out flags and their values.
class ArgReader {
 public:
  ArgReader(const std::vector<std::string>& args, std::size_t start) : args_(args), next_(start) {}

  bool done() const { return next_ >= args_.size(); }
  const std::string& peek() const { return args_[next_]; }
  std::string take() { return args_[next_++]; }

  /// The value after `flag`; throws if the arguments end or a flag follows.
  std::string value(const std::string& flag, const std::string& metavar) {
    if (done() || looks_like_flag(peek())) throw UsageError("missing value for " + flag + " " + metavar);
    return take();
  }

 private:
  const std::vector<std::string>& args_;
  std::size_t next_;
};

/// --target X Y [Z]: two numbers, and a third if the next token is not a flag.
std::vector<double> read_target(ArgReader& in) {
  std::vector<double> xyz;
  while (xyz.size() < 3 && !in.done() && !looks_like_flag(in.peek())) {
    xyz.push_back(parse_double(in.take(), "--target"));
  }
  if (xyz.size() < 2) {
    throw UsageError("--target needs 2 or 3 numbers (X Y [Z]), got " + std::to_string(xyz.size()));
  }
  double extra = 0.0;
  if (!in.done() && parses_as_double(in.peek(), extra)) {
    throw UsageError("--target takes at most 3 numbers (X Y [Z]), got a fourth: '" + in.peek() + "'");
  }
  return xyz;
}

/// --orientation QW QX QY QZ (a unit quaternion) or --direction X Y Z (not of length 0):
/// `count` numbers, checked by the core (pose.hpp) so that a bad one fails before any solve.
std::vector<double> read_orientation(ArgReader& in, const std::string& flag, std::size_t count) {
  const char* metavar = count == 4 ? "QW QX QY QZ" : "X Y Z";
  std::vector<double> values;
  while (values.size() < count && !in.done() && !looks_like_flag(in.peek())) {
    values.push_back(parse_double(in.take(), flag));
  }
  double extra = 0.0;
  if (values.size() < count || (!in.done() && parses_as_double(in.peek(), extra))) {
    throw UsageError(flag + " needs " + std::to_string(count) + " numbers (" + metavar + "), got " +
                     (values.size() < count ? std::to_string(values.size()) : "more"));
  }
  const Eigen::Map<const Eigen::VectorXd> v(values.data(), static_cast<Eigen::Index>(values.size()));
  try {
    if (count == 4) {
      rotation_from_quaternion(v, flag);
    } else {
      check_direction(v, flag);
    }
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  return values;
}

/// Robot flags; returns false if `flag` is not one of them. --base and --tip are
/// the older names of --base-link and --tip-link.
bool read_robot_flag(const std::string& flag, ArgReader& in, RobotArgs& robot) {
  if (flag == "--robot") {
    robot.robot = in.value(flag, "ROBOT");
  } else if (flag == "--base-link" || flag == "--base") {
    robot.base_link = in.value(flag, "LINK");
  } else if (flag == "--tip-link" || flag == "--tip") {
    robot.tip_link = in.value(flag, "LINK");
  } else if (flag == "--joints") {
    robot.n_joints = parse_int(in.value(flag, "N"), flag);
  } else if (flag == "--length") {
    robot.length = parse_double(in.value(flag, "L"), flag);
  } else if (flag == "--lock") {
    robot.locked.push_back(in.value(flag, "JOINT"));
  } else {
    return false;
  }
  return true;
}

/// The flags that are aliases of --set FIELD=VALUE.
struct SettingAlias {
  const char* flag;
  const char* field;
  const char* metavar;  // nullptr: the flag takes no value and sets `value`
  const char* value;
};
constexpr SettingAlias kSettingAliases[] = {
    {"--episodes", "episodes", "N", nullptr},     {"--steps", "steps", "N", nullptr},
    {"--tilings", "tilings", "N", nullptr},       {"--alpha", "alpha", "A", nullptr},
    {"--epsilon", "epsilon", "E", nullptr},       {"--lambda", "lambda_", "L", nullptr},
    {"--gamma", "gamma", "G", nullptr},           {"--radius", "target_radius", "R", nullptr},
    {"--traces", "trace_mode", "accumulating|replacing", nullptr},
    {"--no-reward-guided", "reward_guided", nullptr, "false"},
    {"--attempts", "attempts", "N", nullptr},     {"--max-seconds", "max_seconds", "S", nullptr},
};

/// Checks a setting against its field's own rule, naming the flag that gave it.
void check_setting(const Setting& s) {
  SolverConfig scratch;
  try {
    set_config_field(scratch, s.field, s.text);
  } catch (const std::invalid_argument& e) {
    throw UsageError(s.flag + ": " + e.what());
  }
}

/// --set and its aliases; returns false if `flag` is not one of them.
bool read_setting_flag(const std::string& flag, ArgReader& in, std::vector<Setting>& settings) {
  Setting s;
  if (flag == "--set") {
    const std::string text = in.value(flag, "KEY=VALUE");
    const std::string::size_type equals = text.find('=');
    if (equals == std::string::npos || equals == 0) throw UsageError("--set expects KEY=VALUE, got '" + text + "'");
    s = {text.substr(0, equals), text.substr(equals + 1), "--set " + text};
  } else {
    const SettingAlias* alias = nullptr;
    for (const SettingAlias& a : kSettingAliases) {
      if (flag == a.flag) alias = &a;
    }
    if (!alias) return false;
    const std::string text = alias->metavar ? in.value(flag, alias->metavar) : alias->value;
    s = {alias->field, text, alias->metavar ? flag + " " + text : flag};
  }
  check_setting(s);
  settings.push_back(std::move(s));
  return true;
}

/// Flags both commands take; returns false if `flag` is not one of them.
bool read_common_flag(const std::string& flag, ArgReader& in, Options& o) {
  if (flag == "--seed") {
    o.seed = parse_uint64(in.value(flag, "N"), flag);
  } else if (flag == "--threads") {
    o.threads = parse_count(in.value(flag, "N"), flag);
  } else if (flag == "--verbose") {
    o.verbose = true;
  } else {
    return read_robot_flag(flag, in, o.robot) || read_setting_flag(flag, in, o.settings);
  }
  return true;
}

/// Flags only `solve` takes; returns false if `flag` is not one of them.
bool read_solve_flag(const std::string& flag, ArgReader& in, Options& o) {
  if (flag == "--target") {
    o.target = read_target(in);
  } else if (flag == "--orientation") {
    o.orientation = read_orientation(in, flag, 4);
  } else if (flag == "--direction") {
    o.direction = read_orientation(in, flag, 3);
  } else if (flag == "--json") {
    o.json = true;
  } else {
    return false;
  }
  return true;
}

/// Flags only `sweep` takes; returns false if `flag` is not one of them.
bool read_sweep_flag(const std::string& flag, ArgReader& in, Options& o) {
  if (flag == "--targets") {
    o.targets_path = in.value(flag, "FILE");
  } else if (flag == "--out") {
    o.out_path = in.value(flag, "FILE.csv");
  } else {
    return false;
  }
  return true;
}

bool is_solve_only_flag(const std::string& flag) {
  return flag == "--target" || flag == "--json" || flag == "--orientation" || flag == "--direction";
}
bool is_sweep_only_flag(const std::string& flag) { return flag == "--targets" || flag == "--out"; }

const char* command_name(Command command) { return command == Command::Solve ? "solve" : "sweep"; }

/// The error for an argument no reader took, as helpful as we can make it.
[[noreturn]] void reject_argument(const std::string& arg, Command command) {
  const std::string here = command_name(command);
  if (!looks_like_flag(arg)) throw UsageError("unexpected argument '" + arg + "' for '" + here + "'");
  const std::string::size_type equals = arg.find('=');
  if (equals != std::string::npos) {
    throw UsageError("unknown flag '" + arg + "'; write '" + arg.substr(0, equals) + " " +
                     arg.substr(equals + 1) + "' instead");
  }
  const bool other_takes_it = command == Command::Solve ? is_sweep_only_flag(arg) : is_solve_only_flag(arg);
  if (other_takes_it) {
    const std::string there = command == Command::Solve ? "sweep" : "solve";
    throw UsageError(arg + " is a flag of '" + there + "', not of '" + here + "'");
  }
  throw UsageError("unknown flag '" + arg + "' for '" + here + "'");
}

/// Checks that the flags a command needs are there (their values are the core's to check).
void check_required(const Options& o) {
  if (o.robot.robot.empty()) throw UsageError("missing --robot ROBOT (planar[:N[:LENGTH]], baxter or a URDF file)");
  if (o.command == Command::Solve && o.target.empty()) throw UsageError("missing --target X Y [Z]");
  if (!o.orientation.empty() && !o.direction.empty()) {
    throw UsageError("--orientation and --direction exclude each other: a target has a full orientation or a "
                     "tool direction");
  }
  if ((!o.orientation.empty() || !o.direction.empty()) && o.target.size() != 3) {
    throw UsageError(std::string(o.orientation.empty() ? "--direction" : "--orientation") +
                     " needs a 3-D --target X Y Z");
  }
  if (o.command == Command::Sweep) {
    if (o.targets_path.empty()) throw UsageError("missing --targets FILE");
    if (o.out_path.empty()) throw UsageError("missing --out FILE.csv");
  }
}

bool is_help_flag(const std::string& arg) { return arg == "-h" || arg == "--help"; }

}  // namespace

Options parse_args(const std::vector<std::string>& args) {
  Options o;
  if (args.empty()) throw UsageError("no command given; expected 'solve' or 'sweep'");
  const std::string& first = args[0];
  if (is_help_flag(first)) return o;  // Command::Help, general topic
  if (first == "--version") {
    o.command = Command::Version;
    return o;
  }
  if (first == "solve") {
    o.command = Command::Solve;
  } else if (first == "sweep") {
    o.command = Command::Sweep;
  } else if (looks_like_flag(first)) {
    throw UsageError("unknown flag '" + first + "'; expected a command ('solve' or 'sweep'), --help or --version");
  } else {
    throw UsageError("unknown command '" + first + "'; expected 'solve' or 'sweep'");
  }

  // "marl_ik solve ... --help" shows the help of solve, whatever else is there.
  if (std::any_of(args.begin() + 1, args.end(), is_help_flag)) {
    o.help_topic = o.command;
    o.command = Command::Help;
    return o;
  }

  ArgReader in(args, 1);
  while (!in.done()) {
    const std::string arg = in.take();
    const bool taken = read_common_flag(arg, in, o) ||
                       (o.command == Command::Solve ? read_solve_flag(arg, in, o)
                                                    : read_sweep_flag(arg, in, o));
    if (!taken) reject_argument(arg, o.command);
  }
  check_required(o);
  return o;
}


// ---------------------------------------------------------------------------
// Config
// ---------------------------------------------------------------------------

SolverConfig make_config(const Robot& robot, const std::vector<Setting>& settings) {
  SolverConfig config = SolverConfig::for_robot(robot);
  for (const Setting& s : settings) {
    try {
      set_config_field(config, s.field, s.text);
    } catch (const std::invalid_argument& e) {
      throw UsageError(s.flag + ": " + e.what());
    }
  }
  return config;
}

}  // namespace marl_ik::cli
