#pragma once
// Internal helpers that build the project's error messages. Every message names
// the argument or field, the offending value and, for vectors, the index.

#include <Eigen/Core>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace marl_ik::detail {

template <typename... Parts>
[[noreturn]] void fail(const Parts&... parts) {
  std::ostringstream out;
  out.precision(17);
  (out << ... << parts);
  throw std::invalid_argument(out.str());
}

inline void require_size(const std::string& name, Eigen::Index size, Eigen::Index expected) {
  if (size != expected) fail(name, " must have size ", expected, ", got ", size);
}

inline void require_finite(const std::string& name, double value) {
  if (!std::isfinite(value)) fail(name, " must be finite, got ", value);
}

template <typename Derived>
void require_finite(const std::string& name, const Eigen::DenseBase<Derived>& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v(i))) fail(name, "[", i, "] must be finite, got ", v(i));
  }
}

}  // namespace marl_ik::detail
