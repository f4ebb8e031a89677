#include "marl_ik/robot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <set>
#include <sstream>
#include <utility>

#include "marl_ik/pose.hpp"
#include "validation.hpp"

namespace marl_ik {

Eigen::Isometry3d ForwardModelWorkspace::frame(const Eigen::VectorXd&) {
  throw std::logic_error("this forward model gives no tip orientation (ForwardModel::has_orientation() is false)");
}

using detail::fail;

namespace {

std::string join_names(const std::vector<std::string>& names) {
  std::string all;
  for (const auto& j : names) all += (all.empty() ? "" : ", ") + j;
  return all;
}

/// 64-bit FNV-1a: a stable, non-cryptographic hash for fingerprints.
struct Fnv1a {
  uint64_t h = 0xcbf29ce484222325ULL;
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ULL;
  }
  void text(const std::string& s) {
    const uint64_t n = s.size();
    bytes(&n, sizeof n);
    bytes(s.data(), s.size());
  }
  void number(double v) { bytes(&v, sizeof v); }
  template <typename Vector>
  void numbers(const Vector& v) {
    for (Eigen::Index i = 0; i < v.size(); ++i) number(v[i]);
  }
};

void check_limits(const std::vector<std::string>& names, const Eigen::VectorXd& lower,
                  const Eigen::VectorXd& upper, const char* lower_name, const char* upper_name) {
  const auto n = static_cast<Eigen::Index>(names.size());
  detail::require_size(lower_name, lower.size(), n);
  detail::require_size(upper_name, upper.size(), n);
  detail::require_finite(lower_name, lower);
  detail::require_finite(upper_name, upper);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (lower[i] > upper[i]) {
      fail(lower_name, "[", i, "] (", names[i], ") = ", lower[i], " is above ", upper_name, "[", i, "] = ",
           upper[i]);
    }
  }
}

}  // namespace

Robot Robot::from_model(std::shared_ptr<const ForwardModel> model, ArmDescription arm) {
  if (!model) fail("model must not be null");
  const int n = model->n_joints();
  if (n < 1) fail("the model has ", n, " joints; an arm needs at least one");
  if (static_cast<int>(arm.joint_names.size()) != n) {
    fail("joint_names must have size ", n, " (the model's joints), got ", arm.joint_names.size());
  }
  std::set<std::string> seen;
  for (std::size_t i = 0; i < arm.joint_names.size(); ++i) {
    if (arm.joint_names[i].empty()) fail("joint_names[", i, "] must not be empty");
    if (!seen.insert(arm.joint_names[i]).second) {
      fail("joint_names[", i, "] = '", arm.joint_names[i], "' is not unique");
    }
  }
  check_limits(arm.joint_names, arm.lower, arm.upper, "lower", "upper");
  model->check_limits(arm.lower, arm.upper);
  if (arm.dims != 2 && arm.dims != 3) fail("dims must be 2 or 3, got ", arm.dims);
  if (arm.origin) {
    detail::require_finite("origin", *arm.origin);
    if (arm.origin->norm() > kMaxReach) {
      fail("origin must be within ", kMaxReach, " m (Robot::kMaxReach) of the base, got |origin| = ",
           arm.origin->norm(), " m");
    }
  }
  if (arm.dims == 2 && arm.origin && (*arm.origin)[2] != 0.0) {
    fail("origin[2] must be 0 for a planar arm (dims = 2), got ", (*arm.origin)[2]);
  }
  if (arm.reach && !(std::isfinite(*arm.reach) && *arm.reach >= 0.0 && *arm.reach <= kMaxReach)) {
    fail("reach must be finite and in [0, ", kMaxReach, "] m (Robot::kMaxReach), got ", *arm.reach);
  }
  if (arm.reach && *arm.reach == 0.0) {
    fail("reach must be > 0 m: it bounds |tip - origin|, and 0 would put every target out of reach untried");
  }

  Robot robot;
  robot.model_ = std::move(model);
  robot.joint_names_ = std::move(arm.joint_names);
  robot.lower_ = arm.lower;
  robot.upper_ = arm.upper;
  robot.dims_ = arm.dims;
  robot.base_link_ = std::move(arm.base_link);
  robot.tip_link_ = std::move(arm.tip_link);
  robot.name_ = std::move(arm.name);
  robot.locked_.assign(n, false);
  if (arm.rest.size() == 0) {
    robot.rest_ = (robot.lower_.array() <= 0.0 && robot.upper_.array() >= 0.0)
                      .select(Eigen::VectorXd::Zero(n), 0.5 * (robot.lower_ + robot.upper_));
  } else {
    robot.rest_ = Eigen::VectorXd::Zero(n);  // checked by with_rest below
  }
  robot.origin_given_ = arm.origin.has_value();
  robot.reach_given_ = arm.reach.has_value();
  if (arm.origin) robot.origin_ = *arm.origin;
  if (arm.reach) robot.reach_ = *arm.reach;
  robot.finish();
  if (arm.rest.size() != 0) robot = robot.with_rest(arm.rest);
  robot.derive_reach();
  return robot;
}

void Robot::derive_reach() {
  setup_evaluations_ = 0;
  if (origin_given_ && reach_given_) {
    reach_estimated_ = false;
    return;
  }
  const std::optional<ReachBound> bound = model_->reach_bound(lower_, upper_);
  if (bound) {
    if (!origin_given_) origin_ = bound->origin;
    if (!reach_given_) {
      // A bound about another point still bounds the distance from ours.
      reach_ = origin_given_ ? bound->reach + (origin_ - bound->origin).norm() : bound->reach;
    }
    reach_estimated_ = false;
  } else {
    // Estimate from FK samples (fixed seed, so the same robot gives the same numbers):
    // the rest pose and kEstimateSamples uniform joint vectors within the limits.
    // Origin: the centre of the tips' bounding box; reach: 1.1 x the farthest tip from it.
    std::mt19937_64 rng(0x0e571a7eULL);
    ForwardKinematics fk(*this);
    Eigen::Matrix3Xd tips(3, kEstimateSamples + 1);
    Eigen::VectorXd q = rest_;
    for (int s = 0; s <= kEstimateSamples; ++s) {
      if (s > 0) {
        for (int j = 0; j < n_joints(); ++j) {
          const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
          q[j] = lower_[j] + u * (upper_[j] - lower_[j]);
        }
      }
      tips.col(s) = fk.position(q);
    }
    setup_evaluations_ = fk.evaluations();
    if (!origin_given_) origin_ = 0.5 * (tips.rowwise().minCoeff() + tips.rowwise().maxCoeff());
    if (dims_ == 2) origin_[2] = 0.0;
    if (!reach_given_) {
      const double farthest = (tips.colwise() - origin_).colwise().norm().maxCoeff();
      reach_ = 1.1 * std::max(farthest, 1e-9);
    }
    reach_estimated_ = !reach_given_;
  }
  // Origins and strokes of 1e300 m are finite but not representable: the distances
  // between tip positions overflow or lose every digit.
  const double from_base = origin_.stableNorm();
  if (!(std::isfinite(from_base) && from_base <= kMaxReach)) {
    fail("the origin of '", name_, "' is ", from_base, " m from its base, more than Robot::kMaxReach = ", kMaxReach,
         " m: its geometry is not representable (check the joint origins)");
  }
  if (!(std::isfinite(reach_) && reach_ >= 0.0 && reach_ <= kMaxReach)) {
    fail("the reach bound of '", name_, "' is ", reach_, " m, more than Robot::kMaxReach = ", kMaxReach,
         " m: its geometry is not representable (check the link lengths, joint origins and prismatic limits)");
  }
}

Robot Robot::with_rest(const Eigen::VectorXd& rest) const {
  detail::require_size("rest", rest.size(), n_joints());
  detail::require_finite("rest", rest);
  for (int i = 0; i < n_joints(); ++i) {
    if (rest[i] < lower_[i] || rest[i] > upper_[i]) {
      fail("rest[", i, "] (", joint_names_[i], ") = ", rest[i], " is outside the joint limits [",
           lower_[i], ", ", upper_[i], "]");
    }
  }
  Robot copy = *this;
  copy.rest_ = rest;
  return copy;
}

Robot Robot::with_locked(const std::vector<std::string>& names) const {
  Robot copy = *this;
  copy.locked_.assign(n_joints(), false);
  for (const std::string& name : names) {
    const auto it = std::find(joint_names_.begin(), joint_names_.end(), name);
    if (it == joint_names_.end()) {
      fail("locked joint '", name, "' is not a movable joint of the chain; joints: ", join_names(joint_names_));
    }
    copy.locked_[it - joint_names_.begin()] = true;
  }
  copy.finish();
  if (copy.n_active() == 0) fail("locked: every joint is locked; at least one must stay free");
  return copy;
}

Robot Robot::with_name(std::string name) const {
  Robot copy = *this;
  copy.name_ = std::move(name);
  return copy;
}

Robot Robot::with_tool_axis(const Eigen::VectorXd& axis) const {
  Robot copy = *this;
  copy.tool_axis_ = check_direction(axis, "tool_axis");
  return copy;
}

Robot Robot::with_limits(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) const {
  check_limits(joint_names_, lower, upper, "lower", "upper");
  model_->check_limits(lower, upper);
  Robot copy = *this;
  copy.lower_ = lower;
  copy.upper_ = upper;
  copy.rest_ = rest_.cwiseMax(lower).cwiseMin(upper);
  copy.finish();
  copy.derive_reach();
  return copy;
}

void Robot::finish() {
  active_.clear();
  for (int i = 0; i < n_joints(); ++i) {
    if (!locked_[i]) active_.push_back(i);
  }
}

Eigen::Vector3d Robot::fk(const Eigen::VectorXd& q) const {
  detail::require_size("q", q.size(), n_joints());
  detail::require_finite("q", q);
  ForwardKinematics fk(*this);
  return fk.position(q);
}

Eigen::Matrix4d Robot::fk_pose(const Eigen::VectorXd& q) const {
  detail::require_size("q", q.size(), n_joints());
  detail::require_finite("q", q);
  if (!has_orientation()) {
    fail("robot '", name_, "' has no tip orientation: its ", model_->kind(), " model gives the tip position only ",
         "(fk_pose needs a KDL chain, a continuum arm, or a function returning 4 x 4 frames: ",
         "Robot.from_function(..., returns='pose'))");
  }
  ForwardKinematics fk(*this);
  return fk.pose(q).matrix();
}

Eigen::Matrix3Xd Robot::points(const Eigen::VectorXd& q, int per_section) const {
  detail::require_size("q", q.size(), n_joints());
  detail::require_finite("q", q);
  if (per_section < 1) fail("per_section must be >= 1, got ", per_section);
  ForwardKinematics fk(*this);
  return fk.points(q, per_section);
}

std::string Robot::fingerprint() const {
  const std::string content = model_->content();
  if (content.empty()) return {};
  Fnv1a h;
  h.text(model_->kind());
  h.text(content);
  for (const auto& name : joint_names_) h.text(name);
  h.numbers(lower_);
  h.numbers(upper_);
  h.numbers(rest_);
  for (const bool l : locked_) h.number(l ? 1.0 : 0.0);
  h.number(dims_);
  h.numbers(origin_);
  h.number(reach_);
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h.h));
  return out;
}

ForwardKinematics::ForwardKinematics(const Robot& robot)
    : model_(robot.model_ptr()), ws_(model_->workspace()) {}

}  // namespace marl_ik
