#pragma once
/// \file agent.hpp
/// One joint's learner: a linear Q-function over tile features and its own
/// sparse eligibility traces, updated by Sarsa(lambda).

#include <cstdint>
#include <random>
#include <vector>

namespace marl_ik {

/// Eligibility trace rule for the features of the action taken.
enum class TraceMode {
  Accumulating,  ///< e += 1 (the paper, eq. 5)
  Replacing,     ///< e = 1, and the other actions' traces on those features are cleared
};

/// The random source of one solve: a 64-bit Mersenne Twister with
/// platform-independent draws, so the same seed gives the same numbers everywhere.
class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  /// Uniform double in [0, 1).
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform integer in [0, n), n >= 1.
  int below(int n) { return static_cast<int>(engine_() % static_cast<uint64_t>(n)); }

 private:
  std::mt19937_64 engine_;
};

/// An independent learner for one joint. Q(s, a) = sum over the T active
/// features f of w[f, a] (eq. 6). Traces are a sparse list of the non-zero
/// entries; an entry is dropped once it falls below the cut-off, so a step
/// costs O(T * steps-until-cut-off), never O(n_features).
///
/// With replacing traces at most one action of a feature has a trace (the
/// others are cleared), so the trace list is keyed by feature; with
/// accumulating traces it is keyed by (feature, action).
class JointAgent {
 public:
  /// n_features: tile features (T * tiles per tiling); n_actions: size of the action set.
  JointAgent(int n_features, int n_actions, TraceMode mode = TraceMode::Replacing);

  int n_actions() const { return n_actions_; }
  int n_features() const { return n_features_; }
  TraceMode trace_mode() const { return mode_; }

  /// Q(s, a) for the state whose active features are features[0..T).
  double value(const int32_t* features, int tilings, int action) const;
  /// Q(s, a) of every action into out[0..n_actions).
  void values(const int32_t* features, int tilings, double* out) const;
  /// epsilon-greedy action for that state; ties among the greedy actions are
  /// broken uniformly at random.
  int choose(const int32_t* features, int tilings, double epsilon, Rng& rng) const;

  /// Marks (s, a) as visited: raises the traces of its T features by the trace rule.
  void visit(const int32_t* features, int tilings, int action);
  /// w += alpha * delta * e over the non-zero traces.
  void learn(double alpha, double delta);
  /// e *= decay; entries below `cutoff` are dropped.
  void decay_traces(double decay, double cutoff);
  /// learn(alpha, delta) then decay_traces(decay, cutoff), in one pass over the traces.
  void learn_and_decay(double alpha, double delta, double decay, double cutoff);
  /// Drops every trace (start of an episode).
  void clear_traces();
  /// Back to the state of a new agent (zero weights, no traces), in time
  /// proportional to the features visited since the last reset.
  void reset();

  /// Number of non-zero traces held.
  int trace_count() const { return static_cast<int>(traces_.size()); }
  /// Trace of weight (feature, action), 0 if none.
  double trace(int32_t feature, int action) const;
  /// Weight w[feature, action].
  double weight(int32_t feature, int action) const { return w_[index(feature, action)]; }
  /// All weights, row-major (feature, action), size n_features * n_actions.
  const std::vector<double>& weights() const { return w_; }
  /// The features visited since the last reset: the only ones whose weights may be non-zero.
  const std::vector<int32_t>& touched_features() const { return touched_; }
  /// Sets the n_actions weights of `feature` (a restored agent; Solver::load).
  void set_weights(int32_t feature, const std::vector<double>& row);
  /// Bytes held by weights and traces.
  std::size_t memory_bytes() const;

 private:
  struct Trace {
    int32_t index;  // weight index feature * n_actions + action
    int32_t key;    // its key in slot_
    double value;
  };
  int32_t index(int32_t feature, int action) const { return feature * n_actions_ + action; }
  int32_t key(int32_t feature, int action) const {
    return mode_ == TraceMode::Replacing ? feature : index(feature, action);
  }
  void drop(std::size_t position);

  int n_features_;
  int n_actions_;
  TraceMode mode_;
  std::vector<double> w_;        // n_features * n_actions, actions of a feature contiguous
  std::vector<Trace> traces_;    // the non-zero traces
  std::vector<int32_t> slot_;    // key -> position in traces_, or -1
  std::vector<int32_t> touched_;        // features visited since the last reset
  std::vector<uint8_t> touched_flag_;   // per feature: in touched_
  mutable std::vector<double> q_;  // scratch: Q of every action, sized n_actions
  mutable std::vector<int> ties_;  // scratch for tie-breaking, sized n_actions
};

}  // namespace marl_ik
