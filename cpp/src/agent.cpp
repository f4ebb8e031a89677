#include "marl_ik/agent.hpp"

#include "validation.hpp"

namespace marl_ik {

JointAgent::JointAgent(int n_features, int n_actions)
    : n_features_(n_features), n_actions_(n_actions) {
  if (n_features < 1) detail::fail("n_features must be >= 1, got ", n_features);
  if (n_actions < 1) detail::fail("n_actions must be >= 1, got ", n_actions);
  const std::size_t n = static_cast<std::size_t>(n_features) * n_actions;
  w_.assign(n, 0.0);
  slot_.assign(n, -1);
  ties_.reserve(n_actions);
  traces_.reserve(256);
}

double JointAgent::value(const int32_t* features, int tilings, int action) const {
  double q = 0.0;
  for (int k = 0; k < tilings; ++k) q += w_[index(features[k], action)];
  return q;
}

int JointAgent::choose(const int32_t* features, int tilings, double epsilon, Rng& rng) const {
  if (epsilon > 0.0 && rng.uniform() < epsilon) return rng.below(n_actions_);
  double best = -INFINITY;
  ties_.clear();
  for (int a = 0; a < n_actions_; ++a) {
    const double q = value(features, tilings, a);
    if (q > best) {
      best = q;
      ties_.clear();
      ties_.push_back(a);
    } else if (q == best) {
      ties_.push_back(a);
    }
  }
  return ties_.size() == 1 ? ties_[0] : ties_[rng.below(static_cast<int>(ties_.size()))];
}

void JointAgent::visit(const int32_t* features, int tilings, int action, TraceMode mode) {
  for (int k = 0; k < tilings; ++k) {
    const int32_t f = features[k];
    if (mode == TraceMode::Replacing) {
      for (int a = 0; a < n_actions_; ++a) {
        const int32_t s = slot_[index(f, a)];
        if (a != action && s >= 0) drop(static_cast<std::size_t>(s));
      }
    }
    const int32_t i = index(f, action);
    if (slot_[i] >= 0) {
      Trace& t = traces_[slot_[i]];
      t.value = mode == TraceMode::Replacing ? 1.0 : t.value + 1.0;
    } else {
      slot_[i] = static_cast<int32_t>(traces_.size());
      traces_.push_back({i, 1.0});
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

void JointAgent::clear_traces() {
  for (const Trace& t : traces_) slot_[t.index] = -1;
  traces_.clear();
}

double JointAgent::trace(int32_t feature, int action) const {
  const int32_t s = slot_[index(feature, action)];
  return s >= 0 ? traces_[s].value : 0.0;
}

std::size_t JointAgent::memory_bytes() const {
  return w_.capacity() * sizeof(double) + slot_.capacity() * sizeof(int32_t) +
         traces_.capacity() * sizeof(Trace) + ties_.capacity() * sizeof(int);
}

void JointAgent::drop(std::size_t position) {
  slot_[traces_[position].index] = -1;
  if (position + 1 != traces_.size()) {
    traces_[position] = traces_.back();
    slot_[traces_[position].index] = static_cast<int32_t>(position);
  }
  traces_.pop_back();
}

}  // namespace marl_ik
