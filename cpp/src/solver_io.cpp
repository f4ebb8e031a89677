// Solver::save / load and the JSON of a solver and of its experience (solver.hpp).

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <sstream>

#include "marl_ik/errors.hpp"
#include "marl_ik/robot_spec.hpp"
#include "json.hpp"
#include "solver_internal.hpp"
#include "validation.hpp"

namespace marl_ik {

namespace {

namespace json = detail::json;
using detail::fail;

constexpr const char* kFormat = "marl_ik_cpp.solver";
constexpr int kFormatVersion = 1;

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
std::string matrix(const Eigen::Matrix3Xd& m) {  // rows of a 3 x n matrix
  std::string out = "[";
  for (int r = 0; r < 3; ++r) out += (r ? "," : "") + numbers(Eigen::VectorXd(m.row(r).transpose()));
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

/// Three rows of `cols` numbers as a 3 x cols matrix.
Eigen::Matrix3Xd read_matrix(const json::Reader& in, const json::Value& v, const std::string& what, int cols) {
  const auto& rows = in.list(v, what);
  if (rows.size() != 3) in.fail(what + " must have 3 rows");
  Eigen::Matrix3Xd out(3, cols);
  for (int r = 0; r < 3; ++r) out.row(r) = read_vector(in, rows[static_cast<std::size_t>(r)], what, cols).transpose();
  return out;
}

/// A JSON number as set_config_field's text: whole numbers without a fraction (integer
/// fields take only those), others in their shortest exact form.
std::string number_text(double x) {
  if (x == std::floor(x) && std::abs(x) < 9007199254740992.0) return std::to_string(static_cast<long long>(x));
  return json::number(x);
}

/// The config's JSON object (to_json) back, field by field through set_config_field.
SolverConfig config_of(const json::Value& v, const json::Reader& in) {
  if (v.type != json::Value::Type::Object) in.fail("\"config\" must be an object");
  SolverConfig c;
  for (const auto& [name, value] : v.object) {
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

void write_file(const std::string& path, const std::string& text) {
  static std::atomic<unsigned> counter{0};
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write the solver file '" + path + "'");
    out << text;
    out.close();
    if (!out) {
      std::remove(tmp.c_str());
      throw std::runtime_error("cannot write the solver file '" + path + "'");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write the solver file '" + path + "'");
  }
}

}  // namespace

std::string Solver::experience_json() const {
  if (!sequence_) return "null";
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
        << ",\"tip\":" << numbers(s.tip);
    if (s.jacobian.cols() > 0) out << ",\"jacobian\":" << matrix(s.jacobian);
    out << "}";
  }
  out << "],\"learners\":[";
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

/// The experience of experience_json() into a fresh one for `robot` (learners from `seq`).
void read_experience(const json::Value& ex, const json::Reader& in, const Robot& robot, Experience& e,
                     std::vector<JointAgent>& agents) {
  const int n = robot.n_joints(), n_active = robot.n_active();
  e = Experience{};
  e.arm_known = in.boolean(in.field(ex, "arm_known"), "experience.arm_known");
  if (e.arm_known) {
    e.q = read_vector(in, in.field(ex, "q"), "experience.q", n);
    e.tip = read_vector(in, in.field(ex, "tip"), "experience.tip", 3);
  }
  if (const json::Value* t = ex.find("rest_tip")) {
    e.rest_tip = read_vector(in, *t, "experience.rest_tip", 3);
    e.rest_tip_known = true;
  }
  if (const json::Value* j = ex.find("jacobian")) e.jacobian = read_matrix(in, *j, "experience.jacobian", n_active);
  for (const json::Value& s : in.list(in.field(ex, "solved"), "experience.solved")) {
    SolvedTarget st;
    st.target = read_vector(in, in.field(s, "target"), "experience.solved[].target", 3);
    st.q = read_vector(in, in.field(s, "q"), "experience.solved[].q", n);
    st.tip = read_vector(in, in.field(s, "tip"), "experience.solved[].tip", 3);
    if (const json::Value* j = s.find("jacobian")) st.jacobian = read_matrix(in, *j, "experience.solved[].jacobian", n_active);
    e.solved.push_back(std::move(st));
  }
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

}  // namespace

void Solver::load_experience(const std::string& text, const std::string& source) {
  const json::Reader in(source);
  const json::Value doc = json::parse(text, source);
  if (!sequence_) sequence_ = std::make_unique<Sequence>(*this);
  std::lock_guard<std::mutex> lock(sequence_->mutex);
  if (doc.type == json::Value::Type::Null) {
    sequence_->experience = Experience{};
    sequence_->ws.learner.reset();
  } else {
    Experience e;
    SarsaTeam learner = make_learner(*this);
    read_experience(doc, in, robot_, e, learner.agents());
    sequence_->experience = std::move(e);
    sequence_->ws.learner = std::move(learner);
  }
  sequence_->ws.finish.reset();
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
  const json::Reader in(source);
  const json::Value doc = json::parse(text, source);
  if (doc.type != json::Value::Type::Object || !doc.find("format") ||
      doc.find("format")->type != json::Value::Type::String || doc.find("format")->string != kFormat) {
    in.fail("not a solver saved by marl_ik_cpp (\"format\" is not \"" + std::string(kFormat) + "\")");
  }
  if (in.number(in.field(doc, "version"), "version") != kFormatVersion) {
    in.fail("version " + json::number(doc.find("version")->number) + " is not " + std::to_string(kFormatVersion));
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
  Solver solver(robot, config_of(in.field(doc, "config"), in));
  const json::Value& ex = in.field(doc, "experience");
  if (ex.type != json::Value::Type::Null) {
    solver.sequence_ = std::make_unique<Sequence>(solver);
    read_experience(ex, in, robot, solver.sequence_->experience, solver.sequence_->ws.learner.agents());
  }
  return solver;
}

void Solver::save(const std::string& path) const { write_file(path, to_json()); }

Solver Solver::load(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw FileNotFoundError(path, "solver file");
  std::stringstream buffer;
  buffer << file.rdbuf();
  return from_json(buffer.str(), path);
}

}  // namespace marl_ik
