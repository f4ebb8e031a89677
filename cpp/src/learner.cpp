#include "marl_ik/learner.hpp"

#include <algorithm>
#include <cmath>

namespace marl_ik {

SarsaTeam::SarsaTeam(int n_agents, int n_features, int n_actions, int tilings, TraceMode mode,
                     SarsaParams params)
    : tilings_(tilings), p_(params), s_(tilings), a_(n_agents), a_next_(n_agents) {
  agents_.reserve(n_agents);
  for (int i = 0; i < n_agents; ++i) agents_.emplace_back(n_features, n_actions, mode);
}

void SarsaTeam::reset() {
  for (auto& agent : agents_) agent.reset();
}

void SarsaTeam::begin_episode(const int32_t* s, double epsilon, Rng& rng) {
  std::copy_n(s, tilings_, s_.begin());
  for (auto& agent : agents_) agent.clear_traces();
  for (int i = 0; i < size(); ++i) a_[i] = agents_[i].choose(s_.data(), tilings_, epsilon, rng);
}

void SarsaTeam::learn_terminal(double r) {
  for (int i = 0; i < size(); ++i) agents_[i].visit(s_.data(), tilings_, a_[i]);
  for (int i = 0; i < size(); ++i) {
    agents_[i].learn(p_.alpha, r - agents_[i].value(s_.data(), tilings_, a_[i]));
  }
}

bool SarsaTeam::learn_step(double r, const int32_t* s_next, double epsilon, Rng& rng) {
  for (int i = 0; i < size(); ++i) agents_[i].visit(s_.data(), tilings_, a_[i]);
  const double trace_decay = p_.gamma * p_.lambda;
  bool ok = true;
  for (int i = 0; i < size(); ++i) {
    JointAgent& agent = agents_[i];
    a_next_[i] = agent.choose(s_next, tilings_, epsilon, rng);
    const double delta = r + p_.gamma * agent.value(s_next, tilings_, a_next_[i]) - agent.value(s_.data(), tilings_, a_[i]);
    if (!std::isfinite(delta) || std::abs(delta) > p_.divergence_limit) ok = false;
    agent.learn_and_decay(p_.alpha, delta, trace_decay, p_.trace_cutoff);
  }
  std::copy_n(s_next, tilings_, s_.begin());
  std::swap(a_, a_next_);
  return ok;
}

std::size_t SarsaTeam::memory_bytes() const {
  std::size_t bytes = 0;
  for (const auto& agent : agents_) bytes += agent.memory_bytes();
  return bytes;
}

}  // namespace marl_ik
