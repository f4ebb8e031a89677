#include "marl_ik/memory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "validation.hpp"

namespace marl_ik {

namespace {
/// Shells searched around the target's cell before the search scans every cell.
constexpr long long kMaxShells = 8;
}  // namespace

std::size_t ObservationMemory::KeyHash::operator()(const Key& k) const {
  auto mix = [](unsigned long long v) {
    v ^= v >> 33;
    v *= 0xff51afd7ed558ccdULL;
    v ^= v >> 33;
    return v;
  };
  return static_cast<std::size_t>(mix(static_cast<unsigned long long>(k.x)) ^
                                  (mix(static_cast<unsigned long long>(k.y)) << 1) ^
                                  (mix(static_cast<unsigned long long>(k.z)) << 2));
}

ObservationMemory::ObservationMemory(double cell, std::size_t capacity) : cell_(cell), capacity_(capacity) {
  if (!(std::isfinite(cell) && cell > 0.0)) detail::fail("memory cell must be finite and > 0, got ", cell);
  if (capacity < 1) detail::fail("memory capacity must be >= 1, got ", capacity);
}

ObservationMemory::Key ObservationMemory::key(const Eigen::Vector3d& p) const {
  // Clamped so that the cast is defined for any finite tip (callers keep tips within
  // Robot::kMaxReach; the cells beyond 2^62 are one cell each way).
  auto c = [&](double v) { return static_cast<long long>(std::clamp(std::floor(v / cell_), -0x1p62, 0x1p62)); };
  return {c(p.x()), c(p.y()), c(p.z())};
}

void ObservationMemory::add(const Eigen::VectorXd& q, const Eigen::Vector3d& p) {
  items_.push_back({q, p, Eigen::MatrixXd()});
  while (items_.size() > capacity_) {
    const Remembered& old = items_.front();
    if (old.jacobian.cols() > 0) {
      auto it = grid_.find(key(old.p));
      if (it != grid_.end()) {
        auto& ids = it->second;
        ids.erase(std::find(ids.begin(), ids.end(), first_id_));
        if (ids.empty()) grid_.erase(it);
      }
    }
    items_.pop_front();
    ++first_id_;
  }
}

void ObservationMemory::annotate_newest(const Eigen::MatrixXd& jacobian) {
  if (items_.empty() || jacobian.cols() == 0) return;
  Remembered& r = items_.back();
  const bool indexed = r.jacobian.cols() > 0;
  r.jacobian = jacobian;
  if (!indexed) grid_[key(r.p)].push_back(added() - 1);
}

std::vector<std::size_t> ObservationMemory::nearest(const Eigen::Vector3d& target, std::size_t k) const {
  std::vector<std::pair<double, long long>> best;  // (squared distance, id), at most k, sorted
  if (k == 0 || grid_.empty()) return {};
  auto offer = [&](long long id) {
    const double d = (items_[static_cast<std::size_t>(id - first_id_)].p - target).squaredNorm();
    if (best.size() == k && d >= best.back().first) return;
    best.insert(std::upper_bound(best.begin(), best.end(), std::make_pair(d, id)), {d, id});
    if (best.size() > k) best.pop_back();
  };
  const Key c = key(target);
  bool complete = false;
  for (long long r = 0; r <= kMaxShells; ++r) {
    // The cells at Chebyshev distance r from the target's cell.
    for (long long dx = -r; dx <= r; ++dx) {
      for (long long dy = -r; dy <= r; ++dy) {
        for (long long dz = -r; dz <= r; ++dz) {
          if (std::max({std::llabs(dx), std::llabs(dy), std::llabs(dz)}) != r) continue;
          auto it = grid_.find({c.x + dx, c.y + dy, c.z + dz});
          if (it == grid_.end()) continue;
          for (const long long id : it->second) offer(id);
        }
      }
    }
    // Any tip outside these shells is at least r cells away.
    const double reach = static_cast<double>(r) * cell_;
    if (best.size() == k && best.back().first <= reach * reach) {
      complete = true;
      break;
    }
  }
  if (!complete) {  // sparse near the target: every indexed observation
    best.clear();
    for (const auto& [cell, ids] : grid_) {
      for (const long long id : ids) offer(id);
    }
  }
  std::vector<std::size_t> out;
  out.reserve(best.size());
  for (const auto& b : best) out.push_back(static_cast<std::size_t>(b.second - first_id_));
  return out;
}

void ObservationMemory::clear() {
  first_id_ += static_cast<long long>(items_.size());
  items_.clear();
  grid_.clear();
}

}  // namespace marl_ik
