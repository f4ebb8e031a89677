// The result fields of a solve's best pose (solver_internal.hpp's detail::write_best),
// apart from solver.cpp: the pose, its errors and, under sensor noise, its confirmation.

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "marl_ik/sensing.hpp"
#include "solver_internal.hpp"

namespace marl_ik::detail {

namespace {

/// Why a noisy solve ends not reached, if the noise is the cause: the radius is below what
/// max_confirmations observations can confirm, or the best pose's estimate is near the
/// radius and could not be confirmed; else empty (plain not reached).
std::string unconfirmed_reason(const SolverConfig& c, const Sensing& s, const BestPose& best) {
  std::ostringstream out;
  out.precision(3);
  if (!s.can_confirm(c.target_radius)) {
    out << "sensor_noise = " << c.sensor_noise << " m cannot confirm target_radius = " << c.target_radius
        << " m at confidence " << c.confidence << ": even at the target, max_confirmations = " << c.max_confirmations
        << " observations confirm no radius below about " << s.best_bound() << " m";
    return out.str();
  }
  if (best.observations > 1) {
    out << "not confirmed within target_radius = " << c.target_radius << " m at confidence " << c.confidence
        << ": the best pose's distance is " << best.distance << " +- "
        << c.sensor_noise / std::sqrt(static_cast<double>(best.observations)) << " m over " << best.observations
        << " observations (sensor_noise = " << c.sensor_noise << " m)";
    return out.str();
  }
  return {};
}

/// The result's pose fields from the best pose: q, position, errors, reached (under sensor
/// noise: confirmed, with the estimate's standard error, observations, lost measurements
/// and the reason of an unconfirmed end).
}  // namespace

void write_best(SolveResult& res, const Task& task, const BestPose& best, const SolverConfig& c,
                const Sensing& sensing, long long lost) {
  const bool noisy = c.sensor_noise > 0.0;
  res.q = best.q;
  res.position = best.p;
  res.error = std::isfinite(best.distance) ? best.distance : (best.p - task.target().position).norm();
  res.angle_error = std::isfinite(best.score) ? best.angle : task.angle(TipObservation{best.p, best.R});
  res.rotation = best.R;
  res.oriented = task.oriented();
  res.reached = noisy ? best.confirmed : task.reached(best.distance, best.angle);
  if (noisy) {
    res.error_sd = c.sensor_noise / std::sqrt(static_cast<double>(std::max(best.observations, 1)));
    res.observations_of_final = best.observations;
    res.lost_measurements = lost;
    if (!res.reached && res.status == Status::NotReached) res.reason = unconfirmed_reason(c, sensing, best);
  }
}

}  // namespace marl_ik::detail
