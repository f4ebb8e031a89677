#pragma once
/// \file reward.hpp
/// The global reward shared by every agent (section II B of the paper).

#include <cmath>

namespace marl_ik {

/// r = 0 inside the target radius, otherwise -ceil((d - radius) / quantum):
/// a negative reward that grows in steps of one quantum with the distance.
struct Reward {
  double target_radius = 0.008;  ///< [m] the goal sphere
  double quantum = 0.001;        ///< [m] distance per reward level

  /// Reward for a tip at `distance` [m] from the target.
  double operator()(double distance) const {
    if (distance <= target_radius) return 0.0;
    return -std::ceil((distance - target_radius) / quantum);
  }
};

}  // namespace marl_ik
