#include "reaching.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace marl_ik::detail {

namespace {

/// Candidates of the memory considered for the start of a sequence target.
constexpr std::size_t kMemoryCandidates = 20;
/// Restarts taken from the memory before uniform poses, and how far apart they must be
/// (|dq / unit|_1) from the start and from each other.
constexpr std::size_t kMemoryRestarts = 3;
constexpr double kRestartSpread = 0.5;
/// Observations of a model's answer: the first, then corrections by the observed bias.
constexpr int kModelTries = 3;
/// A model's answer counts if the model puts it this fraction of the radius from the target.
constexpr double kModelTolerance = 1e-2;
/// Uniform seeds tried on the model when the arm's and the memory's do not lead to the target.
constexpr int kModelRestarts = 64;
/// Drift check (sensor noise): a re-observed tip this many sensor_noise plus kDriftFloor [m]
/// from the remembered one means the arm has drifted (about 1 in 2000 false alarms for
/// two single observations, whose difference has sigma sqrt(2) per coordinate).
constexpr double kDriftSigmas = 6.0;
constexpr double kDriftFloor = 1e-5;

Eigen::VectorXd uniform_pose(const Robot& robot, Rng& rng) {
  Eigen::VectorXd q = robot.rest();
  for (const int j : robot.active_joints()) q[j] = robot.lower()[j] + rng.uniform() * (robot.upper()[j] - robot.lower()[j]);
  return q;
}

bool fit_due(const SurrogateModel& model) {
  const long long unfitted = model.unfitted();
  return unfitted > 0 && unfitted >= std::max<long long>(10, model.observations() / 20);
}

/// The memory's start for `target` and its restarts: among the nearest remembered tips
/// with a Jacobian estimate, the one from which the linear model reaches the target best
/// (a joint pushed against a limit leaves its step); others far apart in joint space
/// become the restarts.
bool start_from_memory(const Robot& robot, const ObservationMemory& memory, const Eigen::Vector3d& target,
                       const Eigen::VectorXd& unit, int dims, ControllerStart& start,
                       std::vector<ControllerStart>& restarts) {
  const std::vector<std::size_t> near = memory.nearest(target, kMemoryCandidates);
  if (near.empty()) return false;
  const double unbounded = std::numeric_limits<double>::max();
  std::size_t chosen = near.front();
  double best_residual = std::numeric_limits<double>::infinity();
  for (const std::size_t i : near) {
    const Remembered& r = memory.at(i);
    const Eigen::VectorXd e = (target - r.p).head(dims);
    const Eigen::VectorXd dq = trust_region_step(robot, r.q, r.jacobian, e, unit, unbounded);
    const double residual = (e - r.jacobian * dq).norm();
    if (residual < best_residual) {
      best_residual = residual;
      chosen = i;
    }
  }
  const auto spread = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    double d = 0.0;
    for (std::size_t k = 0; k < robot.active_joints().size(); ++k) {
      const int j = robot.active_joints()[k];
      d += std::abs(a[j] - b[j]) / unit[static_cast<Eigen::Index>(k)];
    }
    return d;
  };
  const Remembered& c = memory.at(chosen);
  start = {c.q, c.p, c.jacobian};
  restarts.clear();
  for (const std::size_t i : near) {
    if (restarts.size() >= kMemoryRestarts) break;
    const Remembered& r = memory.at(i);
    bool apart = spread(r.q, c.q) > kRestartSpread;
    for (const ControllerStart& o : restarts) apart = apart && spread(r.q, o.q) > kRestartSpread;
    if (apart) restarts.push_back({r.q, r.p, r.jacobian});
  }
  return true;
}

/// The model's answer for `target` with the least joint motion from the arm's pose, from
/// the arm's pose and the poses of the remembered tips nearest the target; if none of
/// them leads there on the model, from uniform in-limit poses (free: no motion, no
/// observation), up to kModelRestarts.
bool answer_on_model(const Robot& robot, const SurrogateModel& model, const ObservationMemory& memory,
                     const Eigen::Vector3d& target, const Eigen::VectorXd& from, const Eigen::VectorXd& unit,
                     double tolerance, Rng& rng, Eigen::VectorXd& answer) {
  std::vector<Eigen::VectorXd> seeds{from};
  for (const std::size_t i : memory.nearest(target, 3)) seeds.push_back(memory.at(i).q);
  double least = std::numeric_limits<double>::infinity();
  auto offer = [&](const Eigen::VectorXd& seed) {
    double distance = 0.0;
    Eigen::VectorXd q = solve_on_model(robot, model, target, seed, unit, distance);
    if (!(distance <= tolerance)) return;
    const double motion = (q - from).lpNorm<1>();
    if (motion < least) {
      least = motion;
      answer = std::move(q);
    }
  };
  for (const Eigen::VectorXd& seed : seeds) offer(seed);
  for (int k = 0; k < kModelRestarts && !std::isfinite(least); ++k) offer(uniform_pose(robot, rng));
  return std::isfinite(least);
}

}  // namespace

ControllerSettings controller_settings(const SolverConfig& c) {
  ControllerSettings s;
  s.probe = c.controller_probe;
  s.trust_radius = c.trust_radius;
  s.patience = c.controller_patience;
  s.restarts = c.controller_restarts;
  s.sensor_noise = c.sensor_noise;
  return s;
}

Eigen::VectorXd solve_on_model(const Robot& robot, const SurrogateModel& model, const Eigen::Vector3d& target,
                               const Eigen::VectorXd& seed, const Eigen::VectorXd& unit, double& distance) {
  const int dims = robot.is_planar() ? 2 : 3;
  const std::vector<int>& joints = robot.active_joints();
  Eigen::VectorXd q = seed, next = seed;
  Eigen::MatrixXd jac, next_jac;
  Eigen::Vector3d p = model.predict(q, jac);
  distance = (target - p).head(dims).norm();
  double radius = 0.5;
  for (int it = 0; it < 200 && distance > 0.0 && radius > 1e-10; ++it) {
    const Eigen::VectorXd e = (target - p).head(dims);
    const Eigen::VectorXd dq = trust_region_step(robot, q, jac, e, unit, radius);
    for (std::size_t k = 0; k < joints.size(); ++k) {
      const int j = joints[k];
      next[j] = std::clamp(q[j] + dq[static_cast<Eigen::Index>(k)], robot.lower()[j], robot.upper()[j]);
    }
    const Eigen::Vector3d pn = model.predict(next, next_jac);
    const double dn = (target - pn).head(dims).norm();
    if (dn < distance) {
      q = next;
      p = pn;
      jac.swap(next_jac);
      if (distance - dn < 1e-3 * distance && dn < 1e-9) break;
      distance = dn;
      radius = std::min(2.0 * radius, 1.0);
    } else {
      radius *= 0.25;
      next = q;
    }
  }
  return q;
}

namespace {

/// The learnt model's answer for the target, confirmed on the arm and corrected by the
/// bias the arm shows there as long as each correction at least halves the miss (else
/// the model is not yet right here, and the memory and the controller take over).
/// Returns false if the model has no answer; else `start` is the best pose with the
/// model's Jacobian there (the session may be done: the target reached).
bool start_from_model(const ReachingInputs& in, SurrogateModel& model, ObservationMemory& memory,
                      ArmSession& session, const Eigen::VectorXd& unit, ControllerStart& start) {
  if (fit_due(model)) model.fit();
  Eigen::VectorXd q;
  const Eigen::Vector3d& target = in.task.target().position;
  if (!model.ready() || !answer_on_model(in.robot, model, memory, target, session.arm().q, unit,
                                         kModelTolerance * in.task.radius(), in.rng, q)) {
    return false;
  }
  Eigen::MatrixXd jac;
  double miss = std::numeric_limits<double>::infinity();
  for (int k = 0; k < kModelTries && !session.done(); ++k) {
    const Eigen::Vector3d p = session.observe(q).p;
    model.predict(q, jac);
    session.annotate(jac);
    const double m = (p - target).norm();
    if (session.done() || !(m < 0.5 * miss)) break;
    miss = m;
    const Eigen::Vector3d aim = target - (p - model.predict(q));
    double distance = 0.0;
    q = solve_on_model(in.robot, model, aim, q, unit, distance);
  }
  model.predict(session.best().q, jac);
  start = {session.best().q, session.best().p, jac};
  return true;
}

/// Observes the arm's remembered tip again; if it moved by more than the drift threshold
/// (drift_check, or a few sigma of the sensor noise), what the sequence remembered is stale:
/// the memory, the learnt model, the solved targets and the Jacobian estimates are forgotten.
void check_drift(const SolverConfig& c, Experience& ex, ArmSession& session, const ArmState& arm,
                 ControllerStart& start) {
  const Eigen::Vector3d remembered = arm.p;
  const double threshold = c.drift_check > 0.0 ? c.drift_check : kDriftSigmas * c.sensor_noise + kDriftFloor;
  const TipObservation o = session.observe(arm.q);
  Eigen::Vector3d moved = o.p - remembered;
  if (session.dims() == 2) moved.z() = 0.0;  // a planar arm's z is 0
  if (moved.norm() > threshold) {
    ex.memory.clear();
    if (ex.surrogate) ex.surrogate->clear();
    ex.jacobian.resize(0, 0);
    ex.solved.clear();
    start.jacobian.resize(0, 0);
    ex.memory.add(arm.q, o.p);
  } else if (start.jacobian.cols() > 0) {
    session.annotate(start.jacobian);
  }
}

}  // namespace

ReachingEnd run_reaching(ReachingInputs& in, ArmState& arm, BestPose& best) {
  const Robot& robot = in.robot;
  const SolverConfig& c = in.config;
  Experience* ex = in.experience;
  ArmSession session(robot, in.fk, arm, best, in.task, c.max_evaluations, in.must_stop);
  Sensing sensing(c, in.task.rows() == 2 ? 2 : 3);
  if (in.confirmations) sensing.attempt = *in.confirmations + 1;  // the solve's earlier sessions spent theirs
  session.set_sensing(sensing);
  const Eigen::Vector3d& target = in.task.target().position;
  // The memory and the learnt model are of positions: oriented targets use neither.
  if (in.task.oriented()) ex = nullptr;
  if (ex) {
    session.on_observation = [ex](const Eigen::VectorXd& q, const Eigen::Vector3d& p) {
      ex->memory.add(q, p);
      if (ex->surrogate) ex->surrogate->add(q, p);
    };
    session.on_jacobian = [ex](const Eigen::MatrixXd& jac) { ex->memory.annotate_newest(jac); };
  }
  ControllerSettings settings = controller_settings(c);
  settings.reach = robot.reach();
  Controller controller(robot, settings);
  const int dims = session.dims();
  ControllerStart start{arm.q, arm.p, Eigen::MatrixXd(), arm.R};
  if (ex && ex->jacobian.rows() == dims && ex->jacobian.cols() == robot.n_active()) start.jacobian = ex->jacobian;
  std::vector<ControllerStart> restarts;
  const auto finish = [&]() {
    if (in.confirmations) *in.confirmations = session.sensing().attempt - 1;
    if (session.reached()) return ReachingEnd::Reached;
    return session.stopped() ? ReachingEnd::Stopped : ReachingEnd::Budget;
  };
  if (session.done()) return finish();
  // Drift: under sensor noise (or with drift_check set) the arm's remembered tip is
  // observed again; one that moved by more than the threshold makes what the sequence has
  // remembered stale: the memory, the learnt model and the Jacobian estimate are forgotten.
  if (ex && !std::isfinite(best.score) && (c.sensor_noise > 0.0 || c.drift_check > 0.0)) {
    check_drift(c, *ex, session, arm, start);
    if (session.done()) return finish();
  }
  // A remembered tip within the radius is confirmed by observing it (never reached from memory alone).
  // An oriented target needs the tip frame where the arm stands, observed, before any step.
  if (!std::isfinite(best.score) && (in.task.oriented() || in.task.reached(TipObservation{arm.p, arm.R}))) {
    session.observe(arm.q);
    if (start.jacobian.cols() > 0) session.annotate(start.jacobian);
    if (session.done()) return finish();
  }

  bool from_model = false, from_memory = false;
  if (ex && ex->surrogate && c.surrogate) {
    from_model = start_from_model(in, *ex->surrogate, ex->memory, session, controller.unit(), start);
    if (from_model) ex->jacobian = start.jacobian;
    if (session.done()) return finish();
  }
  if (ex && c.memory) {
    // Without the model's answer: the remembered observation from which the target looks
    // nearest (with its own Jacobian estimate), if it is nearer than where the arm is.
    // Far apart ones become the restarts.
    ControllerStart remembered;
    if (start_from_memory(robot, ex->memory, target, controller.unit(), dims, remembered, restarts) &&
        !from_model && ((remembered.p - target).norm() < (arm.p - target).norm() || start.jacobian.cols() == 0)) {
      start = remembered;
      from_memory = true;
    }
  }
  if (!from_model && !from_memory && in.approach) {  // the learners first, then the controller from their best
    if (!in.approach(arm, best) || session.done()) return finish();
    start = {best.q, best.p, Eigen::MatrixXd(), best.R};
  }
  if (ex) restarts.push_back({robot.rest(), ex->rest_tip, Eigen::MatrixXd()});  // then the rest pose, probed
  controller.run(session, start, std::move(restarts), in.rng);
  if (ex) ex->jacobian = controller.jacobian();
  return finish();
}

}  // namespace marl_ik::detail
