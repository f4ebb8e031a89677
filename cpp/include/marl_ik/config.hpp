#pragma once
/// \file config.hpp
/// Every parameter of a solve, with the paper's presets. See docs/algorithm.md
/// for the reading of the paper behind each field.

#include <array>
#include <string>
#include <vector>

#include "marl_ik/agent.hpp"
#include "marl_ik/tile_coder.hpp"

namespace marl_ik {

/// Where the tile coder's spherical ranges come from.
enum class RangeMode {
  Given,     ///< r_min..r_max and theta_min..theta_max below, as the paper enters them by hand
  Estimate,  ///< sampled from the robot's forward kinematics (SphericalRanges::estimate)
};

/// Solver parameters. Plain fields with defaults; validate() names the first bad one.
struct SolverConfig {
  // --- state: tile coding (section II A) ---
  int tilings = 4;                           ///< T, number of offset tilings
  std::array<int, 3> tiles = {40, 24, 1};    ///< tiles per tiling in (R, phi, theta)
  OffsetMode offsets = OffsetMode::Uniform;  ///< tiling displacement
  RangeMode ranges = RangeMode::Given;       ///< where the spherical ranges come from
  double r_min = 0.0;                        ///< [m], RangeMode::Given
  double r_max = 1.0;                        ///< [m], RangeMode::Given
  double theta_min = 0.0;                    ///< [rad], RangeMode::Given
  double theta_max = M_PI;                   ///< [rad], RangeMode::Given

  // --- learning: Sarsa(lambda) (eqs. 3-5) ---
  double alpha = 0.16;    ///< step size per active feature (not divided by T)
  double epsilon = 0.1;   ///< initial exploration rate
  double lambda = 0.9;    ///< trace decay
  double gamma = 1.0;     ///< discount
  TraceMode trace_mode = TraceMode::Replacing;
  double trace_cutoff = 0.01;  ///< traces below this are dropped

  // --- actions ---
  std::vector<double> actions = {-0.087, -0.0349, -0.0175, 0.0, 0.0175, 0.0349, 0.087};  ///< joint increments [rad]

  // --- budget ---
  int episodes = 300;  ///< episodes per target
  int steps = 100;     ///< actions per episode

  // --- reward (section II B) ---
  double target_radius = 0.008;   ///< [m]
  double reward_quantum = 0.001;  ///< [m]

  // --- reward-guided mechanism (section II C, Table 2) ---
  bool reward_guided = true;  ///< start episodes from the best configuration, halve epsilon on each improvement
  int greedy_after = 3;       ///< K: epsilon = 0 once the goal has been reached K times
  bool stop_on_convergence = true;  ///< stop at the first greedy episode that reaches the goal

  // --- beyond the paper ---
  int attempts = 1;  ///< fresh learners (new seeds) tried in turn until one reaches the goal; 1 = the paper

  // --- safety ---
  double divergence_limit = 1e9;  ///< |TD error| above this (or non-finite) ends the solve as Diverged
  double max_seconds = 0.0;       ///< wall-time budget per solve [s]; 0 = none (status TimeLimit)

  /// Table 1 of the paper: the planar 6-DOF arm.
  static SolverConfig paper_planar();
  /// Table 3 of the paper: the Baxter left arm.
  static SolverConfig paper_baxter();

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

std::string to_string(TraceMode mode);
std::string to_string(OffsetMode mode);
std::string to_string(RangeMode mode);

}  // namespace marl_ik
