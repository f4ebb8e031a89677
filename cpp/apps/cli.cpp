#include "cli.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <istream>
#include <ostream>
#include <sstream>

namespace marl_ik::cli {

namespace fs = std::filesystem;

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

std::string format_double(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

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

TraceMode parse_trace_mode(const std::string& text) {
  if (text == "accumulating") return TraceMode::Accumulating;
  if (text == "replacing") return TraceMode::Replacing;
  throw UsageError("--traces must be 'accumulating' or 'replacing', got '" + text + "'");
}

/// Robot flags; returns false if `flag` is not one of them.
bool read_robot_flag(const std::string& flag, ArgReader& in, RobotOptions& robot) {
  if (flag == "--robot") {
    robot.robot = in.value(flag, "planar|baxter|PATH.urdf");
  } else if (flag == "--base") {
    robot.base = in.value(flag, "LINK");
  } else if (flag == "--tip") {
    robot.tip = in.value(flag, "LINK");
  } else if (flag == "--joints") {
    robot.joints = parse_int(in.value(flag, "N"), flag);
  } else if (flag == "--length") {
    robot.length = parse_double(in.value(flag, "L"), flag);
  } else if (flag == "--lock") {
    robot.locked.push_back(in.value(flag, "JOINT"));
  } else {
    return false;
  }
  return true;
}

/// Config override flags; returns false if `flag` is not one of them.
bool read_override_flag(const std::string& flag, ArgReader& in, ConfigOverrides& c) {
  if (flag == "--episodes") {
    c.episodes = parse_int(in.value(flag, "N"), flag);
  } else if (flag == "--steps") {
    c.steps = parse_int(in.value(flag, "N"), flag);
  } else if (flag == "--tilings") {
    c.tilings = parse_int(in.value(flag, "N"), flag);
  } else if (flag == "--alpha") {
    c.alpha = parse_double(in.value(flag, "A"), flag);
  } else if (flag == "--epsilon") {
    c.epsilon = parse_double(in.value(flag, "E"), flag);
  } else if (flag == "--lambda") {
    c.lambda = parse_double(in.value(flag, "L"), flag);
  } else if (flag == "--gamma") {
    c.gamma = parse_double(in.value(flag, "G"), flag);
  } else if (flag == "--radius") {
    c.radius = parse_double(in.value(flag, "R"), flag);
  } else if (flag == "--traces") {
    c.trace_mode = parse_trace_mode(in.value(flag, "accumulating|replacing"));
  } else if (flag == "--no-reward-guided") {
    c.no_reward_guided = true;
  } else if (flag == "--attempts") {
    c.attempts = parse_int(in.value(flag, "N"), flag);
  } else if (flag == "--max-seconds") {
    c.max_seconds = parse_double(in.value(flag, "S"), flag);
  } else {
    return false;
  }
  return true;
}

/// Flags both commands take; returns false if `flag` is not one of them.
bool read_common_flag(const std::string& flag, ArgReader& in, Options& o) {
  if (flag == "--seed") {
    o.seed = parse_uint64(in.value(flag, "N"), flag);
  } else if (flag == "--threads") {
    o.threads = parse_count(in.value(flag, "N"), flag);
  } else {
    return read_robot_flag(flag, in, o.robot) || read_override_flag(flag, in, o.overrides);
  }
  return true;
}


/// Flags only `solve` takes; returns false if `flag` is not one of them.
bool read_solve_flag(const std::string& flag, ArgReader& in, Options& o) {
  if (flag == "--target") {
    o.target = read_target(in);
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
    o.targets_path = in.value(flag, "FILE.csv");
  } else if (flag == "--out") {
    o.out_path = in.value(flag, "FILE.csv");
  } else {
    return false;
  }
  return true;
}

bool is_solve_only_flag(const std::string& flag) { return flag == "--target" || flag == "--json"; }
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

/// Checks that the robot flags fit together (not their values: the core does that).
void check_robot_options(const RobotOptions& r) {
  if (r.robot.empty()) throw UsageError("missing --robot planar|baxter|PATH.urdf");
  const RobotKind kind = robot_kind(r.robot);
  if (kind != RobotKind::Planar) {
    if (r.joints) throw UsageError("--joints applies only to --robot planar");
    if (r.length) throw UsageError("--length applies only to --robot planar");
  }
  if (kind == RobotKind::Urdf) {
    if (r.base.empty()) throw UsageError("--robot " + r.robot + " needs --base LINK");
    if (r.tip.empty()) throw UsageError("--robot " + r.robot + " needs --tip LINK");
  } else {
    if (!r.base.empty()) throw UsageError("--base applies only to --robot PATH.urdf");
    if (!r.tip.empty()) throw UsageError("--tip applies only to --robot PATH.urdf");
  }
}

/// Checks that the flags a command needs are there.
void check_required(const Options& o) {
  check_robot_options(o.robot);
  if (o.command == Command::Solve && o.target.empty()) throw UsageError("missing --target X Y [Z]");
  if (o.command == Command::Sweep) {
    if (o.targets_path.empty()) throw UsageError("missing --targets FILE.csv");
    if (o.out_path.empty()) throw UsageError("missing --out FILE.csv");
  }
}

bool is_help_flag(const std::string& arg) { return arg == "-h" || arg == "--help"; }

}  // namespace

RobotKind robot_kind(const std::string& robot) {
  if (robot == "planar") return RobotKind::Planar;
  if (robot == "baxter") return RobotKind::Baxter;
  const std::string suffix = ".urdf";
  if (robot.size() > suffix.size() && robot.compare(robot.size() - suffix.size(), suffix.size(), suffix) == 0) {
    return RobotKind::Urdf;
  }
  throw UsageError("--robot must be 'planar', 'baxter' or a path ending in .urdf, got '" + robot + "'");
}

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
// Help
// ---------------------------------------------------------------------------

namespace {

const char* const kRobotHelp =
    "Robot:\n"
    "  --robot planar|baxter|PATH.urdf\n"
    "        planar: a planar arm, Robot::planar(joints, length), config paper_planar()\n"
    "                (Table 1) with r_max = length\n"
    "        baxter: the shipped Baxter left arm (left_w2 locked), config paper_baxter()\n"
    "                (Table 3)\n"
    "        PATH.urdf: the chain --base -> --tip of a URDF file, config paper_baxter()\n"
    "                with the tile-coding ranges estimated from the robot's workspace\n"
    "                (RangeMode::Estimate)\n"
    "  --joints N       planar only: number of joints (default 6)\n"
    "  --length L       planar only: total arm length [m] (default 1.0)\n"
    "  --base LINK      URDF only, required: base link of the chain\n"
    "  --tip LINK       URDF only, required: tip link of the chain\n"
    "  --lock JOINT     hold JOINT at its rest value; repeatable; adds to the robot's\n"
    "                   own locks (baxter locks left_w2)\n";

const char* const kConfigHelp =
    "Solver settings (unset ones keep the robot's preset; ranges are checked by the solver):\n"
    "  --episodes N     episodes per target\n"
    "  --steps N        actions per episode\n"
    "  --tilings N      number of tilings\n"
    "  --alpha A        step size\n"
    "  --epsilon E      initial exploration rate\n"
    "  --lambda L       trace decay\n"
    "  --gamma G        discount\n"
    "  --radius R       target radius [m]\n"
    "  --traces accumulating|replacing   eligibility trace rule\n"
    "  --no-reward-guided   start every episode at the rest pose\n"
    "  --attempts N     beyond the paper: fresh learners (new seeds) tried in turn\n"
    "                   until one reaches the goal (default 1, the paper)\n"
    "  --max-seconds S  time budget per solve [s] (status time_limit; default none)\n"
    "  --seed N         random seed, a non-negative integer (default 0)\n"
    "  --threads N      sweep: worker threads, 0 = all cores (default); solve ignores it\n";

const char* const kExitHelp =
    "Exit status: 0 on success, whether or not the target was reached (see status);\n"
    "2 for a bad command line or a bad or missing input file.\n";

std::string general_help() {
  return std::string(
             "marl_ik: model-free inverse kinematics by multi-agent Sarsa(lambda)\n"
             "(Ansari et al. 2016): one learning agent per joint, one global reward.\n"
             "\n"
             "Usage:\n"
             "  marl_ik solve --robot ROBOT --target X Y [Z] [options]\n"
             "  marl_ik sweep --robot ROBOT --targets FILE.csv --out FILE.csv [options]\n"
             "  marl_ik solve --help | marl_ik sweep --help\n"
             "  marl_ik --help | -h\n"
             "  marl_ik --version\n"
             "\n") +
         kRobotHelp + "\n" + kConfigHelp + "\n" + kExitHelp;
}

std::string solve_help() {
  return std::string(
             "Usage: marl_ik solve --robot ROBOT [--base LINK --tip LINK] --target X Y [Z]\n"
             "                     [--seed N] [--json] [solver settings]\n"
             "\n"
             "Solves one position target and prints status, error [mm], q [rad], tip\n"
             "position [m], episodes and actions.\n"
             "\n"
             "  --target X Y [Z] target position [m] in the base frame; X Y only for planar arms\n"
             "  --json           print one JSON object instead: robot, target, seed, status,\n"
             "                   reached, error [m], q [rad], position [m], episodes, actions,\n"
             "                   fk_evaluations\n"
             "\n") +
         kRobotHelp + "\n" + kConfigHelp + "\n" + kExitHelp;
}

std::string sweep_help() {
  return std::string(
             "Usage: marl_ik sweep --robot ROBOT [--base LINK --tip LINK] --targets FILE.csv\n"
             "                     --out FILE.csv [--seed N] [--threads N] [solver settings]\n"
             "\n"
             "Solves every target of a CSV file; target i (counting from 0) uses seed + i, so\n"
             "the results do not depend on --threads.\n"
             "\n"
             "  --targets FILE.csv  input: a header line x,y or x,y,z (an optional leading id\n"
             "                      column is ignored), then one target [m] per line. Blank\n"
             "                      lines and lines starting with '#' are skipped.\n"
             "  --out FILE.csv      output, one row per target: index,x,y,z,seed,status,\n"
             "                      reached,error,episodes,actions,q0..q{n-1} (error [m],\n"
             "                      q [rad]). Written to a temporary file and renamed once\n"
             "                      every target has run, so a failed run leaves no file.\n"
             "\n"
             "Prints one summary line: targets reached and mean error [mm].\n"
             "\n") +
         kRobotHelp + "\n" + kConfigHelp + "\n" + kExitHelp;
}

}  // namespace

std::string help_text(Command topic) {
  if (topic == Command::Solve) return solve_help();
  if (topic == Command::Sweep) return sweep_help();
  return general_help();
}

std::string usage_hint(const std::vector<std::string>& args) {
  const std::string command = args.empty() ? "" : args[0];
  if (command == "solve") {
    return "usage: marl_ik solve --robot ROBOT --target X Y [Z] [options]; see 'marl_ik solve --help'";
  }
  if (command == "sweep") {
    return "usage: marl_ik sweep --robot ROBOT --targets FILE.csv --out FILE.csv [options]; "
           "see 'marl_ik sweep --help'";
  }
  return "usage: marl_ik solve|sweep --robot ROBOT ... ; see 'marl_ik --help'";
}

std::string version_text() { return std::string("marl_ik ") + MARL_IK_VERSION; }

// ---------------------------------------------------------------------------
// Robot and config
// ---------------------------------------------------------------------------

namespace {

Robot make_unlocked_robot(const RobotOptions& o) {
  switch (robot_kind(o.robot)) {
    case RobotKind::Planar: return Robot::planar(o.joints.value_or(6), o.length.value_or(1.0));
    case RobotKind::Baxter: return Robot::baxter_left_arm();
    case RobotKind::Urdf: break;
  }
  return Robot::from_urdf(o.robot, o.base, o.tip);
}

void apply_overrides(const ConfigOverrides& o, SolverConfig& c) {
  if (o.episodes) c.episodes = *o.episodes;
  if (o.steps) c.steps = *o.steps;
  if (o.tilings) c.tilings = *o.tilings;
  if (o.alpha) c.alpha = *o.alpha;
  if (o.epsilon) c.epsilon = *o.epsilon;
  if (o.lambda) c.lambda = *o.lambda;
  if (o.gamma) c.gamma = *o.gamma;
  if (o.radius) c.target_radius = *o.radius;
  if (o.attempts) c.attempts = *o.attempts;
  if (o.max_seconds) c.max_seconds = *o.max_seconds;
  if (o.trace_mode) c.trace_mode = *o.trace_mode;
  if (o.no_reward_guided) c.reward_guided = false;
}

}  // namespace

Robot make_robot(const RobotOptions& options) {
  const Robot robot = make_unlocked_robot(options);
  if (options.locked.empty()) return robot;
  std::vector<std::string> locked;  // the robot's own locks, then the requested ones
  for (int i = 0; i < robot.n_joints(); ++i) {
    if (robot.locked()[i]) locked.push_back(robot.joint_names()[i]);
  }
  locked.insert(locked.end(), options.locked.begin(), options.locked.end());
  return robot.with_locked(locked);
}

SolverConfig make_config(const RobotOptions& options, const ConfigOverrides& overrides) {
  SolverConfig config;
  switch (robot_kind(options.robot)) {
    case RobotKind::Planar:
      config = SolverConfig::paper_planar();
      config.r_max = options.length.value_or(1.0);  // the paper's arm is 1 m long
      break;
    case RobotKind::Baxter:
      config = SolverConfig::paper_baxter();
      break;
    case RobotKind::Urdf:
      config = SolverConfig::paper_baxter();
      config.ranges = RangeMode::Estimate;
      break;
  }
  apply_overrides(overrides, config);
  return config;
}

// ---------------------------------------------------------------------------
// Targets CSV
// ---------------------------------------------------------------------------

namespace {

std::string trim(const std::string& text) {
  const char* space = " \t\r\n";
  const std::string::size_type first = text.find_first_not_of(space);
  if (first == std::string::npos) return "";
  return text.substr(first, text.find_last_not_of(space) - first + 1);
}

std::string lowercase(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

/// The comma-separated cells of a line, each trimmed.
std::vector<std::string> split_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) cells.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') cells.push_back("");  // getline drops a last empty cell
  return cells;
}

std::string join(const std::vector<std::string>& parts) {
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : ",") + p;
  return out;
}

/// The columns the header declares.
struct CsvHeader {
  bool has_id = false;               ///< a leading id column, ignored
  std::vector<std::string> columns;  ///< every column, id included, as named in the header
  int coordinates = 0;               ///< 2 (x,y) or 3 (x,y,z)
};

CsvHeader parse_header(const std::string& line, const std::string& where) {
  CsvHeader header;
  header.columns = split_cells(line);
  std::vector<std::string> names;
  for (const auto& c : header.columns) names.push_back(lowercase(c));
  header.has_id = !names.empty() && names[0] == "id";
  if (header.has_id) names.erase(names.begin());
  if (names == std::vector<std::string>{"x", "y"}) {
    header.coordinates = 2;
  } else if (names == std::vector<std::string>{"x", "y", "z"}) {
    header.coordinates = 3;
  } else {
    throw UsageError(where + ": the header must be x,y or x,y,z (optionally after an id column), got '" +
                     trim(line) + "'");
  }
  return header;
}

double parse_cell(const std::string& cell, const std::string& column, const std::string& where) {
  if (cell.empty()) throw UsageError(where + ": column '" + column + "' is empty");
  double value = 0.0;
  if (!parses_as_double(cell, value)) {
    throw UsageError(where + ": column '" + column + "': '" + cell + "' is not a number");
  }
  if (!std::isfinite(value)) {
    throw UsageError(where + ": column '" + column + "': '" + cell + "' is not a finite number");
  }
  return value;
}

/// The coordinates of one data line.
std::vector<double> parse_row(const std::string& line, const CsvHeader& header, const std::string& where) {
  const std::vector<std::string> cells = split_cells(line);
  if (cells.size() != header.columns.size()) {
    throw UsageError(where + ": expected " + std::to_string(header.columns.size()) + " columns (" +
                     join(header.columns) + "), got " + std::to_string(cells.size()));
  }
  std::vector<double> row;
  for (std::size_t i = header.has_id ? 1 : 0; i < cells.size(); ++i) {
    row.push_back(parse_cell(cells[i], header.columns[i], where));
  }
  return row;
}

bool is_skipped(const std::string& line) {
  const std::string text = trim(line);
  return text.empty() || text[0] == '#';
}

}  // namespace

TargetTable parse_targets_csv(std::istream& in, const std::string& source) {
  std::optional<CsvHeader> header;
  std::vector<std::vector<double>> rows;
  TargetTable table;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (number == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // UTF-8 byte order mark
    if (is_skipped(line)) continue;
    const std::string where = source + ":" + std::to_string(number);
    if (!header) {
      header = parse_header(line, where);
      continue;
    }
    rows.push_back(parse_row(line, *header, where));
    table.lines.push_back(number);
  }
  if (!header) throw UsageError(source + ": no header line; expected x,y or x,y,z");
  if (rows.empty()) throw UsageError(source + ": no targets after the header");

  table.targets.resize(static_cast<Eigen::Index>(rows.size()), header->coordinates);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (int j = 0; j < header->coordinates; ++j) table.targets(static_cast<Eigen::Index>(i), j) = rows[i][j];
  }
  return table;
}

TargetTable read_targets_file(const std::string& path) {
  if (fs::is_directory(path)) throw UsageError("--targets '" + path + "' is a directory");
  std::ifstream in(path);
  if (!in) {
    if (!fs::exists(path)) throw UsageError("--targets file not found: '" + path + "'");
    throw UsageError("--targets file cannot be read: '" + path + "'");
  }
  return parse_targets_csv(in, path);
}

// ---------------------------------------------------------------------------
// Output
// ---------------------------------------------------------------------------

namespace {

/// A JSON number, or null for NaN and infinities (JSON has no such numbers).
std::string json_number(double value) { return std::isfinite(value) ? format_double(value) : "null"; }

std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", static_cast<unsigned>(c));
      out += buffer;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

template <typename Vector>
std::string json_array(const Vector& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? "," : "") + json_number(v[i]);
  return out + "]";
}

/// Values separated by spaces, printed with `format` (a printf format for one double).
template <typename Vector>
std::string spaced(const Vector& v, const char* format) {
  std::string out;
  char buffer[64];
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    std::snprintf(buffer, sizeof buffer, format, v[i]);
    out += (i ? " " : "") + std::string(buffer);
  }
  return out;
}

std::string millimetres(double metres) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.3f mm", metres * 1000.0);
  return buffer;
}

const char* yes_no(bool value) { return value ? "yes" : "no"; }
const char* true_false(bool value) { return value ? "true" : "false"; }

}  // namespace

std::string format_solve_text(const std::string& robot_name, uint64_t seed, const SolveResult& r) {
  std::ostringstream out;
  out << "robot:          " << robot_name << "\n"
      << "target:         " << spaced(r.target, "%.6f") << " [m]\n"
      << "seed:           " << seed << "\n"
      << "status:         " << to_string(r.status) << "\n"
      << "reached:        " << yes_no(r.reached) << "\n"
      << "error:          " << millimetres(r.error) << "\n"
      << "q:              " << spaced(r.q, "%.6f") << " [rad]\n"
      << "position:       " << spaced(r.position, "%.6f") << " [m]\n"
      << "episodes:       " << r.episodes << "\n"
      << "actions:        " << r.actions << "\n"
      << "fk_evaluations: " << r.fk_evaluations << "\n";
  return out.str();
}

std::string format_solve_json(const std::string& robot_name, uint64_t seed, const SolveResult& r) {
  std::ostringstream out;
  out << "{\"robot\":" << json_string(robot_name)
      << ",\"target\":" << json_array(r.target)
      << ",\"seed\":" << seed
      << ",\"status\":" << json_string(to_string(r.status))
      << ",\"reached\":" << true_false(r.reached)
      << ",\"error\":" << json_number(r.error)
      << ",\"q\":" << json_array(r.q)
      << ",\"position\":" << json_array(r.position)
      << ",\"episodes\":" << r.episodes
      << ",\"actions\":" << r.actions
      << ",\"fk_evaluations\":" << r.fk_evaluations << "}\n";
  return out.str();
}

std::string format_sweep_csv(const std::vector<SolveResult>& results, uint64_t seed, int n_joints) {
  std::ostringstream out;
  out << "index,x,y,z,seed,status,reached,error,episodes,actions";
  for (int j = 0; j < n_joints; ++j) out << ",q" << j;
  out << "\n";
  for (std::size_t i = 0; i < results.size(); ++i) {
    const SolveResult& r = results[i];
    out << i << "," << format_double(r.target.x()) << "," << format_double(r.target.y()) << ","
        << format_double(r.target.z()) << "," << seed + i << "," << to_string(r.status) << ","
        << true_false(r.reached) << "," << format_double(r.error) << "," << r.episodes << ","
        << r.actions;
    for (Eigen::Index j = 0; j < r.q.size(); ++j) out << "," << format_double(r.q[j]);
    out << "\n";
  }
  return out.str();
}

std::string format_sweep_summary(const std::vector<SolveResult>& results, const std::string& out_path) {
  int reached = 0;
  double error_sum = 0.0;
  for (const SolveResult& r : results) {
    reached += r.reached ? 1 : 0;
    error_sum += r.error;
  }
  const double mean = results.empty() ? 0.0 : error_sum / static_cast<double>(results.size());
  return "reached " + std::to_string(reached) + " of " + std::to_string(results.size()) +
         " targets, mean error " + millimetres(mean) + ", wrote " + out_path + "\n";
}

// ---------------------------------------------------------------------------
// Files
// ---------------------------------------------------------------------------

void check_output_path(const std::string& path) {
  if (path.empty()) throw UsageError("--out must not be empty");
  const fs::path file(path);
  if (fs::is_directory(file)) throw UsageError("--out '" + path + "' is a directory");
  const fs::path folder = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  if (!fs::is_directory(folder)) {
    throw UsageError("--out '" + path + "': folder '" + folder.string() + "' does not exist");
  }
  if (::access(folder.c_str(), W_OK) != 0) {
    throw UsageError("--out '" + path + "': folder '" + folder.string() + "' is not writable");
  }
}

void write_file_atomically(const std::string& path, const std::string& content) {
  const std::string temporary = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot create '" + temporary + "'");
    out << content;
    out.close();
    if (!out) {
      std::error_code ignored;
      fs::remove(temporary, ignored);
      throw std::runtime_error("cannot write '" + temporary + "'");
    }
  }
  std::error_code error;
  fs::rename(temporary, path, error);
  if (error) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw std::runtime_error("cannot rename '" + temporary + "' to '" + path + "': " + error.message());
  }
}

// ---------------------------------------------------------------------------
// Commands
// ---------------------------------------------------------------------------

namespace {

/// Every target row must suit the robot (the core's Solver::check_target),
/// checked before any solve so that the message can name the file and line.
void check_targets_fit_robot(const TargetTable& table, const Solver& solver, const std::string& path) {
  for (Eigen::Index i = 0; i < table.targets.rows(); ++i) {
    try {
      solver.check_target(table.targets.row(i).transpose(), "target");
    } catch (const std::invalid_argument& e) {
      throw UsageError(path + ":" + std::to_string(table.lines[i]) + ": " + e.what());
    }
  }
}

void run_solve(const Options& o, std::ostream& out) {
  const Robot robot = make_robot(o.robot);
  const Solver solver(robot, make_config(o.robot, o.overrides));
  const Eigen::VectorXd target =
      Eigen::Map<const Eigen::VectorXd>(o.target.data(), static_cast<Eigen::Index>(o.target.size()));
  const SolveResult result = solver.solve(target, o.seed);
  out << (o.json ? format_solve_json(robot.name(), o.seed, result)
                 : format_solve_text(robot.name(), o.seed, result));
}

void run_sweep(const Options& o, std::ostream& out) {
  const TargetTable table = read_targets_file(o.targets_path);
  check_output_path(o.out_path);
  const Robot robot = make_robot(o.robot);
  const Solver solver(robot, make_config(o.robot, o.overrides));
  check_targets_fit_robot(table, solver, o.targets_path);
  const std::vector<SolveResult> results = solver.solve_many(table.targets, o.seed, o.threads);
  write_file_atomically(o.out_path, format_sweep_csv(results, o.seed, robot.n_joints()));
  out << format_sweep_summary(results, o.out_path);
}

}  // namespace

void run(const Options& options, std::ostream& out) {
  switch (options.command) {
    case Command::Help: out << help_text(options.help_topic); return;
    case Command::Version: out << version_text() << "\n"; return;
    case Command::Solve: run_solve(options, out); return;
    case Command::Sweep: run_sweep(options, out); return;
  }
}

}  // namespace marl_ik::cli
