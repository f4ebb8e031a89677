#include "marl_ik/models/function.hpp"

#include <cmath>

#include "../validation.hpp"

namespace marl_ik {

using detail::fail;

namespace {

class FunctionWorkspace : public ForwardModelWorkspace {
 public:
  explicit FunctionWorkspace(const FunctionModel& model) : model_(model) {}
  Eigen::Vector3d tip(const Eigen::VectorXd& q) override { return model_.tip(q); }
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

}  // namespace

FunctionModel::FunctionModel(int n_joints, Fk fk, int dims, std::string name, bool concurrent)
    : n_joints_(n_joints), fk_(std::move(fk)), dims_(dims), name_(std::move(name)), concurrent_(concurrent) {
  if (n_joints < 1) fail("n_joints (the size of lower and upper) must be >= 1, got ", n_joints);
  if (!fk_) fail("fk must be a callable, got an empty function");
  if (dims != 2 && dims != 3) fail("dims must be 2 or 3, got ", dims);
}

std::unique_ptr<ForwardModelWorkspace> FunctionModel::workspace() const {
  return std::make_unique<FunctionWorkspace>(*this);
}

Eigen::Vector3d FunctionModel::tip(const Eigen::VectorXd& q) const {
  const Eigen::VectorXd p = fk_(q);
  const Eigen::Index n = p.size();
  if (n != 3 && !(n == 2 && dims_ == 2)) {
    fail("fk function '", name_, "' returned ", n, " values; it must return the tip position (x, y, z) [m]",
         dims_ == 2 ? " or (x, y)" : "");
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!std::isfinite(p[i])) fail("fk function '", name_, "' returned a non-finite value ", p[i], " at index ", i);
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
