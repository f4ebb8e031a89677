#include "marl_ik/models/continuum.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "../validation.hpp"

namespace marl_ik {

using detail::fail;

namespace {

// sigma_i = 2 pi (i - 1) / 3: the tendons' angles from the section's x axis.
constexpr double kSqrt3 = 1.7320508075688772;
constexpr double kSeriesBelow = 1e-4;  // |theta| below which sin(t)/t and (1 - cos t)/t use their series

/// sin(t) / t, and (1 - cos t) / t, without a division at t = 0. The series are cut
/// after t^4 and t^5: the first term left out is below 1e-26 for |t| < 1e-4.
double sinc(double t) {
  if (std::abs(t) < kSeriesBelow) {
    const double t2 = t * t;
    return 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0);
  }
  return std::sin(t) / t;
}
double versinc(double t) {
  if (std::abs(t) < kSeriesBelow) {
    const double t2 = t * t;
    return t / 2.0 * (1.0 - t2 / 12.0 * (1.0 - t2 / 30.0));
  }
  const double h = std::sin(0.5 * t);  // 1 - cos t = 2 sin^2(t / 2): no cancellation for small t
  return 2.0 * h * h / t;
}

class ContinuumWorkspace : public ForwardModelWorkspace {
 public:
  explicit ContinuumWorkspace(const ContinuumModel& model) : model_(model) {}
  Eigen::Vector3d tip(const Eigen::VectorXd& q) override { return model_.tip(q); }
  Eigen::Isometry3d frame(const Eigen::VectorXd& q) override { return model_.frame(q); }
  Eigen::Matrix3Xd points(const Eigen::VectorXd& q, int per_section) override {
    return model_.points(q, per_section);
  }

 private:
  const ContinuumModel& model_;  // ForwardKinematics keeps the model alive
};

std::string default_name(const ContinuumParams& p) {
  std::ostringstream out;
  out << "continuum-" << p.sections << "x";
  if (p.lengths.empty()) {
    out << p.section_length * 1000.0 << "mm";
  } else {
    out << "var";
  }
  if (p.actuation == ContinuumActuation::Tendons) out << "-tendons";
  return out.str();
}

}  // namespace

std::string to_string(ContinuumActuation actuation) {
  return actuation == ContinuumActuation::Bend ? "bend" : "tendons";
}

ContinuumActuation parse_continuum_actuation(const std::string& text) {
  if (text == "bend") return ContinuumActuation::Bend;
  if (text == "tendons") return ContinuumActuation::Tendons;
  fail("actuation must be 'bend' or 'tendons', got '", text, "'");
}

void ContinuumParams::validate() const {
  if (sections < 1 || sections > kMaxSections) {
    fail("sections must be in [1, ", kMaxSections, "], got ", sections);
  }
  detail::require_finite("section_length", section_length);
  if (section_length <= 0.0) fail("section_length must be > 0, got ", section_length);
  if (!lengths.empty()) {
    detail::require_size("lengths", static_cast<Eigen::Index>(lengths.size()), sections);
    for (std::size_t i = 0; i < lengths.size(); ++i) {
      if (!(std::isfinite(lengths[i]) && lengths[i] > 0.0)) fail("lengths[", i, "] must be finite and > 0, got ", lengths[i]);
    }
  }
  if (!length_scale.empty()) {
    detail::require_size("length_scale", static_cast<Eigen::Index>(length_scale.size()), sections);
    for (std::size_t i = 0; i < length_scale.size(); ++i) {
      if (!(std::isfinite(length_scale[i]) && length_scale[i] > 0.0)) {
        fail("length_scale[", i, "] must be finite and > 0, got ", length_scale[i]);
      }
    }
  }
  if (!phi_offset.empty()) {
    detail::require_size("phi_offset", static_cast<Eigen::Index>(phi_offset.size()), sections);
    for (std::size_t i = 0; i < phi_offset.size(); ++i) {
      detail::require_finite("phi_offset[" + std::to_string(i) + "]", phi_offset[i]);
    }
  }
  if (actuation == ContinuumActuation::Bend) {
    detail::require_finite("bend_max", bend_max);
    if (bend_max <= 0.0 || bend_max > 2.0 * M_PI) fail("bend_max must be in (0, 2 pi], got ", bend_max);
  } else {
    detail::require_finite("tendon_radius", tendon_radius);
    if (tendon_radius <= 0.0) fail("tendon_radius must be > 0, got ", tendon_radius);
    const double longest = lengths.empty() ? section_length : *std::max_element(lengths.begin(), lengths.end());
    if (tendon_radius > longest) {  // its bends (tendon length differences / radius) would be ~ 0
      std::ostringstream m;
      m << "tendon_radius must be at most the longest section (" << longest << " m), got " << tendon_radius;
      throw std::invalid_argument(m.str());
    }
    detail::require_finite("stretch", stretch);
    if (stretch <= 0.0 || stretch >= 1.0) fail("stretch must be in (0, 1), got ", stretch);
  }
}

ContinuumParams ContinuumParams::stiff_flop() {
  ContinuumParams p;
  p.sections = 3;
  p.section_length = 0.05;
  p.actuation = ContinuumActuation::Tendons;
  p.tendon_radius = 0.01;
  p.stretch = 0.2;
  p.name = "stiff_flop";
  return p;
}

ContinuumParams ContinuumParams::bend_40mm(int sections) {
  ContinuumParams p;
  p.sections = sections;
  p.section_length = 0.04;
  p.actuation = ContinuumActuation::Bend;
  p.bend_max = M_PI / 2;
  p.name = "continuum-" + std::to_string(sections) + "x40mm";
  return p;
}

ContinuumParams ContinuumParams::preset(const std::string& name) {
  if (name == "stiff_flop") return stiff_flop();
  if (name == "2x40") return bend_40mm(2);
  if (name == "3x40") return bend_40mm(3);
  fail("preset must be 'stiff_flop', '2x40' or '3x40', got '", name, "'");
}

Eigen::Isometry3d arc_transform(const ArcParams& arc, double s) {
  const double t = arc.theta * s, l = arc.length * s;
  const double c = std::cos(arc.phi), si = std::sin(arc.phi);
  const double ct = std::cos(t), st = std::sin(t);
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  // Rz(phi) Ry(theta) Rz(-phi), written out.
  Eigen::Matrix3d r;
  r << c * c * ct + si * si, c * si * (ct - 1.0), c * st,  //
      c * si * (ct - 1.0), si * si * ct + c * c, si * st,  //
      -c * st, -si * st, ct;
  out.linear() = r;
  const double v = l * versinc(t);  // (l / theta)(1 - cos theta)
  out.translation() << c * v, si * v, l * sinc(t);
  return out;
}

ArcParams arc_from_tendons(double l1, double l2, double l3, double tendon_radius) {
  // l - l_i = l kappa d cos(sigma_i - phi) = a cos sigma_i + b sin sigma_i with
  // a = theta d cos phi, b = theta d sin phi; summing against cos / sin sigma_i:
  ArcParams arc;
  arc.length = (l1 + l2 + l3) / 3.0;
  const double a = (l2 + l3 - 2.0 * l1) / 3.0;
  const double b = (l3 - l2) / kSqrt3;
  const double m = std::hypot(a, b);
  arc.theta = m / tendon_radius;
  arc.phi = m > 0.0 ? std::atan2(b, a) : 0.0;
  return arc;
}

Eigen::Vector3d tendons_from_arc(const ArcParams& arc, double tendon_radius) {
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    out[i] = arc.length - arc.theta * tendon_radius * std::cos(2.0 * M_PI * i / 3.0 - arc.phi);
  }
  return out;
}

ContinuumModel::ContinuumModel(ContinuumParams params) : params_(std::move(params)) { params_.validate(); }

int ContinuumModel::n_joints() const { return params_.sections * per_section(); }

std::unique_ptr<ForwardModelWorkspace> ContinuumModel::workspace() const {
  return std::make_unique<ContinuumWorkspace>(*this);
}

void ContinuumModel::check_limits(const Eigen::VectorXd& lower, const Eigen::VectorXd&) const {
  if (params_.actuation != ContinuumActuation::Tendons) return;
  for (Eigen::Index j = 0; j < lower.size(); ++j) {
    if (!(lower[j] > 0.0)) {
      fail("lower[", j, "] (section", j / 3 + 1, "_l", j % 3 + 1, ") = ", lower[j], ": a tendon length must stay > 0");
    }
  }
}

std::optional<ReachBound> ContinuumModel::reach_bound(const Eigen::VectorXd& lower,
                                                      const Eigen::VectorXd& upper) const {
  // A section's chord is never longer than its arc, so the sum of the arc lengths
  // bounds |tip - base|. A tendon section's arc length is the mean of its three
  // lengths, at most the mean of their upper limits.
  // length_scale scales each arc, and so its share of the bound.
  ReachBound bound;
  for (int i = 0; i < params_.sections; ++i) {
    const double scale = params_.length_scale.empty() ? 1.0 : params_.length_scale[static_cast<std::size_t>(i)];
    if (params_.actuation == ContinuumActuation::Bend) {
      bound.reach += params_.length(i) * scale;
    } else {
      double sum = 0.0;
      for (int k = 0; k < 3; ++k) sum += std::max(std::abs(lower[3 * i + k]), std::abs(upper[3 * i + k]));
      bound.reach += sum / 3.0 * scale;
    }
  }
  return bound;
}

std::string ContinuumModel::content() const {
  std::ostringstream out;
  out.precision(17);
  out << "continuum " << to_string(params_.actuation) << " sections " << params_.sections << " lengths";
  for (int i = 0; i < params_.sections; ++i) out << " " << params_.length(i);
  if (params_.actuation == ContinuumActuation::Tendons) out << " tendon_radius " << params_.tendon_radius;
  for (const auto& [key, values] : {std::pair{"length_scale", &params_.length_scale},
                                    std::pair{"phi_offset", &params_.phi_offset}}) {
    if (values->empty()) continue;  // without them the content is as before
    out << " " << key;
    for (double v : *values) out << " " << v;
  }
  return out.str();
}

ArcParams ContinuumModel::arc(const Eigen::VectorXd& q, int i) const {
  ArcParams a = params_.actuation == ContinuumActuation::Bend
                    ? ArcParams{q[2 * i], q[2 * i + 1], params_.length(i)}
                    : arc_from_tendons(q[3 * i], q[3 * i + 1], q[3 * i + 2], params_.tendon_radius);
  // Only when given: without them the arithmetic, and so the FK, is bit for bit as before.
  const auto k = static_cast<std::size_t>(i);
  if (!params_.length_scale.empty()) a.length *= params_.length_scale[k];
  if (!params_.phi_offset.empty()) a.phi += params_.phi_offset[k];
  return a;
}

std::vector<Eigen::Isometry3d> ContinuumModel::section_frames(const Eigen::VectorXd& q) const {
  std::vector<Eigen::Isometry3d> out;
  out.reserve(params_.sections);
  Eigen::Isometry3d f = Eigen::Isometry3d::Identity();
  for (int i = 0; i < params_.sections; ++i) {
    f = f * arc_transform(arc(q, i));
    out.push_back(f);
  }
  return out;
}

Eigen::Vector3d ContinuumModel::tip(const Eigen::VectorXd& q) const {
  Eigen::Isometry3d f = Eigen::Isometry3d::Identity();
  for (int i = 0; i < params_.sections - 1; ++i) f = f * arc_transform(arc(q, i));
  return f * arc_transform(arc(q, params_.sections - 1)).translation();
}

Eigen::Isometry3d ContinuumModel::frame(const Eigen::VectorXd& q) const {
  // The arithmetic of tip(), so that the translation is tip(q) bit for bit (the product
  // of two isometries rounds its translation differently from isometry times vector).
  Eigen::Isometry3d f = Eigen::Isometry3d::Identity();
  for (int i = 0; i < params_.sections - 1; ++i) f = f * arc_transform(arc(q, i));
  const Eigen::Isometry3d last = arc_transform(arc(q, params_.sections - 1));
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = f.linear() * last.linear();
  out.translation() = f * last.translation();
  return out;
}

Eigen::Matrix3Xd ContinuumModel::points(const Eigen::VectorXd& q, int per_section) const {
  const int k = std::max(per_section, 1);
  Eigen::Matrix3Xd out(3, 1 + params_.sections * k);
  out.col(0).setZero();
  Eigen::Isometry3d f = Eigen::Isometry3d::Identity();
  for (int i = 0; i < params_.sections; ++i) {
    const ArcParams a = arc(q, i);
    for (int j = 1; j <= k; ++j) out.col(1 + i * k + j - 1) = f * arc_transform(a, double(j) / k).translation();
    f = f * arc_transform(a);
  }
  return out;
}

const ContinuumParams* continuum_params(const Robot& robot) {
  const auto* model = dynamic_cast<const ContinuumModel*>(&robot.model());
  return model ? &model->params() : nullptr;
}

Robot Robot::continuum(const ContinuumParams& params) {
  auto model = std::make_shared<ContinuumModel>(params);  // validates
  const ContinuumParams& p = model->params();
  ArmDescription arm;
  const int n = model->n_joints();
  arm.lower.resize(n);
  arm.upper.resize(n);
  arm.rest.resize(n);
  for (int i = 0; i < p.sections; ++i) {
    const std::string section = "section" + std::to_string(i + 1);
    if (p.actuation == ContinuumActuation::Bend) {
      arm.joint_names.push_back(section + "_theta");
      arm.joint_names.push_back(section + "_phi");
      arm.lower.segment<2>(2 * i) << 0.0, -M_PI;
      arm.upper.segment<2>(2 * i) << p.bend_max, M_PI;
      arm.rest.segment<2>(2 * i).setZero();  // straight up
    } else {
      const double l = p.length(i);
      for (int k = 1; k <= 3; ++k) arm.joint_names.push_back(section + "_l" + std::to_string(k));
      arm.lower.segment<3>(3 * i).setConstant(l * (1.0 - p.stretch));
      arm.upper.segment<3>(3 * i).setConstant(l * (1.0 + p.stretch));
      arm.rest.segment<3>(3 * i).setConstant(l);  // straight, at rest length
    }
  }
  arm.dims = 3;
  arm.name = p.name.empty() ? default_name(p) : p.name;
  arm.base_link = "base";
  arm.tip_link = "tip";
  return from_model(std::move(model), std::move(arm));
}

}  // namespace marl_ik
