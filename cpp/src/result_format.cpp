#include "marl_ik/result_format.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <utility>
#include <vector>

#include "json.hpp"

namespace marl_ik {

namespace {

template <typename Vector>
std::string spaced(const Vector& v, const char* separator) {
  std::string out;
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? separator : "") + format_double(v[i]);
  return out;
}

std::string millimetres(double metres) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.3f mm", metres * 1000.0);
  return buffer;
}

const char* true_false(bool value) { return value ? "true" : "false"; }

template <typename Vector>
std::string json_list(const Vector& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(v.size()); ++i) {
    out += (i ? "," : "") + detail::json::number(v[i]);
  }
  return out + "]";
}

template <typename Get>
std::string history_list(const std::vector<EpisodeRecord>& h, Get get) {
  std::string out = "[";
  for (std::size_t i = 0; i < h.size(); ++i) out += (i ? "," : "") + get(h[i]);
  return out + "]";
}

}  // namespace

std::string format_double(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string json_quote(const std::string& text) { return detail::json::quote(text); }

std::string to_string(const SolveResult& r, TextLayout layout) {
  std::vector<std::pair<const char*, std::string>> items = {
      {"status", to_string(r.status)},
      {"reached", true_false(r.reached)},
      {"error", millimetres(r.error)},
  };
  if (r.oriented) items.push_back({"angle_error", format_double(r.angle_error * 180.0 / M_PI) + " deg"});
  const bool noisy = r.error_sd > 0.0 || !r.reason.empty();  // sensor noise: the estimate's evidence
  if (noisy) {
    items.push_back({"error_sd", millimetres(r.error_sd)});
    items.push_back({"observations_of_final", std::to_string(r.observations_of_final)});
    if (r.lost_measurements > 0) items.push_back({"lost_measurements", std::to_string(r.lost_measurements)});
    if (!r.reason.empty()) items.push_back({"reason", r.reason});
  }
  if (layout == TextLayout::OneLine) {
    items.push_back({"episodes", std::to_string(r.episodes)});
    items.push_back({"actions", std::to_string(r.actions)});
    items.push_back({"q", "[" + spaced(r.q, ", ") + "] rad or m"});
    items.push_back({"position", "[" + spaced(r.position, ", ") + "] m"});
    std::string out;
    for (const auto& [name, value] : items) out += (out.empty() ? "" : ", ") + std::string(name) + "=" + value;
    return out;
  }
  items.push_back({"q", spaced(r.q, " ") + " [rad or m]"});
  items.push_back({"position", spaced(r.position, " ") + " [m]"});
  items.push_back({"target", spaced(r.target, " ") + " [m]"});
  items.push_back({"episodes", std::to_string(r.episodes)});
  items.push_back({"actions", std::to_string(r.actions)});
  items.push_back({"fk_evaluations", std::to_string(r.fk_evaluations)});
  items.push_back({"goal_hits", std::to_string(r.goal_hits)});
  items.push_back({"attempts", std::to_string(r.attempts)});
  items.push_back({"stages", std::to_string(r.stages)});
  items.push_back({"joint_travel", format_double(r.joint_travel) + " [rad or m]"});
  items.push_back({"target_distance", format_double(r.target_distance) + " [m]"});
  items.push_back({"reach", format_double(r.reach) + " [m]"});
  items.push_back({"seconds", format_double(r.seconds) + " [s]"});
  items.push_back({"history", std::to_string(r.history.size()) + " episodes"});
  std::string out;
  for (const auto& [name, value] : items) {
    std::string label = std::string(name) + ":";
    label.resize(17, ' ');
    out += label + value + "\n";
  }
  return out;
}

std::string to_json(const SolveResult& r, bool history) {
  using detail::json::number;
  std::ostringstream out;
  out << "{\"status\":" << detail::json::quote(to_string(r.status)) << ",\"reached\":" << true_false(r.reached)
      << ",\"error\":" << number(r.error) << ",\"q\":" << json_list(r.q) << ",\"position\":" << json_list(r.position)
      << ",\"target\":" << json_list(r.target) << ",\"episodes\":" << r.episodes << ",\"actions\":" << r.actions
      << ",\"fk_evaluations\":" << r.fk_evaluations << ",\"goal_hits\":" << r.goal_hits
      << ",\"attempts\":" << r.attempts << ",\"stages\":" << r.stages
      << ",\"joint_travel\":" << number(r.joint_travel) << ",\"target_distance\":" << number(r.target_distance)
      << ",\"reach\":" << number(r.reach) << ",\"seconds\":" << number(r.seconds);
  if (r.error_sd > 0.0 || !r.reason.empty()) {
    out << ",\"error_sd\":" << number(r.error_sd) << ",\"observations_of_final\":" << r.observations_of_final
        << ",\"lost_measurements\":" << r.lost_measurements << ",\"reason\":" << detail::json::quote(r.reason);
  }
  if (r.oriented) {
    out << ",\"angle_error\":" << number(r.angle_error) << ",\"rotation\":[";
    for (int i = 0; i < 3; ++i) out << (i ? "," : "") << json_list(Eigen::VectorXd(r.rotation.row(i).transpose()));
    out << "]";
  }
  if (history) {
    const auto& h = r.history;
    out << ",\"history\":{\"accumulated_reward\":"
        << history_list(h, [](const EpisodeRecord& e) { return number(e.accumulated_reward); })
        << ",\"best_reward\":" << history_list(h, [](const EpisodeRecord& e) { return number(e.best_reward); })
        << ",\"steps\":" << history_list(h, [](const EpisodeRecord& e) { return std::to_string(e.steps); })
        << ",\"epsilon\":" << history_list(h, [](const EpisodeRecord& e) { return number(e.epsilon); })
        << ",\"reached_goal\":"
        << history_list(h, [](const EpisodeRecord& e) { return std::string(true_false(e.reached_goal)); })
        << ",\"attempt\":" << history_list(h, [](const EpisodeRecord& e) { return std::to_string(e.attempt); })
        << "}";
  }
  out << "}";
  return out.str();
}

}  // namespace marl_ik
