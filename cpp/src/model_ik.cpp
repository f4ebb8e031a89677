#include "marl_ik/model_ik.hpp"

#include <kdl/chain.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "marl_ik/models/kdl_chain.hpp"
#include "marl_ik/motion.hpp"
#include "damped_step.hpp"
#include "uniform_draws.hpp"
#include "validation.hpp"

namespace marl_ik {

namespace {

using detail::fail;
using Clock = std::chrono::steady_clock;

// Relative damping of the least-squares steps: lambda^2 = mu * mean eigenvalue of J J^T.
constexpr double kMuMin = 1e-12;
constexpr double kMuMax = 1e8;  // dls: a start ends when even this damping finds no closer pose

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

Eigen::Vector3d checked_target(const Robot& robot, const Eigen::VectorXd& target) {
  detail::require_finite("target", target);
  if (robot.is_planar() && target.size() == 2) return {target[0], target[1], 0.0};
  if (target.size() != 3) {
    fail("target must have size 3", robot.is_planar() ? " (or 2 for a planar arm)" : "", ", got ", target.size());
  }
  return target.head<3>();
}

/// The first start: `start` (checked, within the limits) or the rest pose; locked joints at rest.
Eigen::VectorXd first_start(const Robot& robot, const Eigen::VectorXd& start) {
  if (start.size() == 0) return robot.rest();
  detail::require_size("start", start.size(), robot.n_joints());
  detail::require_finite("start", start);
  Eigen::VectorXd q = start;
  for (int j = 0; j < robot.n_joints(); ++j) {
    if (q[j] < robot.lower()[j] || q[j] > robot.upper()[j]) {
      fail("start[", j, "] (", robot.joint_names()[j], ") = ", q[j], " is outside the limits [", robot.lower()[j],
           ", ", robot.upper()[j], "]");
    }
    if (robot.locked()[j]) q[j] = robot.rest()[j];
  }
  return q;
}

/// Start k: the first start, then uniform random poses of the active joints within the limits.
class Starts {
 public:
  Starts(const Robot& robot, Eigen::VectorXd first, std::uint64_t seed)
      : robot_(robot), first_(std::move(first)), draws_(seed) {}
  Eigen::VectorXd next(int k) {
    if (k == 0) return first_;
    Eigen::VectorXd q = first_;
    for (int j : robot_.active_joints()) q[j] = draws_.between(robot_.lower()[j], robot_.upper()[j]);
    return q;
  }

 private:
  const Robot& robot_;
  Eigen::VectorXd first_;
  detail::UniformDraws draws_;
};

/// d tip / d q of the active joints at q [m per rad or m], 3 x n_active, by central
/// differences of step h (one-sided at a limit; a joint without range gets a zero column).
Eigen::Matrix3Xd jacobian(const Robot& robot, ForwardKinematics& fk, const Eigen::VectorXd& q, double h) {
  const std::vector<int>& joints = robot.active_joints();
  Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>(joints.size()));
  Eigen::VectorXd probe = q;
  for (std::size_t k = 0; k < joints.size(); ++k) {
    const int j = joints[k];
    const double hi = std::min(q[j] + h, robot.upper()[j]), lo = std::max(q[j] - h, robot.lower()[j]);
    if (!(hi > lo)) {
      out.col(static_cast<Eigen::Index>(k)).setZero();
      continue;
    }
    probe[j] = hi;
    const Eigen::Vector3d p_hi = fk.position(probe);
    probe[j] = lo;
    const Eigen::Vector3d p_lo = fk.position(probe);
    probe[j] = q[j];
    out.col(static_cast<Eigen::Index>(k)) = (p_hi - p_lo) / (hi - lo);
  }
  return out;
}

/// The best of the starts so far, and the bookkeeping of a solve.
struct Best {
  ModelIkResult result;
  void offer(const Eigen::VectorXd& q, const Eigen::Vector3d& p, double error) {
    if (result.q.size() == 0 || error < result.error) {
      result.q = q;
      result.position = p;
      result.error = error;
    }
  }
};

/// Runs start after start (solve_from(q0) -> its answer, added to `best`) until one is
/// within the tolerance; fills the result's bookkeeping.
template <typename SolveFrom>
ModelIkResult over_starts(const Robot& model, const ModelIkSettings& s, const Eigen::VectorXd& start,
                          ForwardKinematics& fk, SolveFrom solve_from) {
  const Clock::time_point t0 = Clock::now();
  Starts starts(model, first_start(model, start), s.seed);
  Best best;
  const Eigen::VectorXd q0 = starts.next(0);
  for (int k = 0; k <= s.restarts; ++k) {
    ++best.result.starts;
    solve_from(k == 0 ? q0 : starts.next(k), best);
    if (best.result.error <= s.tolerance) break;
  }
  ModelIkResult out = best.result;
  out.status = out.error <= s.tolerance ? ModelIkStatus::Converged : ModelIkStatus::NotConverged;
  out.model_evaluations = fk.evaluations();
  out.joint_travel = (out.q - q0).lpNorm<1>();  // the one motion, from the first start to the answer
  out.seconds = seconds_since(t0);
  return out;
}

const KdlChainModel* lma_chain_model(const Robot& model) {
  const auto* chain = dynamic_cast<const KdlChainModel*>(&model.model());
  if (!chain) {
    fail("model '", model.name(), "' has a '", model.model().kind(), "' model: kdl_lma_solve needs a KDL chain");
  }
  if (!chain->coupling().empty()) {
    fail("model '", model.name(), "' has mimic joints: kdl_lma_solve needs a chain whose joints are its actuators");
  }
  return chain;
}

}  // namespace

std::string to_string(ModelIkStatus status) {
  return status == ModelIkStatus::Converged ? "converged" : "not_converged";
}

void ModelIkSettings::validate() const {
  detail::require_finite("tolerance", tolerance);
  if (tolerance <= 0.0) fail("tolerance must be > 0, got ", tolerance);
  if (max_iterations < 1) fail("max_iterations must be >= 1, got ", max_iterations);
  if (restarts < 0) fail("restarts must be >= 0, got ", restarts);
  for (const auto& [name, value] : {std::pair{"damping", damping}, std::pair{"fd_step", fd_step},
                                    std::pair{"max_step", max_step}}) {
    detail::require_finite(name, value);
    if (value <= 0.0) fail(name, " must be > 0, got ", value);
  }
}

void CorrectionSettings::validate() const {
  detail::require_finite("radius", radius);
  if (radius <= 0.0) fail("radius must be > 0, got ", radius);
  if (max_observations < 1) fail("max_observations must be >= 1, got ", max_observations);
  if (patience < 1) fail("patience must be >= 1, got ", patience);
}

ModelIkResult kdl_lma_solve(const Robot& model, const Eigen::VectorXd& target, const ModelIkSettings& s,
                            const Eigen::VectorXd& start) {
  const KdlChainModel* chain_model = lma_chain_model(model);
  const Eigen::Vector3d goal = checked_target(model, target);
  s.validate();
  // Locked joints become fixed segments at their rest value: LMA moves the others only.
  KDL::Chain chain;
  const std::vector<KDL::Segment>& segments = chain_model->chain().segments;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const KDL::Segment& seg = segments[i];
    if (model.locked()[i]) {
      chain.addSegment(KDL::Segment(seg.getName(), KDL::Joint(KDL::Joint::None), seg.pose(model.rest()[i])));
    } else {
      chain.addSegment(seg);
    }
  }
  Eigen::Matrix<double, 6, 1> weights;
  weights << 1, 1, 1, 0, 0, 0;  // position only
  KDL::ChainIkSolverPos_LMA lma(chain, weights, s.tolerance, s.max_iterations);
  const KDL::Frame frame(KDL::Vector(goal[0], goal[1], goal[2]));
  const std::vector<int>& active = model.active_joints();
  KDL::JntArray q_init(chain.getNrOfJoints()), q_out(chain.getNrOfJoints());
  ForwardKinematics fk(model);
  long long lma_evaluations = 0;
  ModelIkResult out = over_starts(model, s, start, fk, [&](const Eigen::VectorXd& q0, Best& best) {
    for (std::size_t k = 0; k < active.size(); ++k) q_init(static_cast<unsigned>(k)) = q0[active[k]];
    lma.CartToJnt(q_init, frame, q_out);
    best.result.iterations += lma.lastNrOfIter;
    lma_evaluations += lma.lastNrOfIter + 1;  // one FK (with its Jacobian) per iteration, and the first
    Eigen::VectorXd q = q0;
    for (std::size_t k = 0; k < active.size(); ++k) {
      const int j = active[k];
      q[j] = std::clamp(q_out(static_cast<unsigned>(k)), model.lower()[j], model.upper()[j]);  // LMA ignores limits
    }
    const Eigen::Vector3d p = fk.position(q);
    best.offer(q, p, (p - goal).norm());
  });
  out.model_evaluations += lma_evaluations;
  return out;
}

ModelIkResult dls_solve(const Robot& model, const Eigen::VectorXd& target, const ModelIkSettings& s,
                        const Eigen::VectorXd& start) {
  const Eigen::Vector3d goal = checked_target(model, target);
  s.validate();
  ForwardKinematics fk(model);
  return over_starts(model, s, start, fk, [&](const Eigen::VectorXd& q0, Best& best) {
    Eigen::VectorXd q = q0;
    Eigen::Vector3d p = fk.position(q);
    double error = (p - goal).norm(), mu = s.damping;
    Eigen::Matrix3Xd jac;
    bool jac_valid = false;
    for (int it = 0; it < s.max_iterations && error > s.tolerance; ++it) {
      ++best.result.iterations;
      if (!jac_valid) jac = jacobian(model, fk, q, s.fd_step);
      jac_valid = true;
      const Eigen::VectorXd q_next = detail::damped_step(model, q, jac, goal - p, mu, s.max_step);
      if (q_next == q) break;  // every joint is pushed against a limit
      const Eigen::Vector3d p_next = fk.position(q_next);
      const double e_next = (p_next - goal).norm();
      if (e_next < error) {
        q = q_next;
        p = p_next;
        error = e_next;
        jac_valid = false;
        mu = std::max(mu * 0.3, kMuMin);
      } else {
        mu *= 10.0;
        if (mu > kMuMax) break;  // a local minimum of the distance within the limits
      }
    }
    best.offer(q, p, error);
  });
}

ModelIkResult model_ik_solve(const Robot& model, const Eigen::VectorXd& target, const ModelIkSettings& s,
                             const Eigen::VectorXd& start) {
  const auto* chain = dynamic_cast<const KdlChainModel*>(&model.model());
  if (chain && chain->coupling().empty()) return kdl_lma_solve(model, target, s, start);
  return dls_solve(model, target, s, start);
}

ModelIkResult model_ik_corrected(const Robot& model, const Robot& arm, const Eigen::VectorXd& target,
                                 const ModelIkSettings& s, const CorrectionSettings& c) {
  if (arm.n_joints() != model.n_joints() || arm.joint_names() != model.joint_names()) {
    fail("arm '", arm.name(), "' must have the joints of model '", model.name(), "' (", model.n_joints(), ")");
  }
  if (arm.lower() != model.lower() || arm.upper() != model.upper() || arm.locked() != model.locked()) {
    fail("arm '", arm.name(), "' must have the limits and locked joints of model '", model.name(), "'");
  }
  c.validate();
  const Clock::time_point t0 = Clock::now();
  ModelIkResult out = model_ik_solve(model, target, s);  // checks the target and the settings
  const Eigen::Vector3d goal = checked_target(model, target);

  ForwardKinematics observe(arm), fk(model);
  ArmState state{arm.rest(), Eigen::Vector3d::Zero(), 0.0};  // the arm at rest
  state.move(out.q, observe.position(out.q));  // to the model's answer: the first observation
  BestPose best{state.q, state.p, (state.p - goal).norm()};
  double mu = s.damping;
  int without_progress = 0;
  while (best.distance > c.radius && observe.evaluations() < c.max_observations && without_progress < c.patience) {
    const Eigen::Matrix3Xd jac = jacobian(model, fk, state.q, s.fd_step);  // the model's, at the arm's pose
    const Eigen::VectorXd q_next = detail::damped_step(model, state.q, jac, goal - state.p, mu, s.max_step);
    if (q_next == state.q) break;
    state.move(q_next, observe.position(q_next));
    ++out.corrections;
    without_progress = detail::keep_or_go_back(state, best, goal, mu, kMuMin, kMuMax) ? 0 : without_progress + 1;
  }
  out.status = best.distance <= c.radius ? ModelIkStatus::Converged : ModelIkStatus::NotConverged;
  out.q = best.q;
  out.position = best.p;
  out.error = best.distance;
  out.model_evaluations += fk.evaluations();
  out.observations = observe.evaluations();
  out.joint_travel = state.travel;
  out.seconds = seconds_since(t0);
  return out;
}

}  // namespace marl_ik
