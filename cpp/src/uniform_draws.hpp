#pragma once
// Portable uniform random numbers for the perturbed arms and the model-based solvers'
// random starts: the same numbers on every platform and standard library.

#include <cstdint>
#include <random>

namespace marl_ik::detail {

/// Uniform draws from one std::mt19937_64 (whose output sequence the standard fixes):
/// the top 53 bits of each output, unlike std::uniform_real_distribution, whose
/// algorithm differs between standard libraries.
class UniformDraws {
 public:
  explicit UniformDraws(std::uint64_t seed) : rng_(seed) {}
  /// In [0, 1).
  double unit() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }
  /// In [-1, 1).
  double symmetric() { return 2.0 * unit() - 1.0; }
  /// In [lo, hi] (lo when they are equal).
  double between(double lo, double hi) { return lo + (hi - lo) * unit(); }

 private:
  std::mt19937_64 rng_;
};

}  // namespace marl_ik::detail
