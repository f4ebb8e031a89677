#include "marl_ik/agent.hpp"

#include <algorithm>

#include "validation.hpp"

namespace marl_ik {

JointAgent::JointAgent(int n_features, int n_actions, TraceMode mode)
    : n_features_(n_features), n_actions_(n_actions), mode_(mode) {
  if (n_features < 1) detail::fail("n_features must be >= 1, got ", n_features);
  if (n_actions < 1) detail::fail("n_actions must be >= 1, got ", n_actions);
  const std::size_t n = static_cast<std::size_t>(n_features) * n_actions;
  w_.assign(n, 0.0);
  slot_.assign(mode == TraceMode::Replacing ? static_cast<std::size_t>(n_features) : n, -1);
  touched_flag_.assign(n_features, 0);
  q_.resize(n_actions);
  ties_.reserve(n_actions);
  traces_.reserve(256);
}

double JointAgent::value(const int32_t* features, int tilings, int action) const {
  double q = 0.0;
  for (int k = 0; k < tilings; ++k) q += w_[index(features[k], action)];
  return q;
}

void JointAgent::values(const int32_t* features, int tilings, double* out) const {
  for (int a = 0; a < n_actions_; ++a) out[a] = 0.0;
  for (int k = 0; k < tilings; ++k) {
    const double* row = &w_[index(features[k], 0)];
    for (int a = 0; a < n_actions_; ++a) out[a] += row[a];
  }
}

int JointAgent::choose(const int32_t* features, int tilings, double epsilon, Rng& rng) const {
  if (epsilon > 0.0 && rng.uniform() < epsilon) return rng.below(n_actions_);
  values(features, tilings, q_.data());
  // Two passes keep the loops free of hard-to-predict branches: the maximum,
  // then the actions that attain it.
  double best = q_[0];
  for (int a = 1; a < n_actions_; ++a) best = std::max(best, q_[a]);
  ties_.clear();
  for (int a = 0; a < n_actions_; ++a) {
    if (q_[a] == best) ties_.push_back(a);
  }
  return ties_.size() == 1 ? ties_[0] : ties_[rng.below(static_cast<int>(ties_.size()))];
}

void JointAgent::visit(const int32_t* features, int tilings, int action) {
  for (int k = 0; k < tilings; ++k) {
    const int32_t f = features[k];
    const int32_t i = index(f, action);
    const int32_t s = slot_[key(f, action)];
    if (s < 0) {
      slot_[key(f, action)] = static_cast<int32_t>(traces_.size());
      traces_.push_back({i, key(f, action), 1.0});
      if (!touched_flag_[f]) {  // only traced features ever change their weights
        touched_flag_[f] = 1;
        touched_.push_back(f);
      }
    } else if (mode_ == TraceMode::Replacing) {
      traces_[s].index = i;  // e = 1 for this action, 0 for the other actions of f
      traces_[s].value = 1.0;
    } else {
      traces_[s].value += 1.0;
    }
  }
}

void JointAgent::learn(double alpha, double delta) {
  const double step = alpha * delta;
  for (const Trace& t : traces_) w_[t.index] += step * t.value;
}

void JointAgent::decay_traces(double decay, double cutoff) {
  for (std::size_t p = 0; p < traces_.size();) {
    traces_[p].value *= decay;
    if (traces_[p].value < cutoff) {
      drop(p);  // moves the last entry into p, which is visited next
    } else {
      ++p;
    }
  }
}

void JointAgent::learn_and_decay(double alpha, double delta, double decay, double cutoff) {
  const double step = alpha * delta;
  for (std::size_t p = 0; p < traces_.size();) {
    Trace& t = traces_[p];
    w_[t.index] += step * t.value;
    t.value *= decay;
    if (t.value < cutoff) {
      drop(p);  // the moved-in last entry has not been updated yet: visit p again
    } else {
      ++p;
    }
  }
}

void JointAgent::clear_traces() {
  for (const Trace& t : traces_) slot_[t.key] = -1;
  traces_.clear();
}

void JointAgent::reset() {
  clear_traces();
  for (const int32_t f : touched_) {
    std::fill_n(&w_[index(f, 0)], n_actions_, 0.0);
    touched_flag_[f] = 0;
  }
  touched_.clear();
}

void JointAgent::set_weights(int32_t feature, const std::vector<double>& row) {
  if (feature < 0 || feature >= n_features_) detail::fail("feature must be in [0, ", n_features_, "), got ", feature);
  detail::require_size("row", static_cast<Eigen::Index>(row.size()), n_actions_);
  std::copy(row.begin(), row.end(), w_.begin() + index(feature, 0));
  if (!touched_flag_[feature]) {
    touched_flag_[feature] = 1;
    touched_.push_back(feature);
  }
}

double JointAgent::trace(int32_t feature, int action) const {
  const int32_t s = slot_[key(feature, action)];
  return s >= 0 && traces_[s].index == index(feature, action) ? traces_[s].value : 0.0;
}

std::size_t JointAgent::memory_bytes() const {
  return w_.capacity() * sizeof(double) + slot_.capacity() * sizeof(int32_t) +
         traces_.capacity() * sizeof(Trace) + touched_.capacity() * sizeof(int32_t) +
         touched_flag_.capacity() + q_.capacity() * sizeof(double) + ties_.capacity() * sizeof(int);
}

void JointAgent::drop(std::size_t position) {
  slot_[traces_[position].key] = -1;
  if (position + 1 != traces_.size()) {
    traces_[position] = traces_.back();
    slot_[traces_[position].key] = static_cast<int32_t>(position);
  }
  traces_.pop_back();
}

}  // namespace marl_ik
