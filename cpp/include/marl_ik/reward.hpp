#pragma once
/// \file reward.hpp
/// The global reward shared by every agent (section II B of the paper).

#include <cmath>
#include <stdexcept>
#include <string>

namespace marl_ik {

/// r = 0 inside the target radius, otherwise -ceil((d - radius) / quantum):
/// a negative reward that grows in steps of one quantum with the distance.
struct Reward {
  double target_radius = 0.008;  ///< [m] the goal sphere
  double quantum = 0.001;        ///< [m] distance per reward level

  /// Throws std::invalid_argument unless both fields are finite and > 0.
  void validate() const {
    if (!(std::isfinite(target_radius) && target_radius > 0.0))
      throw std::invalid_argument("target_radius must be finite and > 0, got " + std::to_string(target_radius));
    if (!(std::isfinite(quantum) && quantum > 0.0))
      throw std::invalid_argument("quantum must be finite and > 0, got " + std::to_string(quantum));
  }

  /// The goal test: the tip is inside the target radius (where the reward is 0).
  bool reached(double distance) const { return distance <= target_radius; }

  /// Reward for a tip at `distance` [m] from the target.
  double operator()(double distance) const {
    if (distance <= target_radius) return 0.0;
    return -std::ceil((distance - target_radius) / quantum);
  }
};

}  // namespace marl_ik
