#include "marl_ik/config.hpp"

#include <algorithm>
#include <cmath>

#include "validation.hpp"

namespace marl_ik {

using detail::fail;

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
  return c;
}

namespace {

void require_in(const char* field, double v, double lo, double hi, bool lo_open) {
  detail::require_finite(field, v);
  if ((lo_open ? v <= lo : v < lo) || v > hi) {
    fail(field, " must be in ", lo_open ? "(" : "[", lo, ", ", hi, "], got ", v);
  }
}

void require_at_least(const char* field, long long v, long long lo) {
  if (v < lo) fail(field, " must be >= ", lo, ", got ", v);
}

}  // namespace

void SolverConfig::validate() const {
  require_at_least("tilings", tilings, 1);
  require_at_least("tiles[0] (n_r)", tiles[0], 1);
  require_at_least("tiles[1] (n_phi)", tiles[1], 1);
  require_at_least("tiles[2] (n_theta)", tiles[2], 1);
  if (ranges == RangeMode::Given) {
    detail::require_finite("r_min", r_min);
    detail::require_finite("r_max", r_max);
    if (r_min < 0.0) fail("r_min must be >= 0, got ", r_min);
    if (r_max <= r_min) fail("r_max must be > r_min (", r_min, "), got ", r_max);
    require_in("theta_min", theta_min, 0.0, M_PI, false);
    require_in("theta_max", theta_max, 0.0, M_PI, false);
    if (theta_max <= theta_min) fail("theta_max must be > theta_min (", theta_min, "), got ", theta_max);
  }
  require_in("alpha", alpha, 0.0, 1.0, true);
  require_in("epsilon", epsilon, 0.0, 1.0, false);
  require_in("lambda", lambda, 0.0, 1.0, false);
  require_in("gamma", gamma, 0.0, 1.0, false);
  require_in("trace_cutoff", trace_cutoff, 0.0, 1.0, true);
  if (actions.empty()) fail("actions must not be empty");
  for (std::size_t i = 0; i < actions.size(); ++i) {
    detail::require_finite("actions[" + std::to_string(i) + "]", actions[i]);
    for (std::size_t j = 0; j < i; ++j) {
      if (actions[j] == actions[i]) {
        fail("actions[", i, "] = ", actions[i], " duplicates actions[", j, "]");
      }
    }
  }
  require_at_least("episodes", episodes, 1);
  require_at_least("steps", steps, 1);
  detail::require_finite("target_radius", target_radius);
  if (target_radius <= 0.0) fail("target_radius must be > 0, got ", target_radius);
  detail::require_finite("reward_quantum", reward_quantum);
  if (reward_quantum <= 0.0) fail("reward_quantum must be > 0, got ", reward_quantum);
  require_at_least("greedy_after", greedy_after, 1);
  require_at_least("attempts", attempts, 1);
  detail::require_finite("divergence_limit", divergence_limit);
  if (divergence_limit <= 0.0) fail("divergence_limit must be > 0, got ", divergence_limit);
  detail::require_finite("max_seconds", max_seconds);
  if (max_seconds < 0.0) fail("max_seconds must be >= 0 (0 = no limit), got ", max_seconds);
}

std::string to_string(TraceMode mode) {
  return mode == TraceMode::Accumulating ? "accumulating" : "replacing";
}
std::string to_string(OffsetMode mode) {
  return mode == OffsetMode::Uniform ? "uniform" : "asymmetric";
}
std::string to_string(RangeMode mode) { return mode == RangeMode::Given ? "given" : "estimate"; }

}  // namespace marl_ik
