#include "marl_ik/surrogate.hpp"

#include <Eigen/Cholesky>

#include <cmath>
#include <kdl/chain.hpp>

#include "marl_ik/models/continuum.hpp"
#include "marl_ik/models/kdl_chain.hpp"
#include "validation.hpp"

namespace marl_ik {

namespace {

/// Ridge of the fit, relative to the mean diagonal of the Gram matrix.
constexpr double kRidge = 1e-12;
/// needed() = features x this.
constexpr double kMargin = 1.2;

bool rotates_about_z(const KDL::Joint& joint) {
  if (joint.getType() == KDL::Joint::RotZ) return true;
  if (joint.getType() != KDL::Joint::RotAxis) return false;
  const KDL::Vector a = joint.JointAxis();
  return std::abs(a.x()) < 1e-12 && std::abs(a.y()) < 1e-12;
}

bool rotational(const KDL::Joint& joint) {
  switch (joint.getType()) {
    case KDL::Joint::RotAxis:
    case KDL::Joint::RotX:
    case KDL::Joint::RotY:
    case KDL::Joint::RotZ: return true;
    default: return false;
  }
}


/// The functions of one constant-curvature section that its frame's entries are linear
/// combinations of: 8 for the rotation Rz(phi) Ry(theta) Rz(-phi), 3 for the translation
/// l ((1 - c) / theta cos phi, (1 - c) / theta sin phi, s / theta); with the derivatives
/// by theta and by phi.
struct SectionFunctions {
  double rot[8], rot_t[8], rot_p[8];
  double tr[3], tr_t[3], tr_p[3];
  SectionFunctions(double t, double p) {
    const double c = std::cos(t), s = std::sin(t), cp = std::cos(p), sp = std::sin(p);
    const double c2 = std::cos(2 * p), s2 = std::sin(2 * p);
    const double r[8] = {1, c, c2, s2, c * c2, c * s2, s * cp, s * sp};
    const double rt[8] = {0, -s, 0, 0, -s * c2, -s * s2, c * cp, c * sp};
    const double rp[8] = {0, 0, -2 * s2, 2 * c2, -2 * c * s2, 2 * c * c2, -s * sp, s * cp};
    // g1 = (1 - cos t) / t, g2 = sin t / t and their derivatives, by series near t = 0.
    double g1, g2, g1t, g2t;
    if (std::abs(t) < 1e-4) {
      const double t2 = t * t;
      g1 = t / 2 - t * t2 / 24;
      g2 = 1 - t2 / 6;
      g1t = 0.5 - t2 / 8;
      g2t = -t / 3 + t * t2 / 30;
    } else {
      g1 = (1 - c) / t;
      g2 = s / t;
      g1t = (t * s - (1 - c)) / (t * t);
      g2t = (t * c - s) / (t * t);
    }
    const double tv[3] = {g1 * cp, g1 * sp, g2}, tt[3] = {g1t * cp, g1t * sp, g2t}, tp[3] = {-g1 * sp, g1 * cp, 0};
    for (int i = 0; i < 8; ++i) {
      rot[i] = r[i];
      rot_t[i] = rt[i];
      rot_p[i] = rp[i];
    }
    for (int i = 0; i < 3; ++i) {
      tr[i] = tv[i];
      tr_t[i] = tt[i];
      tr_p[i] = tp[i];
    }
  }
};

/// out (size prod sizes) = factors[0] (x) factors[1] (x) ..., the first slowest.
void kron(const std::vector<const double*>& factors, const std::vector<int>& sizes, double* out) {
  out[0] = 1.0;
  Eigen::Index size = 1;
  for (std::size_t k = 0; k < factors.size(); ++k) {
    const int w = sizes[k];
    for (Eigen::Index i = size - 1; i >= 0; --i) {
      const double v = out[i];
      for (int a = w - 1; a >= 0; --a) out[i * w + a] = v * factors[k][a];
    }
    size *= w;
  }
}

}  // namespace

std::optional<SurrogateModel> SurrogateModel::make(const Robot& robot) {
  if (const ContinuumParams* cc = continuum_params(robot)) {
    if (cc->actuation != ContinuumActuation::Bend) return std::nullopt;
    long long features = 0, block = 3;
    for (int k = 0; k < cc->sections; ++k, block *= 8) {
      features += block;
      if (features > kMaxFeatures) return std::nullopt;
    }
    SurrogateModel out(robot, SurrogateBasis::ConstantCurvature, static_cast<int>(features));
    out.sections_ = cc->sections;
    return out;
  }
  const KDL::Chain* chain = kdl_chain(robot);
  const auto* model = dynamic_cast<const KdlChainModel*>(&robot.model());
  if (!chain || !model || !model->coupling().empty()) return std::nullopt;
  std::vector<const KDL::Joint*> joints;
  for (unsigned i = 0; i < chain->getNrOfSegments(); ++i) {
    const KDL::Joint& j = chain->getSegment(i).getJoint();
    if (j.getType() != KDL::Joint::None) joints.push_back(&j);
  }
  if (static_cast<int>(joints.size()) != robot.n_joints()) return std::nullopt;
  if (robot.is_planar()) {
    for (const KDL::Joint* j : joints) {
      if (!rotates_about_z(*j)) return std::nullopt;
    }
    return SurrogateModel(robot, SurrogateBasis::PlanarChain, 2 * robot.n_joints() + 1);
  }
  long long features = 1;
  for (const int j : robot.active_joints()) {
    features *= rotational(*joints[static_cast<std::size_t>(j)]) ? 3 : 2;
    if (features > kMaxFeatures) return std::nullopt;
  }
  SurrogateModel out(robot, SurrogateBasis::Trigonometric, static_cast<int>(features));
  for (std::size_t k = 0; k < out.active_.size(); ++k) {
    out.prismatic_[k] = !rotational(*joints[static_cast<std::size_t>(out.active_[k])]);
  }
  return out;
}

SurrogateModel::SurrogateModel(const Robot& robot, SurrogateBasis basis, int features)
    : basis_(basis),
      active_(robot.active_joints()),
      prismatic_(robot.active_joints().size(), false),
      dims_(robot.is_planar() ? 2 : 3),
      gram_(Eigen::MatrixXd::Zero(features, features)),
      moment_(Eigen::MatrixXd::Zero(features, robot.is_planar() ? 2 : 3)),
      weights_(Eigen::MatrixXd::Zero(features, robot.is_planar() ? 2 : 3)) {
  column_.assign(static_cast<std::size_t>(robot.n_joints()), -1);
  for (std::size_t k = 0; k < active_.size(); ++k) column_[static_cast<std::size_t>(active_[k])] = static_cast<int>(k);
}

long long SurrogateModel::needed() const {
  return static_cast<long long>(std::ceil(kMargin * static_cast<double>(features())));
}

void SurrogateModel::features_at(const Eigen::VectorXd& q, Eigen::VectorXd& phi, Eigen::MatrixXd* d) const {
  phi.resize(features());
  switch (basis_) {
    case SurrogateBasis::PlanarChain: return planar_features(q, phi, d);
    case SurrogateBasis::ConstantCurvature: return section_features(q, phi, d);
    case SurrogateBasis::Trigonometric: return joint_features(q, phi, d);
  }
}

void SurrogateModel::planar_features(const Eigen::VectorXd& q, Eigen::VectorXd& phi, Eigen::MatrixXd* d) const {
  const int f = features();
  // [1, cos S_0, sin S_0, ..., cos S_{n-1}, sin S_{n-1}], S_k = q_0 + ... + q_k.
  const auto n = q.size();
  phi[0] = 1.0;
  double sum = 0.0;
  Eigen::VectorXd c(n), s(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    sum += q[k];
    c[k] = std::cos(sum);
    s[k] = std::sin(sum);
    phi[1 + 2 * k] = c[k];
    phi[2 + 2 * k] = s[k];
  }
  if (d) {
    // d S_k / d q_j = 1 for j <= k.
    d->setZero(f, static_cast<Eigen::Index>(active_.size()));
    for (std::size_t a = 0; a < active_.size(); ++a) {
      for (Eigen::Index k = active_[a]; k < n; ++k) {
        (*d)(1 + 2 * k, static_cast<Eigen::Index>(a)) = -s[k];
        (*d)(2 + 2 * k, static_cast<Eigen::Index>(a)) = c[k];
      }
    }
  }
}

void SurrogateModel::section_features(const Eigen::VectorXd& q, Eigen::VectorXd& phi, Eigen::MatrixXd* d) const {
  const int f = features();
  // Block k: rot_0 (x) ... (x) rot_{k-1} (x) tr_k, for the sections' (theta, phi).
  std::vector<SectionFunctions> sec;
  sec.reserve(static_cast<std::size_t>(sections_));
  for (int i = 0; i < sections_; ++i) sec.emplace_back(q[2 * i], q[2 * i + 1]);
  if (d) d->setZero(f, static_cast<Eigen::Index>(active_.size()));
  Eigen::Index offset = 0;
  std::vector<const double*> factors;
  std::vector<int> sizes;
  for (int k = 0; k < sections_; ++k) {
    factors.clear();
    sizes.clear();
    for (int i = 0; i < k; ++i) {
      factors.push_back(sec[static_cast<std::size_t>(i)].rot);
      sizes.push_back(8);
    }
    factors.push_back(sec[static_cast<std::size_t>(k)].tr);
    sizes.push_back(3);
    const Eigen::Index block = 3 * static_cast<Eigen::Index>(std::pow(8, k));
    kron(factors, sizes, phi.data() + offset);
    if (d) {
      for (int i = 0; i <= k; ++i) {  // sections after k do not enter block k
        for (int which = 0; which < 2; ++which) {
          const int col = column_[static_cast<std::size_t>(2 * i + which)];
          if (col < 0) continue;
          const SectionFunctions& si = sec[static_cast<std::size_t>(i)];
          factors[static_cast<std::size_t>(i)] =
              i < k ? (which == 0 ? si.rot_t : si.rot_p) : (which == 0 ? si.tr_t : si.tr_p);
          kron(factors, sizes, d->col(col).data() + offset);
          factors[static_cast<std::size_t>(i)] = i < k ? si.rot : si.tr;
        }
      }
    }
    offset += block;
  }
}

void SurrogateModel::joint_features(const Eigen::VectorXd& q, Eigen::VectorXd& phi, Eigen::MatrixXd* d) const {
  const int f = features();
  // Kronecker product of the per-joint factors, the first active joint slowest.
  const auto n = static_cast<Eigen::Index>(active_.size());
  Eigen::Matrix<double, 3, Eigen::Dynamic> value(3, n), slope(3, n);
  std::vector<int> sizes(static_cast<std::size_t>(n));
  for (Eigen::Index k = 0; k < n; ++k) {
    const double x = q[active_[static_cast<std::size_t>(k)]];
    if (prismatic_[static_cast<std::size_t>(k)]) {
      value.col(k) << 1.0, x, 0.0;
      slope.col(k) << 0.0, 1.0, 0.0;
      sizes[static_cast<std::size_t>(k)] = 2;
    } else {
      value.col(k) << 1.0, std::cos(x), std::sin(x);
      slope.col(k) << 0.0, -std::sin(x), std::cos(x);
      sizes[static_cast<std::size_t>(k)] = 3;
    }
  }
  std::vector<const double*> factors(static_cast<std::size_t>(n));
  for (Eigen::Index k = 0; k < n; ++k) factors[static_cast<std::size_t>(k)] = value.col(k).data();
  kron(factors, sizes, phi.data());
  if (d) {
    d->resize(f, n);
    for (Eigen::Index k = 0; k < n; ++k) {
      factors[static_cast<std::size_t>(k)] = slope.col(k).data();
      kron(factors, sizes, d->col(k).data());
      factors[static_cast<std::size_t>(k)] = value.col(k).data();
    }
  }
}

void SurrogateModel::add(const Eigen::VectorXd& q, const Eigen::Vector3d& p) {
  Eigen::VectorXd phi;
  features_at(q, phi, nullptr);
  gram_.selfadjointView<Eigen::Lower>().rankUpdate(phi);
  moment_ += phi * p.head(dims_).transpose();
  ++observations_;
}

void SurrogateModel::fit() {
  if (observations_ == 0) return;
  Eigen::MatrixXd a = gram_.selfadjointView<Eigen::Lower>();
  const double ridge = kRidge * std::max(a.trace() / static_cast<double>(features()), 1e-300);
  a.diagonal().array() += ridge;
  weights_ = a.ldlt().solve(moment_);
  if (!weights_.allFinite()) weights_.setZero();
  fitted_ = observations_;
}

Eigen::Vector3d SurrogateModel::predict(const Eigen::VectorXd& q) const {
  Eigen::VectorXd phi;
  features_at(q, phi, nullptr);
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  p.head(dims_) = weights_.transpose() * phi;
  return p;
}

Eigen::Vector3d SurrogateModel::predict(const Eigen::VectorXd& q, Eigen::MatrixXd& jacobian) const {
  Eigen::VectorXd phi;
  Eigen::MatrixXd d;
  features_at(q, phi, &d);
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  p.head(dims_) = weights_.transpose() * phi;
  jacobian = weights_.transpose() * d;
  return p;
}

void SurrogateModel::restore(const State& st, const std::string& what) {
  const Eigen::Index f = gram_.rows(), d = moment_.cols();
  if (st.gram.rows() != f || st.gram.cols() != f || st.moment.rows() != f || st.moment.cols() != d ||
      st.weights.rows() != f || st.weights.cols() != d) {
    detail::fail(what, " must hold ", f, " features x ", d, " coordinates for this robot");
  }
  if (!st.gram.allFinite() || !st.moment.allFinite() || !st.weights.allFinite()) {
    detail::fail(what, " must be finite");
  }
  if (st.observations < 0 || st.fitted < 0 || st.fitted > st.observations) {
    detail::fail(what, " counts must satisfy 0 <= fitted <= observations, got ", st.fitted, " and ", st.observations);
  }
  gram_ = st.gram;
  moment_ = st.moment;
  weights_ = st.weights;
  observations_ = st.observations;
  fitted_ = st.fitted;
}

void SurrogateModel::clear() {
  gram_.setZero();
  moment_.setZero();
  weights_.setZero();
  observations_ = 0;
  fitted_ = 0;
}

}  // namespace marl_ik
