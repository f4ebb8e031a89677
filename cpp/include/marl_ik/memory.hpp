#pragma once
/// \file memory.hpp
/// What the arm has shown a solver: every observation of solve_sequence (pose, tip, and
/// the controller's Jacobian estimate there when it had one), with a grid index over the
/// tips, so that the observations nearest a new target are found in time that does not
/// grow with the memory. Bounded: beyond `capacity` observations the oldest are forgotten.

#include <Eigen/Core>

#include <cstddef>
#include <deque>
#include <unordered_map>
#include <vector>

namespace marl_ik {

/// One remembered observation.
struct Remembered {
  Eigen::VectorXd q;          ///< pose [rad or m], size n_joints
  Eigen::Vector3d p;          ///< observed tip [m]
  Eigen::MatrixXd jacobian;   ///< the controller's estimate there, dims x n_active (0 columns: none)
};

/// A bounded memory of observations with a uniform grid over the tips.
class ObservationMemory {
 public:
  /// The default capacity [observations]: 200,000 (about 50 MB for a 6-joint arm).
  static constexpr std::size_t kDefaultCapacity = 200000;

  /// `cell` [m]: the grid's cell size (e.g. 1/16 of the reach), > 0; `capacity` >= 1.
  explicit ObservationMemory(double cell = 0.01, std::size_t capacity = kDefaultCapacity);

  /// Remembers an observation (forgetting the oldest beyond capacity()).
  void add(const Eigen::VectorXd& q, const Eigen::Vector3d& p);
  /// Attaches a Jacobian estimate to the newest observation.
  void annotate_newest(const Eigen::MatrixXd& jacobian);
  /// Indices (for at()) of up to k observations with a Jacobian whose tips are nearest
  /// `target` [m], nearest first.
  std::vector<std::size_t> nearest(const Eigen::Vector3d& target, std::size_t k) const;

  /// Observations held, at most capacity().
  std::size_t size() const { return items_.size(); }
  std::size_t capacity() const { return capacity_; }
  double cell() const { return cell_; }
  /// Observation i, 0 the oldest held.
  const Remembered& at(std::size_t i) const { return items_[i]; }
  /// Observations ever added (forgotten ones included).
  long long added() const { return first_id_ + static_cast<long long>(items_.size()); }
  /// Forgets everything.
  void clear();

 private:
  struct Key {
    long long x, y, z;
    bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const;
  };
  Key key(const Eigen::Vector3d& p) const;

  double cell_;
  std::size_t capacity_;
  std::deque<Remembered> items_;
  long long first_id_ = 0;  // id of items_.front(); ids grow by one per add
  std::unordered_map<Key, std::vector<long long>, KeyHash> grid_;  // ids of observations with a Jacobian
};

}  // namespace marl_ik
