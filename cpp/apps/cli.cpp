#include "cli.hpp"

#include <sys/stat.h>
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

#include "marl_ik/log.hpp"
#include "marl_ik/result_format.hpp"
#include "marl_ik/targets_file.hpp"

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

/// Checks that the flags a command needs are there (their values are the core's to check).
void check_required(const Options& o) {
  if (o.robot.robot.empty()) throw UsageError("missing --robot ROBOT (planar[:N[:LENGTH]], baxter or a URDF file)");
  if (o.command == Command::Solve && o.target.empty()) throw UsageError("missing --target X Y [Z]");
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
// Help
// ---------------------------------------------------------------------------

namespace {

std::string robot_help() {
  return "Robot (the same spellings as python -m marl_ik_cpp):\n"
         "  --robot ROBOT    one of:\n" +
         robot_spec_help() +
         "  --base-link LINK URDF only, required: base link of the chain (also --base)\n"
         "  --tip-link LINK  URDF only, required: tip link of the chain (also --tip)\n"
         "  --joints N       planar only: number of joints, as planar:N\n"
         "  --length L       planar only: total arm length [m], as planar:N:L\n"
         "  --lock JOINT     hold JOINT at its rest value; repeatable; adds to the robot's\n"
         "                   own locks (baxter locks left_w2)\n"
         "  --verbose        print the warnings of URDF loading (urdfdom, kdl_parser) on stderr\n"
         "The config is SolverConfig::for_robot: paper_planar() (Table 1) with r_max = the\n"
         "arm's reach for planar arms, paper_baxter() (Table 3) for 3-D chains, and\n"
         "paper_baxter() with increments scaled to the actuator ranges for continuum arms\n"
         "(docs/arms.md).\n";
}

const char* const kConfigHelp =
    "Solver settings (applied in order to the robot's config; the rules between fields,\n"
    "such as r_min < r_max, are checked once all are set):\n"
    "  --set KEY=VALUE  any SolverConfig field, repeatable: --set alpha=0.05,\n"
    "                   --set tiles=40,24,1, --set trace_mode=accumulating\n"
    "  --episodes N     the same as --set episodes=N\n"
    "  --steps N        --set steps=N\n"
    "  --tilings N      --set tilings=N\n"
    "  --alpha A        --set alpha=A\n"
    "  --epsilon E      --set epsilon=E\n"
    "  --lambda L       --set lambda_=L\n"
    "  --gamma G        --set gamma=G\n"
    "  --radius R       --set target_radius=R [m]; below refine_below (8 mm) the precise\n"
    "                   pipeline runs: learners approach, a model-free finish ends (docs/algorithm.md);\n"
    "                   --set mode=precise runs it at any radius, --set mode=paper never\n"
    "  --traces accumulating|replacing   --set trace_mode=...\n"
    "  --no-reward-guided   --set reward_guided=false: every episode starts at the rest pose\n"
    "  --attempts N     --set attempts=N: beyond the paper, fresh learners (new seeds)\n"
    "                   tried in turn until one reaches the goal (default 1, the paper)\n"
    "  --max-seconds S  --set max_seconds=S: time budget per solve [s] (status time_limit)\n"
    "  --seed N         random seed, a non-negative integer (default 0)\n"
    "  --threads N      sweep: worker threads, 0 = all cores (default); solve ignores it\n";

const char* const kExitHelp =
    "Exit status: 0 on success, whether or not the target was reached (see status);\n"
    "2 for a bad command line or a bad or missing input file.\n";

std::string field_list() {
  std::string out;
  for (const auto& name : config_field_names()) out += (out.empty() ? "" : ", ") + name;
  return "SolverConfig fields: " + out + "\n";
}

std::string general_help() {
  return std::string(
             "marl_ik: model-free inverse kinematics by multi-agent Sarsa(lambda)\n"
             "(Ansari et al. 2016): one learning agent per joint, one global reward.\n"
             "\n"
             "Usage:\n"
             "  marl_ik solve --robot ROBOT --target X Y [Z] [options]\n"
             "  marl_ik sweep --robot ROBOT --targets FILE --out FILE.csv [options]\n"
             "  marl_ik solve --help | marl_ik sweep --help\n"
             "  marl_ik --help | -h\n"
             "  marl_ik --version\n"
             "\n") +
         robot_help() + "\n" + kConfigHelp + field_list() + "\n" + kExitHelp;
}

std::string solve_help() {
  return std::string(
             "Usage: marl_ik solve --robot ROBOT [--base-link LINK --tip-link LINK] --target X Y [Z]\n"
             "                     [--seed N] [--json] [solver settings]\n"
             "\n"
             "Solves one position target and prints status, error [mm], q [rad], tip\n"
             "position [m], episodes, actions and the other fields of the result.\n"
             "\n"
             "  --target X Y [Z] target position [m] in the base frame; X Y only for planar arms\n"
             "  --json           print one JSON object instead: robot, seed, status, reached,\n"
             "                   error [m], q [rad], position [m], target [m], episodes, actions,\n"
             "                   fk_evaluations, goal_hits, attempts, target_distance [m],\n"
             "                   reach [m], seconds [s], config\n"
             "\n") +
         robot_help() + "\n" + kConfigHelp + "\n" + kExitHelp;
}

std::string sweep_help() {
  return std::string(
             "Usage: marl_ik sweep --robot ROBOT [--base-link LINK --tip-link LINK] --targets FILE\n"
             "                     --out FILE.csv [--seed N] [--threads N] [solver settings]\n"
             "\n"
             "Solves every target of a file; target i (counting from 0) uses seed + i, so\n"
             "the results do not depend on --threads. Targets are read, solved and written\n"
             "in blocks, so memory does not grow with their number.\n"
             "\n"
             "  --targets FILE   input, the same files as python -m marl_ik_cpp reads:\n"
             "                   .csv/.txt: one target [m] per line, values separated by commas\n"
             "                   or whitespace, an optional header x,y or x,y,z (an id column\n"
             "                   may come first), '#' comments; .json: a list of [x, y(, z)]\n"
             "                   or {\"targets\": [...]}; .npy: float64/float32, shape (N, 2|3)\n"
             "  --out FILE.csv   output, one row per target: index,x,y,z,seed,status,\n"
             "                   reached,error,episodes,actions,q0..q{n-1} (error [m],\n"
             "                   q [rad]). A regular file is written to a temporary file and\n"
             "                   renamed once every target has run, so a failed run leaves\n"
             "                   what was there; a symlink is followed; devices and FIFOs\n"
             "                   (/dev/stdout, a pipe) are written as the rows come. --out\n"
             "                   may not be the --targets file.\n"
             "\n"
             "Prints one summary line: targets reached and mean error [mm].\n"
             "\n") +
         robot_help() + "\n" + kConfigHelp + "\n" + kExitHelp;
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
    return "usage: marl_ik sweep --robot ROBOT --targets FILE --out FILE.csv [options]; "
           "see 'marl_ik sweep --help'";
  }
  return "usage: marl_ik solve|sweep --robot ROBOT ... ; see 'marl_ik --help'";
}

std::string version_text() { return std::string("marl_ik ") + MARL_IK_VERSION; }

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

// ---------------------------------------------------------------------------
// Output
// ---------------------------------------------------------------------------

namespace {

std::string millimetres(double metres) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.3f mm", metres * 1000.0);
  return buffer;
}

}  // namespace

std::string format_solve_text(const std::string& robot_name, uint64_t seed, const SolveResult& r) {
  return "robot:           " + robot_name + "\nseed:            " + std::to_string(seed) + "\n" + to_string(r);
}

std::string format_solve_json(const std::string& robot_name, uint64_t seed, const SolveResult& r,
                              const SolverConfig& config) {
  const std::string fields = to_json(r);  // "{...}"
  return "{\"robot\":" + json_quote(robot_name) + ",\"seed\":" + std::to_string(seed) + "," +
         fields.substr(1, fields.size() - 2) + ",\"config\":" + to_json(config) + "}\n";
}

std::string sweep_csv_header(int n_joints) {
  std::string out = "index,x,y,z,seed,status,reached,error,episodes,actions";
  for (int j = 0; j < n_joints; ++j) out += ",q" + std::to_string(j);
  return out + "\n";
}

std::string sweep_csv_row(long long index, uint64_t seed, const SolveResult& r) {
  std::string out = std::to_string(index) + "," + format_double(r.target.x()) + "," + format_double(r.target.y()) +
                    "," + format_double(r.target.z()) + "," + std::to_string(seed) + "," + to_string(r.status) +
                    "," + (r.reached ? "true" : "false") + "," + format_double(r.error) + "," +
                    std::to_string(r.episodes) + "," + std::to_string(r.actions);
  for (Eigen::Index j = 0; j < r.q.size(); ++j) out += "," + format_double(r.q[j]);
  return out + "\n";
}

void SweepSummary::add(const SolveResult& r) {
  ++targets;
  reached += r.reached ? 1 : 0;
  error_sum += r.error;
}

std::string SweepSummary::text(const std::string& out_path) const {
  const double mean = targets == 0 ? 0.0 : error_sum / static_cast<double>(targets);
  return "reached " + std::to_string(reached) + " of " + std::to_string(targets) + " targets, mean error " +
         millimetres(mean) + ", wrote " + out_path + "\n";
}

// ---------------------------------------------------------------------------
// The --out file
// ---------------------------------------------------------------------------

namespace {

bool same_regular_file(const std::string& a, const std::string& b) {
  struct stat sa {}, sb {};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return S_ISREG(sa.st_mode) && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

/// The folder that will hold `file` (a new path or a regular file).
fs::path folder_of(const fs::path& file) { return file.parent_path().empty() ? fs::path(".") : file.parent_path(); }

}  // namespace

void OutputFile::check(const std::string& path, const std::string& input) {
  if (path.empty()) throw UsageError("--out must not be empty");
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);  // follows links
  if (fs::is_directory(status)) throw UsageError("--out '" + path + "' is a directory");
  if (!input.empty() && same_regular_file(path, input)) {
    throw UsageError("--out '" + path + "' is the same file as --targets '" + input +
                     "': the results would overwrite the targets");
  }
  if (fs::exists(status) && !fs::is_regular_file(status)) return;  // a device or FIFO: written through
  if (!fs::exists(status) && fs::is_symlink(fs::symlink_status(path, ec))) return;  // dangling: written through
  // A new file or a regular one (through a link: its target) is renamed into its folder.
  const fs::path folder = folder_of(fs::exists(status) ? fs::canonical(path, ec) : fs::path(path));
  if (!fs::is_directory(folder)) {
    throw UsageError("--out '" + path + "': folder '" + folder.string() + "' does not exist");
  }
  if (::access(folder.c_str(), W_OK) != 0) {
    throw UsageError("--out '" + path + "': folder '" + folder.string() + "' is not writable");
  }
}

OutputFile::OutputFile(const std::string& path, const std::string& input) : path_(path), final_(path) {
  check(path, input);
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  const bool is_link = fs::is_symlink(fs::symlink_status(path, ec));
  const bool through = (fs::exists(status) && !fs::is_regular_file(status)) || (is_link && !fs::exists(status));
  if (through) {  // a device, FIFO or socket; or a dangling link, whose target the open creates
    stream_.open(path, std::ios::binary | std::ios::out | std::ios::trunc);
    if (!stream_) throw std::runtime_error("cannot open --out '" + path + "' for writing");
    return;
  }
  if (is_link) final_ = fs::canonical(path).string();  // replace the link's target, keep the link
  const fs::path target(final_);
  std::string name = (folder_of(target) / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  const int fd = ::mkstemp(name.data());
  if (fd < 0) throw std::runtime_error("cannot create a temporary file beside '" + final_ + "'");
  struct stat old {};
  mode_t mode = 0;
  if (::stat(final_.c_str(), &old) == 0) {
    mode = old.st_mode & 07777;  // keep the permissions of the file it replaces
  } else {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    mode = 0666 & ~mask;
  }
  ::fchmod(fd, mode);
  ::close(fd);
  temporary_ = name;
  stream_.open(temporary_, std::ios::binary | std::ios::out | std::ios::trunc);
  if (!stream_) {  // the destructor does not run for a constructor that throws
    std::error_code ignored;
    fs::remove(temporary_, ignored);
    throw std::runtime_error("cannot write the temporary file '" + name + "'");
  }
}

OutputFile::~OutputFile() {
  if (!committed_ && !temporary_.empty()) {
    stream_.close();
    std::error_code ignored;
    fs::remove(temporary_, ignored);
  }
}

std::ostream& OutputFile::stream() {
  if (!stream_) throw std::runtime_error("cannot write --out '" + path_ + "'");
  return stream_;
}

void OutputFile::commit() {
  stream_.flush();
  stream_.close();
  if (!stream_) throw std::runtime_error("cannot write --out '" + path_ + "'");
  if (!temporary_.empty()) {
    std::error_code error;
    fs::rename(temporary_, final_, error);
    if (error) throw std::runtime_error("cannot rename '" + temporary_ + "' to '" + final_ + "': " + error.message());
  }
  committed_ = true;
}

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
  OutputFile::check(o.out_path, o.targets_path);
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
  OutputFile file(o.out_path, o.targets_path);
  file.stream() << sweep_csv_header(robot.n_joints());
  SweepSummary summary;
  while (reader.next(kSweepBlock, rows)) {
    if (!rereadable) check_rows_fit_robot(rows, solver);
    const uint64_t first_seed = o.seed + static_cast<uint64_t>(summary.targets);
    const std::vector<SolveResult> results = solver.solve_many(rows.targets, first_seed, o.threads);
    std::ostream& csv = file.stream();
    for (std::size_t i = 0; i < results.size(); ++i) {
      csv << sweep_csv_row(summary.targets, first_seed + i, results[i]);
      summary.add(results[i]);
    }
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
