#include "marl_ik/config.hpp"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <type_traits>

#include "marl_ik/log.hpp"
#include "marl_ik/robot.hpp"
#include "validation.hpp"

namespace marl_ik {

using detail::fail;

// --------------------------------------------------------------------------- presets

SolverConfig SolverConfig::paper_planar() {
  SolverConfig c;  // the defaults are Table 1
  return c;
}

SolverConfig SolverConfig::paper_baxter() {
  SolverConfig c;
  c.tilings = 4;
  c.tiles = {30, 6, 20};
  // Vague points, chosen by measurement (docs/algorithm.md): ranges estimated
  // from FK (the paper's theta in [0, 46] deg does not hold the arm's reach about
  // the shoulder) and asymmetric offsets (Sutton & Barto 9.5.4).
  c.offsets = OffsetMode::Asymmetric;
  c.ranges = RangeMode::Estimate;
  c.r_min = 0.0;
  c.r_max = 1.0;
  c.theta_min = 0.0;
  c.theta_max = 46.0 * M_PI / 180.0;
  c.actions = {-0.175, -0.0349, -0.0175, -0.00873, 0.0, 0.00873, 0.0175, 0.0349, 0.175};
  // Beyond the paper, measured (docs/algorithm.md, "Precision"): its largest action is twice
  // the planar arm's, so the approach doubles the actions where the planar preset quadruples them.
  c.approach_action_scale = 2.0;
  return c;
}

namespace {

/// Table 3's increments relative to its largest one (0.175 rad): 1, 1/5, 1/10, 1/20 and 0.
constexpr double kBaxterSteps[] = {-1.0, -0.2, -0.1, -0.05, 0.0, 0.05, 0.1, 0.2, 1.0};
/// The largest increment of fitted_to(), relative to the narrowest actuator range.
constexpr double kContinuumStepFraction = 0.175 / M_PI;
/// An actuator range below this fraction of the widest one is degenerate (fitted_to).
constexpr double kDegenerateFraction = 0.01;

/// The 3-D preset for an arm that is not a KDL chain (continuum arms, functions):
/// Table 3's learner, tiles and asymmetric offsets, with the action set scaled to the
/// actuators; ranges estimated (functions: given, from the reach). Measured with
/// scripts/measure_continuum.py (docs/arms.md).
SolverConfig fitted_to(const Robot& robot) {
  SolverConfig c = SolverConfig::paper_baxter();
  // The increments scale with the narrowest actuator range: Table 3's largest step is
  // 0.175 rad, 5.6 % of pi; a tendon arm's actuators are lengths in metres. A degenerate
  // range (below kDegenerateFraction of the widest) is left out, with a warning: that
  // joint's steps are clamped at its limits, so it is nearly locked, and the others keep
  // steps of their own size (it used to shrink every joint's steps to its own range).
  double widest = 0.0;
  for (const int j : robot.active_joints()) widest = std::max(widest, robot.upper()[j] - robot.lower()[j]);
  double span = INFINITY;
  for (const int j : robot.active_joints()) {
    const double range = robot.upper()[j] - robot.lower()[j];
    if (range < kDegenerateFraction * widest) {
      std::ostringstream message;
      message.precision(6);
      message << "robot '" << robot.name() << "': joint '" << robot.joint_names()[j] << "' has a range of " << range
              << ", less than " << 100 * kDegenerateFraction << " % of the widest (" << widest
              << "): SolverConfig::for_robot sizes the actions by the other joints, and this one moves only between "
                 "its limits (nearly locked); lock it if it should not move";
      log_message(LogLevel::Warning, message.str());
      continue;
    }
    span = std::min(span, range);
  }
  if (!(span > 0.0) || !std::isfinite(span)) span = M_PI;
  const double largest = kContinuumStepFraction * span;
  c.actions.clear();
  for (const double f : kBaxterSteps) c.actions.push_back(f * largest);
  // The precise pipeline, measured on the continuum presets (docs/algorithm.md, "Precision"):
  // hand over at 15 % of the reach, after an approach with four times the actions.
  c.handover_radius = 0.15 * robot.reach();
  c.approach_action_scale = 4.0;
  // Oriented targets: a radian weighs a quarter of the reach (measured on the continuum
  // presets and the URDF arms, docs/pose.md).
  if (robot.reach() > 0.0) c.orientation_scale = 0.25 * robot.reach();
  if (robot.model().kind() == "function") {
    // A function may move real hardware: building the solver must not call it the
    // 4097 times of an estimate. R spans [0, reach] about origin, theta all of [0, pi].
    c.ranges = RangeMode::Given;
    c.r_min = 0.0;
    c.r_max = robot.reach() > 0.0 ? robot.reach() : 1.0;
    c.theta_min = 0.0;
    c.theta_max = M_PI;
  }
  return c;
}

}  // namespace

SolverConfig SolverConfig::for_robot(const Robot& robot) {
  if (robot.is_planar()) {
    SolverConfig c = paper_planar();
    // r_max is the arm's reach; the preset's 1 m stays for the paper's 1 m arm, whose
    // reach is 1 m up to rounding, so that its config is exactly Table 1.
    if (std::abs(robot.reach() - c.r_max) > 1e-9 * c.r_max) {
      c.handover_radius *= robot.reach() / c.r_max;  // 20 % of the reach, as for the 1 m arm
      c.r_max = robot.reach();
    }
    return c;
  }
  if (robot.model().kind() == "kdl_chain") return paper_baxter();
  return fitted_to(robot);
}

// --------------------------------------------------------------------------- rules

namespace rule {

void check(const char* name, int value, const AtLeast& r) {
  if (value < r.min) fail(name, " must be >= ", r.min, ", got ", value);
  if (value > r.max) fail(name, " must be <= ", r.max, ", got ", value);
}

void check(const char* name, const std::array<int, 3>& value, const EachAtLeast& r) {
  static const char* const dims[3] = {"n_r", "n_phi", "n_theta"};
  for (int i = 0; i < 3; ++i) {
    if (value[i] < r.min) {
      if (std::string(name) == "tiles") fail(name, "[", i, "] (", dims[i], ") must be >= ", r.min, ", got ", value[i]);
      fail(name, "[", i, "] must be >= ", r.min, ", got ", value[i]);
    }
  }
}

void check(const char* name, double value, const Interval& r) {
  detail::require_finite(name, value);
  if ((r.lo_open ? value <= r.lo : value < r.lo) || (r.hi_open ? value >= r.hi : value > r.hi)) {
    fail(name, " must be in ", r.lo_open ? "(" : "[", r.lo, ", ", r.hi, r.hi_open ? ")" : "]", ", got ", value);
  }
}

void check(const char* name, double value, const Positive&) {
  detail::require_finite(name, value);
  if (value <= 0.0) fail(name, " must be > 0, got ", value);
}

void check(const char* name, double value, const AtLeastNumber& r) {
  detail::require_finite(name, value);
  if (value <= 0.0) fail(name, " must be > 0, got ", value);
  if (value < r.min) {
    std::ostringstream min;
    min << r.min;  // "1e-12", not 17 digits
    fail(name, " must be >= ", min.str(), " (", r.why, "), got ", value);
  }
}

void check(const char* name, double value, const NonNegative& r) {
  detail::require_finite(name, value);
  if (value < 0.0) {
    if (r.zero_means) fail(name, " must be >= 0 (0 = ", r.zero_means, "), got ", value);
    fail(name, " must be >= 0, got ", value);
  }
}

void check(const char* name, const std::vector<double>& value, const Increments&) {
  if (value.empty()) fail(name, " must not be empty");
  for (std::size_t i = 0; i < value.size(); ++i) {
    detail::require_finite(std::string(name) + "[" + std::to_string(i) + "]", value[i]);
    for (std::size_t j = 0; j < i; ++j) {
      if (value[j] == value[i]) fail(name, "[", i, "] = ", value[i], " duplicates ", name, "[", j, "]");
    }
  }
}

}  // namespace rule

void SolverConfig::validate() const {
  visit_fields([this](const auto& f) { rule::check(f.name, this->*(f.member), f.rule); });
  // Rules between fields: checked here, when the config is used, so that the
  // order of assignments never matters.
  if (ranges == RangeMode::Given) {
    if (r_max <= r_min) fail("r_max must be > r_min (", r_min, "), got ", r_max);
    if (theta_max <= theta_min) fail("theta_max must be > theta_min (", theta_min, "), got ", theta_max);
  }
}

// --------------------------------------------------------------------------- enums

namespace {

template <typename E>
struct EnumNames;
template <>
struct EnumNames<TraceMode> {
  static constexpr std::pair<TraceMode, const char*> values[] = {{TraceMode::Accumulating, "accumulating"},
                                                                 {TraceMode::Replacing, "replacing"}};
};
template <>
struct EnumNames<OffsetMode> {
  static constexpr std::pair<OffsetMode, const char*> values[] = {{OffsetMode::Uniform, "uniform"},
                                                                  {OffsetMode::Asymmetric, "asymmetric"}};
};
template <>
struct EnumNames<RangeMode> {
  static constexpr std::pair<RangeMode, const char*> values[] = {{RangeMode::Given, "given"},
                                                                 {RangeMode::Estimate, "estimate"}};
};

template <>
struct EnumNames<SolveMode> {
  static constexpr std::pair<SolveMode, const char*> values[] = {
      {SolveMode::Paper, "paper"}, {SolveMode::Precise, "precise"}, {SolveMode::Auto, "auto"}};
};

template <typename E>
std::string enum_name(E value) {
  for (const auto& [v, name] : EnumNames<E>::values) {
    if (v == value) return name;
  }
  return "unknown";
}

template <typename E>
E parse_enum(const std::string& text, const std::string& field) {
  std::string names;
  for (const auto& [v, name] : EnumNames<E>::values) {
    if (text == name) return v;
    names += (names.empty() ? "'" : ", '") + std::string(name) + "'";
  }
  fail(field, " must be one of ", names, ", got '", text, "'");
}

}  // namespace

std::string to_string(TraceMode mode) { return enum_name(mode); }
std::string to_string(OffsetMode mode) { return enum_name(mode); }
std::string to_string(RangeMode mode) { return enum_name(mode); }
std::string to_string(SolveMode mode) { return enum_name(mode); }
TraceMode parse_trace_mode(const std::string& text, const std::string& field) {
  return parse_enum<TraceMode>(text, field);
}
OffsetMode parse_offset_mode(const std::string& text, const std::string& field) {
  return parse_enum<OffsetMode>(text, field);
}
RangeMode parse_range_mode(const std::string& text, const std::string& field) {
  return parse_enum<RangeMode>(text, field);
}
SolveMode parse_solve_mode(const std::string& text, const std::string& field) {
  return parse_enum<SolveMode>(text, field);
}

// --------------------------------------------------------------------------- text and JSON

namespace {

std::string trim(const std::string& text) {
  const char* space = " \t\r\n";
  const auto first = text.find_first_not_of(space);
  if (first == std::string::npos) return "";
  return text.substr(first, text.find_last_not_of(space) - first + 1);
}

[[noreturn]] void bad_text(const std::string& field, const char* expected, const std::string& text) {
  fail(field, " must be ", expected, ", got '", text, "'");
}

double parse_number(const std::string& field, const std::string& text) {
  const std::string t = trim(text);
  char* end = nullptr;
  errno = 0;
  const double v = t.empty() ? 0.0 : std::strtod(t.c_str(), &end);
  if (t.empty() || end != t.c_str() + t.size() || (errno == ERANGE && std::isinf(v))) {
    bad_text(field, "a number", text);
  }
  return v;
}

long long parse_integer(const std::string& field, const std::string& text) {
  const std::string t = trim(text);
  char* end = nullptr;
  errno = 0;
  const long long v = t.empty() ? 0 : std::strtoll(t.c_str(), &end, 10);
  if (t.empty() || end != t.c_str() + t.size()) bad_text(field, "an integer", text);
  if (errno == ERANGE || v < INT_MIN || v > INT_MAX) bad_text(field, "an integer within 32 bits", text);
  return v;
}

/// "1,2,3" or "[1, 2, 3]" -> the trimmed items.
std::vector<std::string> list_items(const std::string& text) {
  std::string t = trim(text);
  if (t.size() >= 2 && t.front() == '[' && t.back() == ']') t = t.substr(1, t.size() - 2);
  std::vector<std::string> items;
  if (trim(t).empty()) return items;
  std::stringstream in(t);
  std::string item;
  while (std::getline(in, item, ',')) items.push_back(trim(item));
  if (!t.empty() && t.back() == ',') items.push_back("");
  return items;
}

std::string unquote(const std::string& text) {
  const std::string t = trim(text);
  if (t.size() >= 2 && ((t.front() == '"' && t.back() == '"') || (t.front() == '\'' && t.back() == '\''))) {
    return t.substr(1, t.size() - 2);
  }
  return t;
}

void from_text(const std::string& field, const std::string& text, int& out) {
  out = static_cast<int>(parse_integer(field, text));
}
void from_text(const std::string& field, const std::string& text, double& out) {
  out = parse_number(field, text);
}
void from_text(const std::string& field, const std::string& text, bool& out) {
  const std::string t = trim(text);
  if (t == "true" || t == "True" || t == "1") {
    out = true;
  } else if (t == "false" || t == "False" || t == "0") {
    out = false;
  } else {
    bad_text(field, "true or false", text);
  }
}
void from_text(const std::string& field, const std::string& text, std::array<int, 3>& out) {
  const auto items = list_items(text);
  if (items.size() != 3) bad_text(field, "3 integers (e.g. 40,24,1)", text);
  for (int i = 0; i < 3; ++i) out[i] = static_cast<int>(parse_integer(field + "[" + std::to_string(i) + "]", items[i]));
}
void from_text(const std::string& field, const std::string& text, std::vector<double>& out) {
  out.clear();
  const auto items = list_items(text);
  for (std::size_t i = 0; i < items.size(); ++i) out.push_back(parse_number(field + "[" + std::to_string(i) + "]", items[i]));
}
void from_text(const std::string& field, const std::string& text, TraceMode& out) {
  out = parse_trace_mode(unquote(text), field);
}
void from_text(const std::string& field, const std::string& text, OffsetMode& out) {
  out = parse_offset_mode(unquote(text), field);
}
void from_text(const std::string& field, const std::string& text, RangeMode& out) {
  out = parse_range_mode(unquote(text), field);
}
void from_text(const std::string& field, const std::string& text, SolveMode& out) {
  out = parse_solve_mode(unquote(text), field);
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

std::string to_json_value(int v) { return std::to_string(v); }
std::string to_json_value(double v) { return json_number(v); }
std::string to_json_value(bool v) { return v ? "true" : "false"; }
std::string to_json_value(const std::array<int, 3>& v) {
  return "[" + std::to_string(v[0]) + "," + std::to_string(v[1]) + "," + std::to_string(v[2]) + "]";
}
std::string to_json_value(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? "," : "") + json_number(v[i]);
  return out + "]";
}
template <typename E, typename = std::enable_if_t<std::is_enum_v<E>>>
std::string to_json_value(E v) {
  return "\"" + to_string(v) + "\"";
}

}  // namespace

std::vector<std::string> config_field_names() {
  std::vector<std::string> names;
  SolverConfig::visit_fields([&](const auto& f) { names.emplace_back(f.name); });
  return names;
}

void set_config_field(SolverConfig& config, const std::string& name, const std::string& text) {
  const std::string key = name == "lambda" ? "lambda_" : name;
  bool found = false;
  SolverConfig::visit_fields([&](const auto& f) {
    if (found || key != f.name) return;
    found = true;
    auto value = config.*(f.member);
    from_text(f.name, text, value);
    rule::check(f.name, value, f.rule);
    config.*(f.member) = value;
  });
  if (!found) {
    std::string names;
    for (const auto& n : config_field_names()) names += (names.empty() ? "" : ", ") + n;
    fail("SolverConfig has no field '", name, "'; fields: ", names);
  }
}

std::string to_json(const SolverConfig& config) {
  std::string out = "{";
  SolverConfig::visit_fields([&](const auto& f) {
    out += (out.size() > 1 ? ",\"" : "\"") + std::string(f.name) + "\":" + to_json_value(config.*(f.member));
  });
  return out + "}";
}

}  // namespace marl_ik
