// Tests of marl_ik::JointAgent and Rng: sparse eligibility traces, the
// Sarsa(lambda) update against hand-computed numbers and epsilon-greedy choice.

#include <gtest/gtest.h>

#include "test_helpers.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "marl_ik/agent.hpp"

namespace {

using marl_ik::JointAgent;
using marl_ik::Rng;
using marl_ik::TraceMode;

using marl_ik::testing::contains;
using marl_ik::testing::error_message;

// A state of 4 tilings of 10 tiles each: one feature per tiling.
constexpr int kTilings = 4;
const std::vector<int32_t> kState = {3, 17, 20, 39};
const std::vector<int32_t> kOtherState = {4, 17, 25, 30};  // shares feature 17 with kState

/// Gives `action` a weight of `value` on every feature of `state` (one visit + learn).
/// The agent uses replacing traces, so the visit leaves every other action alone.
void raise_action(JointAgent& agent, const std::vector<int32_t>& state, int action, double value) {
  agent.clear_traces();
  agent.visit(state.data(), kTilings, action);
  agent.learn(1.0, value);
  agent.clear_traces();
}

// --- construction ----------------------------------------------------------------

TEST(JointAgent, StartsWithZeroWeightsAndNoTraces) {
  const JointAgent agent(40, 3);
  EXPECT_EQ(agent.n_features(), 40);
  EXPECT_EQ(agent.n_actions(), 3);
  ASSERT_EQ(agent.weights().size(), 120u);
  for (double w : agent.weights()) EXPECT_EQ(w, 0.0);
  EXPECT_EQ(agent.trace_count(), 0);
  EXPECT_EQ(agent.value(kState.data(), kTilings, 2), 0.0);
  EXPECT_GE(agent.memory_bytes(), 120u * (sizeof(double) + sizeof(int32_t)));
}

TEST(JointAgent, TraceModeDefaultsToReplacing) {
  EXPECT_EQ(JointAgent(4, 2).trace_mode(), TraceMode::Replacing);
  EXPECT_EQ(JointAgent(4, 2, TraceMode::Accumulating).trace_mode(), TraceMode::Accumulating);
}

TEST(JointAgent, RejectsEmptySizesByName) {
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { JointAgent(0, 3); }), "n_features"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { JointAgent(10, 0); }), "n_actions"));
}

// --- traces ----------------------------------------------------------------------

TEST(JointAgent, VisitCreatesOneTracePerTiling) {
  JointAgent agent(40, 3, TraceMode::Replacing);
  agent.visit(kState.data(), kTilings, 1);
  EXPECT_EQ(agent.trace_count(), kTilings);
  for (int32_t f : kState) {
    EXPECT_EQ(agent.trace(f, 1), 1.0);
    EXPECT_EQ(agent.trace(f, 0), 0.0);
    EXPECT_EQ(agent.trace(f, 2), 0.0);
  }
  EXPECT_EQ(agent.trace(0, 1), 0.0);
}

TEST(JointAgent, TracesVanishAfterDecayingBelowCutoff) {
  // 0.9^43 = 0.01078 >= 0.01 but 0.9^44 = 0.00970 < 0.01: the 44th decay drops them.
  JointAgent agent(40, 3, TraceMode::Accumulating);
  agent.visit(kState.data(), kTilings, 0);
  for (int i = 0; i < 43; ++i) agent.decay_traces(0.9, 0.01);
  EXPECT_EQ(agent.trace_count(), kTilings);
  EXPECT_NEAR(agent.trace(kState[0], 0), std::pow(0.9, 43), 1e-15);
  agent.decay_traces(0.9, 0.01);
  EXPECT_EQ(agent.trace_count(), 0);
  for (int32_t f : kState) EXPECT_EQ(agent.trace(f, 0), 0.0);
}

TEST(JointAgent, DecayDropsOnlyTheSmallTraces) {
  // Old traces (0.5 after one decay) fall below the cut-off 0.3 on the next decay, new ones stay.
  JointAgent agent(40, 3, TraceMode::Accumulating);
  agent.visit(kState.data(), kTilings, 0);
  agent.decay_traces(0.5, 0.3);
  agent.visit(kOtherState.data(), kTilings, 2);
  EXPECT_EQ(agent.trace_count(), 2 * kTilings);
  agent.decay_traces(0.5, 0.3);
  EXPECT_EQ(agent.trace_count(), kTilings);
  for (int32_t f : kOtherState) EXPECT_EQ(agent.trace(f, 2), 0.5);
  for (int32_t f : kState) EXPECT_EQ(agent.trace(f, 0), 0.0);
}

TEST(JointAgent, ReplacingTraceIsSetToExactlyOne) {
  JointAgent agent(40, 3, TraceMode::Replacing);
  agent.visit(kState.data(), kTilings, 1);
  agent.decay_traces(0.7, 0.01);
  agent.visit(kState.data(), kTilings, 1);
  EXPECT_EQ(agent.trace_count(), kTilings);
  for (int32_t f : kState) EXPECT_EQ(agent.trace(f, 1), 1.0);
}

TEST(JointAgent, ReplacingTraceClearsOtherActionsOnSameFeatures) {
  JointAgent agent(40, 3, TraceMode::Replacing);
  agent.visit(kState.data(), kTilings, 0);
  agent.visit(kOtherState.data(), kTilings, 2);
  // kOtherState shares feature 17 with kState: its action-0 trace is cleared, the others stay.
  EXPECT_EQ(agent.trace(17, 0), 0.0);
  EXPECT_EQ(agent.trace(17, 2), 1.0);
  EXPECT_EQ(agent.trace(3, 0), 1.0);
  EXPECT_EQ(agent.trace(20, 0), 1.0);
  EXPECT_EQ(agent.trace(39, 0), 1.0);
  EXPECT_EQ(agent.trace_count(), 2 * kTilings - 1);
  // Visiting the same state with another action moves every trace to that action.
  agent.visit(kState.data(), kTilings, 1);
  for (int32_t f : kState) {
    EXPECT_EQ(agent.trace(f, 0), 0.0);
    EXPECT_EQ(agent.trace(f, 1), 1.0);
    EXPECT_EQ(agent.trace(f, 2), 0.0);
  }
  EXPECT_EQ(agent.trace_count(), 2 * kTilings - 1);  // 4 on kState, 3 left on kOtherState
}

TEST(JointAgent, AccumulatingTraceAddsOne) {
  JointAgent agent(40, 3, TraceMode::Accumulating);
  agent.visit(kState.data(), kTilings, 1);
  agent.decay_traces(0.5, 0.01);
  agent.visit(kState.data(), kTilings, 1);
  agent.visit(kState.data(), kTilings, 2);
  EXPECT_EQ(agent.trace_count(), 2 * kTilings);
  for (int32_t f : kState) {
    EXPECT_EQ(agent.trace(f, 1), 1.5);  // 1 * 0.5 + 1
    EXPECT_EQ(agent.trace(f, 2), 1.0);  // the other action's trace is kept
  }
}

TEST(JointAgent, ClearTracesDropsEverything) {
  JointAgent agent(40, 3, TraceMode::Accumulating);
  agent.visit(kState.data(), kTilings, 1);
  agent.visit(kOtherState.data(), kTilings, 0);
  agent.clear_traces();
  EXPECT_EQ(agent.trace_count(), 0);
  for (int32_t f : kState) EXPECT_EQ(agent.trace(f, 1), 0.0);
  agent.learn(0.5, 1.0);  // no trace, no change
  for (double w : agent.weights()) EXPECT_EQ(w, 0.0);
}

// --- Sarsa(lambda) update ----------------------------------------------------------

TEST(JointAgent, SarsaUpdateMatchesHandComputation) {
  // 4 features in 2 tilings (features 0-1 and 2-3), 2 actions.
  // s1 = {0, 2}, s2 = {1, 2}: the states share feature 2.
  JointAgent agent(4, 2, TraceMode::Replacing);
  const int32_t s1[] = {0, 2};
  const int32_t s2[] = {1, 2};

  // Step 1, replacing traces: visit (s1, a0)  -> e[0,0] = e[2,0] = 1.
  //   learn(alpha 0.5, delta -1): step = -0.5 -> w[0,0] = w[2,0] = -0.5.
  //   Q(s1, a0) = w[0,0] + w[2,0] = -1.0.
  agent.visit(s1, 2, 0);
  agent.learn(0.5, -1.0);
  EXPECT_EQ(agent.weight(0, 0), -0.5);
  EXPECT_EQ(agent.weight(2, 0), -0.5);
  EXPECT_EQ(agent.value(s1, 2, 0), -1.0);
  EXPECT_EQ(agent.value(s1, 2, 1), 0.0);

  //   decay(gamma lambda = 0.8, cut-off 0.01) -> e[0,0] = e[2,0] = 0.8.
  agent.decay_traces(0.8, 0.01);
  EXPECT_DOUBLE_EQ(agent.trace(0, 0), 0.8);
  EXPECT_DOUBLE_EQ(agent.trace(2, 0), 0.8);

  // Step 2: visit (s2, a1) -> e[1,1] = 1; on feature 2 the replacing rule clears e[2,0]
  //   and sets e[2,1] = 1. Traces: e[0,0] = 0.8, e[1,1] = 1, e[2,1] = 1.
  agent.visit(s2, 2, 1);
  EXPECT_EQ(agent.trace_count(), 3);
  EXPECT_EQ(agent.trace(2, 0), 0.0);
  //   learn(alpha 0.5, delta 2): step = 1.0
  //     w[0,0] = -0.5 + 1.0 * 0.8 = 0.3
  //     w[1,1] =  0   + 1.0 * 1   = 1.0
  //     w[2,1] =  0   + 1.0 * 1   = 1.0
  //     w[2,0] = -0.5 (its trace was cleared)
  agent.learn(0.5, 2.0);
  EXPECT_NEAR(agent.weight(0, 0), 0.3, 1e-15);
  EXPECT_EQ(agent.weight(1, 1), 1.0);
  EXPECT_EQ(agent.weight(2, 1), 1.0);
  EXPECT_EQ(agent.weight(2, 0), -0.5);
  EXPECT_EQ(agent.weight(0, 1), 0.0);
  EXPECT_EQ(agent.weight(1, 0), 0.0);
  EXPECT_EQ(agent.weight(3, 0), 0.0);
  //   Q(s1, a0) = w[0,0] + w[2,0] = 0.3 - 0.5 = -0.2
  //   Q(s1, a1) = w[0,1] + w[2,1] = 0 + 1   =  1.0
  //   Q(s2, a0) = w[1,0] + w[2,0] = 0 - 0.5 = -0.5
  //   Q(s2, a1) = w[1,1] + w[2,1] = 1 + 1   =  2.0
  EXPECT_NEAR(agent.value(s1, 2, 0), -0.2, 1e-15);
  EXPECT_EQ(agent.value(s1, 2, 1), 1.0);
  EXPECT_EQ(agent.value(s2, 2, 0), -0.5);
  EXPECT_EQ(agent.value(s2, 2, 1), 2.0);
  // The weights are row-major (feature, action).
  EXPECT_EQ(agent.weights()[2 * 2 + 1], agent.weight(2, 1));
}

TEST(JointAgent, AccumulatingSarsaUpdateMatchesHandComputation) {
  // 2 tilings, s = {0, 2}; accumulating traces.
  //   visit (s, a0): e[0,0] = e[2,0] = 1; decay 0.5: 0.5; visit (s, a0) again: 1.5.
  //   visit (s, a1): e[0,1] = e[2,1] = 1 (the a0 traces are kept).
  //   learn(alpha 0.1, delta 2): step = 0.2
  //     w[f,0] = 0.2 * 1.5 = 0.3, w[f,1] = 0.2 * 1 = 0.2 for f in {0, 2}
  //   Q(s, a0) = 0.6, Q(s, a1) = 0.4.
  JointAgent agent(4, 2, TraceMode::Accumulating);
  const int32_t s[] = {0, 2};
  agent.visit(s, 2, 0);
  agent.decay_traces(0.5, 0.01);
  agent.visit(s, 2, 0);
  agent.visit(s, 2, 1);
  agent.learn(0.1, 2.0);
  EXPECT_NEAR(agent.weight(0, 0), 0.3, 1e-15);
  EXPECT_NEAR(agent.weight(2, 0), 0.3, 1e-15);
  EXPECT_NEAR(agent.weight(0, 1), 0.2, 1e-15);
  EXPECT_NEAR(agent.weight(2, 1), 0.2, 1e-15);
  EXPECT_NEAR(agent.value(s, 2, 0), 0.6, 1e-15);
  EXPECT_NEAR(agent.value(s, 2, 1), 0.4, 1e-15);
  EXPECT_EQ(agent.weight(1, 0), 0.0);
  EXPECT_EQ(agent.weight(3, 1), 0.0);
}

TEST(JointAgent, LearnAndDecayEqualsLearnThenDecay) {
  for (TraceMode mode : {TraceMode::Replacing, TraceMode::Accumulating}) {
    SCOPED_TRACE(mode == TraceMode::Replacing ? "replacing" : "accumulating");
    JointAgent fused(40, 3, mode), split(40, 3, mode);
    const std::vector<std::vector<int32_t>> states = {kState, kOtherState, kState, {5, 17, 29, 31}};
    for (int step = 0; step < 30; ++step) {
      const auto& s = states[step % states.size()];
      const int action = step % 3;
      const double delta = 0.5 - 0.1 * step;
      fused.visit(s.data(), kTilings, action);
      split.visit(s.data(), kTilings, action);
      fused.learn_and_decay(0.2, delta, 0.6, 0.05);
      split.learn(0.2, delta);
      split.decay_traces(0.6, 0.05);
      ASSERT_EQ(fused.trace_count(), split.trace_count()) << "step " << step;
    }
    EXPECT_EQ(fused.weights(), split.weights());  // bit-identical
    for (int32_t f = 0; f < 40; ++f) {
      for (int a = 0; a < 3; ++a) EXPECT_EQ(fused.trace(f, a), split.trace(f, a)) << f << ", " << a;
    }
  }
}

TEST(JointAgent, ValuesGivesEveryActionsValue) {
  JointAgent agent(40, 3);
  raise_action(agent, kState, 0, -2.0);
  raise_action(agent, kOtherState, 2, 0.5);  // shares feature 17 with kState
  double out[3] = {9.0, 9.0, 9.0};
  agent.values(kState.data(), kTilings, out);
  for (int a = 0; a < 3; ++a) EXPECT_EQ(out[a], agent.value(kState.data(), kTilings, a)) << a;
  // By hand: Q(kState, a0) = 4 features * -2 = -8; Q(kState, a2) = w[17, 2] = 0.5.
  EXPECT_EQ(out[0], -8.0);
  EXPECT_EQ(out[1], 0.0);
  EXPECT_EQ(out[2], 0.5);
}

// --- epsilon-greedy choice ---------------------------------------------------------

TEST(JointAgent, GreedyChoiceReturnsLargestValue) {
  JointAgent agent(40, 5);
  raise_action(agent, kState, 3, 0.25);
  Rng rng(1);
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(agent.choose(kState.data(), kTilings, 0.0, rng), 3);
}

TEST(JointAgent, GreedyChoicePrefersLeastNegativeValue) {
  JointAgent agent(40, 3);
  raise_action(agent, kState, 0, -2.0);
  raise_action(agent, kState, 1, -0.5);
  raise_action(agent, kState, 2, -1.0);
  Rng rng(2);
  for (int i = 0; i < 200; ++i) EXPECT_EQ(agent.choose(kState.data(), kTilings, 0.0, rng), 1);
}

TEST(JointAgent, TiesAreBrokenAtRandom) {
  const JointAgent agent(40, 5);  // all weights 0: every action is greedy
  Rng rng(42);
  std::vector<int> seen(5, 0);
  for (int i = 0; i < 1000; ++i) ++seen.at(agent.choose(kState.data(), kTilings, 0.0, rng));
  for (int a = 0; a < 5; ++a) {  // within 5 standard deviations (12.6) of the 200 expected
    EXPECT_GT(seen[a], 137) << "action " << a;  // measured 165 to 224 (was > 100, no upper bound)
    EXPECT_LT(seen[a], 263) << "action " << a;
  }
}

TEST(JointAgent, TiesAreBrokenOnlyAmongGreedyActions) {
  JointAgent agent(40, 5);
  raise_action(agent, kState, 1, 1.0);
  raise_action(agent, kState, 4, 1.0);
  Rng rng(43);
  std::vector<int> seen(5, 0);
  for (int i = 0; i < 1000; ++i) ++seen.at(agent.choose(kState.data(), kTilings, 0.0, rng));
  // Within 5 standard deviations (15.8) of the 500 expected (the two add up to 1000);
  // measured 515 and 485 (was > 300).
  EXPECT_GT(seen[1], 421);
  EXPECT_GT(seen[4], 421);
  EXPECT_EQ(seen[0] + seen[2] + seen[3], 0);
}

TEST(JointAgent, FullExplorationIsUniform) {
  JointAgent agent(40, 7);
  raise_action(agent, kState, 2, 5.0);
  Rng rng(44);
  std::vector<int> seen(7, 0);
  const int draws = 7000;
  for (int i = 0; i < draws; ++i) ++seen.at(agent.choose(kState.data(), kTilings, 1.0, rng));
  for (int a = 0; a < 7; ++a) {  // expected 1000 each, standard deviation about 30
    EXPECT_GT(seen[a], 850) << "action " << a;
    EXPECT_LT(seen[a], 1150) << "action " << a;
  }
}

TEST(JointAgent, PartialExplorationMostlyExploits) {
  JointAgent agent(40, 4);
  raise_action(agent, kState, 0, 1.0);
  Rng rng(45);
  int greedy = 0;
  const int draws = 4000;
  for (int i = 0; i < draws; ++i) greedy += agent.choose(kState.data(), kTilings, 0.2, rng) == 0;
  // P(greedy) = 0.8 + 0.2 / 4 = 0.85, standard deviation of the count about 23.
  EXPECT_NEAR(greedy, 0.85 * draws, 120);
}

// --- Rng -------------------------------------------------------------------------------

TEST(Rng, SameSeedGivesSameSequence) {
  Rng a(123), b(123), c(124);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const double x = a.uniform();
    EXPECT_EQ(x, b.uniform());
    differs = differs || x != c.uniform();
  }
  EXPECT_TRUE(differs);
}

TEST(Rng, DrawsStayInRange) {
  Rng rng(9);
  for (int i = 0; i < 10000; ++i) {
    const double u = rng.uniform();
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
    const int k = rng.below(7);
    EXPECT_GE(k, 0);
    EXPECT_LT(k, 7);
  }
  EXPECT_EQ(rng.below(1), 0);
}

}  // namespace
