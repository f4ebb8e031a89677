#include "marl_ik/models/function.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "marl_ik/errors.hpp"
#include "marl_ik/pose.hpp"
#include "../validation.hpp"

namespace marl_ik {

using detail::fail;

namespace {

class FunctionWorkspace : public ForwardModelWorkspace {
 public:
  explicit FunctionWorkspace(const FunctionModel& model) : model_(model) {}
  Eigen::Vector3d tip(const Eigen::VectorXd& q) override { return model_.tip(q); }
  Eigen::Isometry3d frame(const Eigen::VectorXd& q) override { return model_.frame(q); }
  /// A function knows only its tip: the shape is the base origin and the tip.
  Eigen::Matrix3Xd points(const Eigen::VectorXd& q, int) override {
    Eigen::Matrix3Xd out(3, 2);
    out.col(0).setZero();
    out.col(1) = model_.tip(q);
    return out;
  }

 private:
  const FunctionModel& model_;  // ForwardKinematics keeps the model alive
};

std::string joint_values(const Eigen::VectorXd& q) {
  std::ostringstream out;
  out.precision(17);
  out << "[";
  for (Eigen::Index i = 0; i < q.size(); ++i) out << (i ? ", " : "") << q[i];
  out << "]";
  return out.str();
}

}  // namespace

std::string to_string(FunctionReturns returns) {
  return returns == FunctionReturns::Position ? "position" : "pose";
}

FunctionReturns parse_function_returns(const std::string& text) {
  if (text == "position") return FunctionReturns::Position;
  if (text == "pose") return FunctionReturns::Pose;
  fail("returns must be 'position' (fk returns the tip position) or 'pose' (the 4 x 4 tip frame), got '", text, "'");
}

FunctionModel::FunctionModel(int n_joints, Fk fk, int dims, std::string name, bool concurrent)
    : n_joints_(n_joints), fk_(std::move(fk)), dims_(dims), name_(std::move(name)), concurrent_(concurrent) {
  if (n_joints < 1) fail("n_joints (the size of lower and upper) must be >= 1, got ", n_joints);
  if (n_joints > kMaxJoints) {
    fail("n_joints (the size of lower and upper) must be <= ", kMaxJoints, " (FunctionModel::kMaxJoints), got ",
         n_joints);
  }
  if (!fk_) fail("fk must be a callable, got an empty function");
  if (dims != 2 && dims != 3) fail("dims must be 2 or 3, got ", dims);
}

std::shared_ptr<FunctionModel> FunctionModel::returning_pose(int n_joints, PoseFk fk, std::string name,
                                                           std::string robot, bool concurrent) {
  if (!fk) fail("fk must be a callable, got an empty function");
  // The position constructor checks n_joints; its fk is replaced by the pose callable.
  auto model = std::make_shared<FunctionModel>(
      n_joints, [](const Eigen::VectorXd& q) { return q; }, 3, std::move(name), concurrent);
  model->fk_ = nullptr;
  model->pose_fk_ = std::move(fk);
  model->returns_ = FunctionReturns::Pose;
  model->robot_ = std::move(robot);
  return model;
}

std::unique_ptr<ForwardModelWorkspace> FunctionModel::workspace() const {
  return std::make_unique<FunctionWorkspace>(*this);
}

Eigen::Isometry3d FunctionModel::frame(const Eigen::VectorXd& q) const {
  if (returns_ != FunctionReturns::Pose) {
    throw std::logic_error("fk function '" + name_ + "' returns positions only: FunctionModel::frame needs a model "
                           "built by FunctionModel::returning_pose");
  }
  const Eigen::MatrixXd m = pose_fk_(q);
  try {
    return check_pose(m, "frame");
  } catch (const std::invalid_argument& e) {
    std::ostringstream out;
    out.precision(17);
    out << "fk function '" << name_ << "' of robot '" << robot_ << "' returned a bad tip frame for q = "
        << joint_values(q) << ": " << e.what();
    if (!m.allFinite()) throw LostMeasurement(out.str());  // a lost measurement under sensor noise
    throw std::invalid_argument(out.str());
  }
}

Eigen::Vector3d FunctionModel::tip(const Eigen::VectorXd& q) const {
  if (returns_ == FunctionReturns::Pose) return frame(q).translation();
  const Eigen::VectorXd p = fk_(q);
  const Eigen::Index n = p.size();
  if (n != 3 && !(n == 2 && dims_ == 2)) {
    fail("fk function '", name_, "' returned ", n, " values; it must return the tip position (x, y, z) [m]",
         dims_ == 2 ? " or (x, y)" : "");
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!std::isfinite(p[i])) {
      std::ostringstream m;
      m.precision(17);
      m << "fk function '" << name_ << "' returned a non-finite value " << p[i] << " at index " << i;
      throw LostMeasurement(m.str());
    }
    if (std::abs(p[i]) > Robot::kMaxReach) {  // no arm's tip: a lost or invalid measurement
      fail("fk function '", name_, "' returned ", p[i], " at index ", i, " for q = ", joint_values(q),
           ": a tip farther than ", Robot::kMaxReach, " m (Robot::kMaxReach) is no measurement of an arm");
    }
  }
  if (n == 2) return {p[0], p[1], 0.0};
  if (dims_ == 2 && std::abs(p[2]) > 1e-9) {
    fail("fk function '", name_, "' returned z = ", p[2], " for a planar arm (dims = 2): z must be 0");
  }
  return p.head<3>();
}

const FunctionModel* function_model(const Robot& robot) {
  return dynamic_cast<const FunctionModel*>(&robot.model());
}

}  // namespace marl_ik
