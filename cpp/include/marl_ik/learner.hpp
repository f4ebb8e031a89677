#pragma once
/// \file learner.hpp
/// The paper's learner: a team of independent Sarsa(lambda) agents, one per
/// unlocked joint, that all learn from the one global reward. The solver
/// (solver.hpp) runs episodes, restarts and budgets around it; the TD step lives here.

#include <cstdint>
#include <vector>

#include "marl_ik/agent.hpp"

namespace marl_ik {

/// Step-size, discount and trace settings of a SarsaTeam (from SolverConfig).
struct SarsaParams {
  double alpha = 0.16;             ///< step size per active feature
  double gamma = 1.0;              ///< discount
  double lambda = 0.9;             ///< trace decay
  double trace_cutoff = 0.01;      ///< traces below this are dropped
  double divergence_limit = 1e9;   ///< |TD error| above this (or non-finite) is divergence
};

/// n independent learners over the same tile features. Each agent keeps its own
/// weights and eligibility traces and picks its own action; they share only the
/// state and the reward (independent learners, Claus & Boutilier 1998).
class SarsaTeam {
 public:
  /// n_agents learners over `tilings` active features out of n_features, n_actions each.
  SarsaTeam(int n_agents, int n_features, int n_actions, int tilings, TraceMode mode, SarsaParams params);

  int size() const { return static_cast<int>(agents_.size()); }
  /// Forgets everything learnt (zero weights, no traces): the start of a solve.
  void reset();
  /// Starts an episode in the state whose active features are s[0..tilings):
  /// clears the traces and picks each agent's first action (epsilon-greedy).
  void begin_episode(const int32_t* s, double epsilon, Rng& rng);
  /// Each agent's action index into the action set, size size().
  const std::vector<int>& actions() const { return a_; }
  /// The actions led into the goal (terminal): delta = r - Q(s, a) for each agent.
  void learn_terminal(double r);
  /// The actions led to state s_next with reward r (not terminal): each agent picks
  /// its next action a' there (epsilon-greedy), then learns from
  /// delta = r + gamma Q(s', a') - Q(s, a). Returns false if some |delta| diverged.
  bool learn_step(double r, const int32_t* s_next, double epsilon, Rng& rng);

  /// The agents, for inspection.
  const std::vector<JointAgent>& agents() const { return agents_; }
  std::vector<JointAgent>& agents() { return agents_; }
  /// Bytes held by every agent's weights and traces.
  std::size_t memory_bytes() const;

 private:
  std::vector<JointAgent> agents_;
  int tilings_;
  SarsaParams p_;
  std::vector<int32_t> s_;  // the current state's active features
  std::vector<int> a_, a_next_;
};

}  // namespace marl_ik
