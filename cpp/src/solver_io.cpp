// Solver::save / load and the JSON of a solver and of its experience (solver.hpp).

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <sstream>
#include <typeinfo>

#include "marl_ik/errors.hpp"
#include "marl_ik/output_file.hpp"
#include "marl_ik/robot_spec.hpp"
#include "json.hpp"
#include "solver_internal.hpp"
#include "validation.hpp"

namespace marl_ik {

namespace {

namespace json = detail::json;
using detail::fail;

constexpr const char* kFormat = "marl_ik_cpp.solver";
constexpr int kFormatVersion = 2;  // 2: the memory of observations (1: the solved targets with their estimates)
/// Config fields of version 1 files that no longer exist (the learners' pipeline's finish); ignored.
constexpr const char* kRetiredFields[] = {"finish_probe", "finish_max_step", "finish_budget", "finish_patience",
                                          "stages"};

std::string numbers(const double* v, Eigen::Index n) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < n; ++i) out += (i ? "," : "") + json::number(v[i]);
  return out + "]";
}
template <typename Vector>
std::string numbers(const Vector& v) {
  const Eigen::VectorXd copy = v;
  return numbers(copy.data(), copy.size());
}
std::string matrix(const Eigen::MatrixXd& m) {  // its rows
  std::string out = "[";
  for (Eigen::Index r = 0; r < m.rows(); ++r) out += (r ? "," : "") + numbers(Eigen::VectorXd(m.row(r).transpose()));
  return out + "]";
}
std::string strings(const std::vector<std::string>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? "," : "") + json::quote(v[i]);
  return out + "]";
}

/// A list of numbers as a vector (json::Reader::numbers: the file and `what` in errors).
Eigen::VectorXd read_vector(const json::Reader& in, const json::Value& v, const std::string& what, Eigen::Index size = -1) {
  const std::vector<double> items = in.numbers(v, what, size);
  return Eigen::Map<const Eigen::VectorXd>(items.data(), static_cast<Eigen::Index>(items.size()));
}

/// `n_rows` rows of `cols` numbers as a matrix.
Eigen::MatrixXd read_matrix(const json::Reader& in, const json::Value& v, const std::string& what, int n_rows,
                            int cols) {
  const auto& rows = in.list(v, what);
  if (static_cast<int>(rows.size()) != n_rows) in.fail(what + " must have " + std::to_string(n_rows) + " rows");
  Eigen::MatrixXd out(n_rows, cols);
  for (int r = 0; r < n_rows; ++r) out.row(r) = read_vector(in, rows[static_cast<std::size_t>(r)], what, cols).transpose();
  return out;
}

/// A JSON number as set_config_field's text: whole numbers without a fraction (integer
/// fields take only those), others in their shortest exact form.
std::string number_text(double x) {
  if (x == std::floor(x) && std::abs(x) < 9007199254740992.0) return std::to_string(static_cast<long long>(x));
  return json::number(x);
}

/// The config's JSON object (to_json) back, field by field through set_config_field.
SolverConfig config_of(const json::Value& v, const json::Reader& in, int version) {
  if (v.type != json::Value::Type::Object) in.fail("\"config\" must be an object");
  SolverConfig c;
  for (const auto& [name, value] : v.object) {
    if (version == 1 && std::find(std::begin(kRetiredFields), std::end(kRetiredFields), name) != std::end(kRetiredFields)) {
      continue;
    }
    std::string text;
    switch (value.type) {
      case json::Value::Type::Number: text = number_text(value.number); break;
      case json::Value::Type::Bool: text = value.boolean ? "true" : "false"; break;
      case json::Value::Type::String: text = value.string; break;
      case json::Value::Type::Array:
        for (const json::Value& item : value.array) {
          text += (text.empty() ? "" : ",") + number_text(in.number(item, "config." + name));
        }
        break;
      default: in.fail("config." + name + " has an unexpected type");
    }
    try {
      set_config_field(c, name, text);
    } catch (const std::invalid_argument& e) {
      in.fail(std::string("config: ") + e.what());
    }
  }
  c.validate();
  return c;
}

/// What the parsed document of a solver file may take per byte of its text [bytes]: a
/// saved solver takes 5 to 8 (its numbers are written in full); "[[],[],...]" about 40.
constexpr double kParseBytesPerByte = 16.0;

/// The text of the solver file at `path`, read in chunks up to Solver::kMaxFileBytes.
/// Stops early where the text cannot be a solver (its first character is not '{', or a
/// NUL byte, which JSON never has): the parser then names what it found. A signal while
/// it blocks (a FIFO nobody writes to) is FileError(EINTR), never "not found".
std::string read_solver_text(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int error = errno;
    if (error == ENOENT) throw FileNotFoundError(path, "solver file");
    throw FileError(error, "solver file '" + path + "': " + std::strerror(error) + " (opening it)");
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) == 0) {
    if (S_ISDIR(st.st_mode)) throw IsADirectoryError(path, "solver file");
    if (S_ISREG(st.st_mode) && static_cast<unsigned long long>(st.st_size) > Solver::kMaxFileBytes) {
      fail("solver file '", path, "' has ", st.st_size, " bytes, more than the ", Solver::kMaxFileBytes,
           " allowed (Solver::kMaxFileBytes)");
    }
  }
  std::string text;
  std::vector<char> chunk(std::size_t{1} << 16);
  while (true) {
    const ssize_t n = ::read(fd, chunk.data(), chunk.size());
    if (n < 0) {
      const int error = errno;
      throw FileError(error, "solver file '" + path + "': " + std::strerror(error) + " (reading it)");
    }
    if (n == 0) break;
    if (text.size() + static_cast<std::size_t>(n) > Solver::kMaxFileBytes) {
      fail("solver file '", path, "' has more than the ", Solver::kMaxFileBytes,
           " bytes allowed (Solver::kMaxFileBytes)");
    }
    text.append(chunk.data(), static_cast<std::size_t>(n));
    const std::size_t first = text.find_first_not_of(" \t\r\n");
    if ((first != std::string::npos && text[first] != '{') || std::memchr(chunk.data(), '\0', static_cast<std::size_t>(n))) {
      break;  // not a solver: parsing what was read says why
    }
  }
  return text;
}

}  // namespace

std::string Solver::experience_json() const {
  if (!sequence_) return "null";
  check_not_inside_sequence("reads its experience");
  std::lock_guard<std::mutex> lock(sequence_->mutex);
  const Experience& e = sequence_->experience;
  std::ostringstream out;
  out << "{\"arm_known\":" << (e.arm_known ? "true" : "false");
  if (e.arm_known) out << ",\"q\":" << numbers(e.q) << ",\"tip\":" << numbers(e.tip);
  if (e.rest_tip_known) out << ",\"rest_tip\":" << numbers(e.rest_tip);
  if (e.jacobian.cols() > 0) out << ",\"jacobian\":" << matrix(e.jacobian);
  out << ",\"solved\":[";
  for (std::size_t i = 0; i < e.solved.size(); ++i) {
    const SolvedTarget& s = e.solved[i];
    out << (i ? "," : "") << "{\"target\":" << numbers(s.target) << ",\"q\":" << numbers(s.q)
        << ",\"tip\":" << numbers(s.tip) << "}";
  }
  // Every observation held: [q..., tip..., and the Jacobian's rows one after the other if it has one].
  out << "],\"memory\":[";
  for (std::size_t i = 0; i < e.memory.size(); ++i) {
    const Remembered& r = e.memory.at(i);
    const Eigen::MatrixXd jt = r.jacobian.transpose();  // column-major: the rows of r.jacobian in turn
    Eigen::VectorXd row(r.q.size() + 3 + r.jacobian.size());
    row << r.q, r.p, Eigen::Map<const Eigen::VectorXd>(jt.data(), jt.size());
    out << (i ? "," : "") << numbers(row);
  }
  out << "]";
  if (e.surrogate) {
    // The surrogate has seen exactly the observations held (none forgotten): replaying
    // them (fitted after the first `fitted`) rebuilds it bit for bit; else its state.
    const SurrogateModel::State st = e.surrogate->state();
    out << ",\"surrogate\":{\"observations\":" << st.observations << ",\"fitted\":" << st.fitted;
    if (static_cast<long long>(e.memory.size()) != st.observations) {
      out << ",\"gram\":" << matrix(st.gram) << ",\"moment\":" << matrix(st.moment)
          << ",\"weights\":" << matrix(st.weights);
    }
    out << "}";
  }
  out << ",\"learners\":[";
  const auto& agents = sequence_->ws.learner.agents();
  for (std::size_t a = 0; a < agents.size(); ++a) {
    out << (a ? "," : "") << "[";
    std::vector<int32_t> features = agents[a].touched_features();
    std::sort(features.begin(), features.end());
    for (std::size_t k = 0; k < features.size(); ++k) {
      const int32_t f = features[k];
      const double* w = &agents[a].weights()[static_cast<std::size_t>(f) * agents[a].n_actions()];
      out << (k ? "," : "") << "[" << f;  // [feature, w(feature, 0), ..., w(feature, n_actions - 1)]
      for (int act = 0; act < agents[a].n_actions(); ++act) out << "," << json::number(w[act]);
      out << "]";
    }
    out << "]";
  }
  out << "]}";
  return out.str();
}

namespace {

/// `q` (what names it) as a pose of `robot`: every joint within its limits (1e-9 of slack for
/// rounding), since a solve would start from it.
Eigen::VectorXd within_limits(const json::Reader& in, const Robot& robot, Eigen::VectorXd q, const std::string& what) {
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    const double lo = robot.lower()[j], hi = robot.upper()[j], slack = 1e-9 * std::max(1.0, hi - lo);
    if (q[j] < lo - slack || q[j] > hi + slack) {
      in.fail(what + "[" + std::to_string(j) + "] = " + json::number(q[j]) + " is outside the limits [" +
              json::number(lo) + ", " + json::number(hi) + "] of joint '" + robot.joint_names()[j] + "'");
    }
  }
  return q;
}

/// `p` (what names it), an observed tip [m]: within Robot::kMaxReach of the origin in every
/// coordinate, as FunctionModel checks fk returns (the memory's grid would overflow beyond).
Eigen::Vector3d observed_tip(const json::Reader& in, const Eigen::Vector3d& p, const std::string& what) {
  for (int i = 0; i < 3; ++i) {
    if (!(std::abs(p[i]) <= Robot::kMaxReach)) {
      in.fail(what + "[" + std::to_string(i) + "] = " + json::number(p[i]) + " is beyond " +
              json::number(Robot::kMaxReach) + " m (Robot::kMaxReach): no arm's tip");
    }
  }
  return p;
}

/// The learners' weights of experience_json() into `agents` (reset first).
void read_learners(const json::Value& ex, const json::Reader& in, std::vector<JointAgent>& agents) {
  const auto& learners = in.list(in.field(ex, "learners"), "experience.learners");
  if (learners.size() != agents.size()) in.fail("experience.learners must have one entry per agent");
  for (std::size_t a = 0; a < agents.size(); ++a) {
    agents[a].reset();
    for (const json::Value& row : in.list(learners[a], "experience.learners[]")) {
      const Eigen::VectorXd v = read_vector(in, row, "experience.learners[][]", 1 + agents[a].n_actions());
      std::vector<double> weights(v.data() + 1, v.data() + v.size());
      try {
        agents[a].set_weights(static_cast<int32_t>(v[0]), weights);
      } catch (const std::invalid_argument& err) {
        in.fail(std::string("experience.learners: ") + err.what());
      }
    }
  }
}

/// The memory of experience_json() into `e` (version 2): each row q, tip and, if the
/// row is long enough, the Jacobian's rows.
void read_memory(const json::Value& ex, const json::Reader& in, const Robot& robot, Experience& e) {
  const int n = robot.n_joints(), n_active = robot.n_active(), dims = robot.is_planar() ? 2 : 3;
  const Eigen::Index plain = n + 3, with_jacobian = n + 3 + dims * n_active;
  for (const json::Value& row : in.list(in.field(ex, "memory"), "experience.memory")) {
    const Eigen::VectorXd v = read_vector(in, row, "experience.memory[]");
    if (v.size() != plain && v.size() != with_jacobian) {
      in.fail("experience.memory[] must have " + std::to_string(plain) + " or " + std::to_string(with_jacobian) +
              " numbers, got " + std::to_string(v.size()));
    }
    const std::string entry = "experience.memory[" + std::to_string(e.memory.added()) + "]";
    e.memory.add(within_limits(in, robot, v.head(n), entry + ".q"), observed_tip(in, v.segment<3>(n), entry + ".tip"));
    if (v.size() == with_jacobian) {
      e.memory.annotate_newest(Eigen::Map<const Eigen::MatrixXd>(v.data() + n + 3, n_active, dims).transpose());
    }
  }
}

/// The surrogate of experience_json() into e.surrogate: replayed from the memory, or its state.
void read_surrogate(const json::Value& sur, const json::Reader& in, Experience& e, int dims) {
  if (!e.surrogate) in.fail("experience.surrogate is given, but this robot and config have none");
  SurrogateModel::State st;
  st.observations = static_cast<long long>(in.number(in.field(sur, "observations"), "experience.surrogate.observations"));
  st.fitted = static_cast<long long>(in.number(in.field(sur, "fitted"), "experience.surrogate.fitted"));
  if (!sur.find("gram")) {  // replay the memory's observations
    if (st.observations != static_cast<long long>(e.memory.size()) || st.fitted < 0 || st.fitted > st.observations) {
      in.fail("experience.surrogate: observations must be the memory's " + std::to_string(e.memory.size()) +
              " and fitted at most that");
    }
    e.surrogate->clear();
    for (std::size_t i = 0; i < e.memory.size(); ++i) {
      if (static_cast<long long>(i) == st.fitted) e.surrogate->fit();
      e.surrogate->add(e.memory.at(i).q, e.memory.at(i).p);
    }
    if (st.fitted == st.observations) e.surrogate->fit();
    return;
  }
  const int f = e.surrogate->features();
  st.gram = read_matrix(in, in.field(sur, "gram"), "experience.surrogate.gram", f, f);
  st.moment = read_matrix(in, in.field(sur, "moment"), "experience.surrogate.moment", f, dims);
  st.weights = read_matrix(in, in.field(sur, "weights"), "experience.surrogate.weights", f, dims);
  try {
    e.surrogate->restore(st, "experience.surrogate");
  } catch (const std::invalid_argument& err) {
    in.fail(err.what());
  }
}

/// The experience of experience_json() into `e`, a fresh one for `robot` (learners into
/// `agents`). Version 1 kept the solved targets with their Jacobian estimates (3 rows
/// also for planar arms) and no memory: they become the memory.
void read_experience(const json::Value& ex, const json::Reader& in, const Robot& robot, Experience& e,
                     std::vector<JointAgent>& agents, int version) {
  const int n = robot.n_joints(), n_active = robot.n_active(), dims = robot.is_planar() ? 2 : 3;
  const int saved_rows = version == 1 ? 3 : dims;
  e.arm_known = in.boolean(in.field(ex, "arm_known"), "experience.arm_known");
  if (e.arm_known) {
    e.q = within_limits(in, robot, read_vector(in, in.field(ex, "q"), "experience.q", n), "experience.q");
    e.tip = observed_tip(in, read_vector(in, in.field(ex, "tip"), "experience.tip", 3), "experience.tip");
  }
  if (const json::Value* t = ex.find("rest_tip")) {
    e.rest_tip = observed_tip(in, read_vector(in, *t, "experience.rest_tip", 3), "experience.rest_tip");
    e.rest_tip_known = true;
  }
  if (const json::Value* j = ex.find("jacobian")) {
    e.jacobian = read_matrix(in, *j, "experience.jacobian", saved_rows, n_active).topRows(dims);
  }
  for (const json::Value& s : in.list(in.field(ex, "solved"), "experience.solved")) {
    SolvedTarget st;
    st.target = read_vector(in, in.field(s, "target"), "experience.solved[].target", 3);
    st.q = within_limits(in, robot, read_vector(in, in.field(s, "q"), "experience.solved[].q", n),
                         "experience.solved[" + std::to_string(e.solved.size()) + "].q");
    st.tip = observed_tip(in, read_vector(in, in.field(s, "tip"), "experience.solved[].tip", 3),
                          "experience.solved[" + std::to_string(e.solved.size()) + "].tip");
    if (version == 1) {
      e.memory.add(st.q, st.tip);
      if (e.surrogate) e.surrogate->add(st.q, st.tip);
      if (const json::Value* j = s.find("jacobian")) {
        e.memory.annotate_newest(read_matrix(in, *j, "experience.solved[].jacobian", 3, n_active).topRows(dims));
      }
    }
    e.solved.push_back(std::move(st));
    if (e.solved.size() > e.memory.capacity()) e.solved.pop_front();  // the last memory_capacity, as solve_sequence keeps
  }
  if (version >= 2) {
    read_memory(ex, in, robot, e);
    if (const json::Value* sur = ex.find("surrogate")) read_surrogate(*sur, in, e, dims);
  }
  read_learners(ex, in, agents);
}

}  // namespace

void Solver::load_experience(const std::string& text, const std::string& source) {
  const json::Reader in(source);
  const json::Value doc = json::parse(text, source);
  check_not_inside_sequence("replaces its experience");
  if (!sequence_) sequence_ = std::make_unique<Sequence>(*this);
  std::lock_guard<std::mutex> lock(sequence_->mutex);
  if (doc.type == json::Value::Type::Null) {
    sequence_->experience = fresh_experience();
    sequence_->ws.learner.reset();
  } else {
    Experience e = fresh_experience();
    SarsaTeam learner = make_learner(*this);
    read_experience(doc, in, robot_, e, learner.agents(), kFormatVersion);
    sequence_->experience = std::move(e);
    sequence_->ws.learner = std::move(learner);
  }
}

std::string Solver::to_json() const {
  RobotState robot;
  try {
    robot = robot_state(robot_);
  } catch (const std::invalid_argument& e) {
    fail("the robot '", robot_.name(), "' cannot be saved (", e.what(), ")");
  }
  std::ostringstream out;
  out << "{\"format\":" << json::quote(kFormat) << ",\"version\":" << kFormatVersion
      << ",\"marl_ik_cpp\":" << json::quote(MARL_IK_VERSION) << ",\"robot\":{\"model_kind\":"
      << json::quote(robot.model_kind) << ",\"content\":" << json::quote(robot.content)
      << ",\"name\":" << json::quote(robot.name) << ",\"lower\":" << numbers(robot.lower)
      << ",\"upper\":" << numbers(robot.upper) << ",\"rest\":" << numbers(robot.rest)
      << ",\"locked\":" << strings(robot.locked) << ",\"fingerprint\":" << json::quote(robot_.fingerprint())
      << "},\"config\":" << marl_ik::to_json(config_) << ",\"experience\":" << experience_json() << "}\n";
  return out.str();
}

Solver Solver::from_json(const std::string& text, const std::string& source) {
  try {
    return from_document(text, source);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(json::printable(e.what()));  // a message quoting the file stays valid UTF-8
  } catch (const std::runtime_error& e) {  // the robot's URDF errors quote the parser
    if (typeid(e) != typeid(std::runtime_error)) throw;
    throw std::runtime_error(json::printable(e.what()));
  }
}

Solver Solver::from_document(const std::string& text, const std::string& source) {
  const json::Reader in(source);
  const json::Value doc = json::parse(text, source, kParseBytesPerByte);
  if (doc.type != json::Value::Type::Object || !doc.find("format") ||
      doc.find("format")->type != json::Value::Type::String || doc.find("format")->string != kFormat) {
    in.fail("not a solver saved by marl_ik_cpp (\"format\" is not \"" + std::string(kFormat) + "\")");
  }
  const double version = in.number(in.field(doc, "version"), "version");
  if (version != 1 && version != kFormatVersion) {
    in.fail("version " + json::number(version) + " is not 1 or " + std::to_string(kFormatVersion));
  }
  const json::Value& r = in.field(doc, "robot");
  RobotState state;
  state.model_kind = in.string(in.field(r, "model_kind"), "robot.model_kind");
  state.content = in.string(in.field(r, "content"), "robot.content");
  state.name = in.string(in.field(r, "name"), "robot.name");
  state.lower = read_vector(in, in.field(r, "lower"), "robot.lower");
  state.upper = read_vector(in, in.field(r, "upper"), "robot.upper", state.lower.size());
  state.rest = read_vector(in, in.field(r, "rest"), "robot.rest", state.lower.size());
  state.locked = in.strings(in.field(r, "locked"), "robot.locked", "a list of joint names");
  const Robot robot = robot_from_state(state);
  const std::string fingerprint = in.string(in.field(r, "fingerprint"), "robot.fingerprint");
  if (robot.fingerprint() != fingerprint) {
    in.fail("the robot rebuilt from the file has fingerprint " + robot.fingerprint() + ", the file says " +
           fingerprint);
  }
  Solver solver(robot, config_of(in.field(doc, "config"), in, static_cast<int>(version)));
  const json::Value& ex = in.field(doc, "experience");
  if (ex.type != json::Value::Type::Null) {
    solver.sequence_ = std::make_unique<Sequence>(solver);
    read_experience(ex, in, robot, solver.sequence_->experience, solver.sequence_->ws.learner.agents(),
                    static_cast<int>(version));
  }
  return solver;
}

void Solver::save(const std::string& path) const {
  OutputFile::check(path, "solver file");  // before the text is made: a bad path fails at once
  const std::string text = to_json();
  if (text.size() > kMaxFileBytes) {
    fail("solver file '", path, "': the solver's text has ", text.size(), " bytes, more than the ", kMaxFileBytes,
         " that load() accepts (Solver::kMaxFileBytes); lower memory_capacity or forget() first");
  }
  OutputFile file(path, "solver file");
  file.write(text);
  file.commit();
}

Solver Solver::load(const std::string& path) { return from_json(read_solver_text(path), path); }

}  // namespace marl_ik
