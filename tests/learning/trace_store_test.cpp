#include "learning/trace_store.h"

#include <gtest/gtest.h>

#include "learning/error.h"

namespace cosearch::learning {
namespace {

TEST(Delta, EncodesOnlyTheChangedEntriesAndAppliesBack) {
  const std::vector<float> prev{1, 2, 3, 4};
  const std::vector<float> cur{1, 5, 3, -0.0f};
  Delta d;
  encode_delta(prev, cur, d);
  ASSERT_EQ(d.index.size(), 2u);  // entry 1 and entry 3 (-0 differs from 4 and in bits)
  EXPECT_EQ(d.index[0], 1);
  EXPECT_EQ(d.index[1], 3);
  std::vector<float> x = prev;
  apply_delta(d, x);
  EXPECT_EQ(x, cur);
}

TEST(MemoryTraceStore, ReadsBackTheRolloutBitForBitAndStoresAMapAsItsChanges) {
  // A 25x25 map observation in which one cell changes per step: 3 steps, 1 env, 2 agents.
  TaskSpec spec{.num_agents = 2, .obs_dim = 625, .state_dim = 625, .num_actions = 9, .max_steps = 3};
  Rollout r;
  r.resize(3, 1, spec);
  for (int t = 0; t < 3; ++t) {
    for (int i = 0; i < 2; ++i) {
      float* o = r.obs.data() + r.agent_index(t, 0, i) * 625;
      for (int c = 0; c < 625; ++c) o[c] = 0.5f;
      for (int k = 0; k <= t; ++k) o[k] = 0.9f;  // cells 0..t resolved so far
      r.action[r.agent_index(t, 0, i)] = t + i;
      r.mask[r.agent_index(t, 0, i) * 9 + 2] = 1;
    }
    for (int c = 0; c < 625; ++c) r.state[static_cast<std::size_t>(t) * 625 + c] = 0.25f;
    r.reward[r.agent_index(t, 0, 1)] = 0.125f * static_cast<float>(t);
  }
  r.truncated[2] = 1;
  MemoryTraceStore store;
  EXPECT_EQ(store.write_rollout(r), 0);
  Rollout back;
  store.read_rollout(0, back);
  EXPECT_TRUE(back == r);
  // Stored entries: step 0 all 625 per agent and 625 of state; then 1 cell per agent per step.
  EXPECT_EQ(store.stored_obs_entries(), 2 * 625 + 625 + 2 * 2);
  EXPECT_THROW(store.read_rollout(1, back), Error);
}

}  // namespace
}  // namespace cosearch::learning
