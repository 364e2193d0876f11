#include "learning/algo/replay.h"

#include <cmath>
#include <set>

#include <gtest/gtest.h>

namespace cosearch::learning {
namespace {

// Two agents; each observation is a 2 x 2 map of one channel (4 floats) and one more float;
// the state is the two maps interleaved per cell, then the two tails: 10 floats.
TaskSpec mapped_task() {
  return TaskSpec{.num_agents = 2,
                  .obs_dim = 5,
                  .state_dim = 10,
                  .num_actions = 3,
                  .obs_map = MapShape{2, 2, 1},
                  .state_map = MapShape{2, 2, 2},
                  .max_steps = 8};
}

// Agent i's observation at step t: map values spread over [0, 1] with an irregular pattern,
// the tail a distinct number; the state built side by side (or perturbed when `own_state`).
Rollout episode(const TaskSpec& s, int steps, float reward0, bool own_state) {
  Rollout r;
  r.resize(steps, 1, s);
  auto fill = [&](float* obs, float* state, float t) {
    for (int i = 0; i < 2; ++i) {
      const auto fi = static_cast<float>(i);
      for (int p = 0; p < 4; ++p) {
        const float v = std::fmod(0.137f * (t + 1) * static_cast<float>(p + 1) + 0.31f * fi, 1.0f);
        obs[i * 5 + p] = v;
        state[p * 2 + i] = v;
      }
      obs[i * 5 + 4] = 10.0f * t + fi;
      state[8 + i] = 10.0f * t + fi;
    }
    if (own_state) state[0] += 0.5f;
  };
  for (int t = 0; t < steps; ++t) {
    fill(r.obs.data() + t * 10, r.state.data() + t * 10, static_cast<float>(t));
    for (int i = 0; i < 2; ++i) {
      r.action[r.agent_index(t, 0, i)] = (t + i) % 3;
      r.reward[r.agent_index(t, 0, i)] = reward0 + static_cast<float>(t);
    }
    for (int k = 0; k < 6; ++k) r.mask[static_cast<std::size_t>(t * 6 + k)] = 1;
  }
  r.terminated[static_cast<std::size_t>(steps - 1)] = 1;
  fill(r.last_obs.data(), r.last_state.data(), static_cast<float>(steps));
  for (int k = 0; k < 6; ++k) r.last_mask[static_cast<std::size_t>(k)] = k == 4 ? 0 : 1;
  return r;
}

TEST(TransitionReplay, RowBytesOfTheSearchTask) {
  // Search, ego view, 3 UAVs: a 25 x 25 x 2 map (1250 floats) and 2 + 8 pose floats per agent,
  // 9 actions, the state the ego views side by side. Per agent 1250 codes + lo + step (8 B) +
  // 10 floats (40 B) = 1298 B; then 27 mask bytes, 3 action bytes, 3 float rewards (12 B)
  // and one flag byte: 3 * 1298 + 27 + 3 + 12 + 1 = 3937 B, against 3 * 1260 * 4 +
  // (3750 + 30) * 4 = 30,240 B of floats for obs and state.
  const TaskSpec s{.num_agents = 3,
                   .obs_dim = 1260,
                   .state_dim = 3780,
                   .num_actions = 9,
                   .obs_map = MapShape{25, 25, 2},
                   .state_map = MapShape{25, 25, 6},
                   .max_steps = 500};
  TransitionReplay replay(s, 1000);
  EXPECT_EQ(replay.row_bytes(), 3937u);
  EXPECT_EQ(replay.allocated_bytes(), 0u);  // nothing until the first episode
}

TEST(TransitionReplay, QuantisesMapsWithinHalfAStepAndRebuildsTheState) {
  const TaskSpec s = mapped_task();
  const Rollout ep = episode(s, 4, 1.0f, /*own_state=*/false);
  TransitionReplay replay(s, 100);
  replay.add_episode(ep);
  EXPECT_EQ(replay.transitions(), 4);
  EXPECT_FALSE(replay.stores_states());
  Rng rng(7);
  TransitionBatch b;
  std::set<int> seen;
  for (int draw = 0; draw < 50; ++draw) {
    replay.sample(8, rng, b);
    for (int k = 0; k < 8; ++k) {
      // The reward names the step: reward0 + t.
      const int t = static_cast<int>(b.reward(k, 0)) - 1;
      seen.insert(t);
      for (int i = 0; i < 2; ++i) {
        const float* want = ep.obs.data() + (t * 2 + i) * 5;
        const float* want_next =
            t + 1 < 4 ? ep.obs.data() + ((t + 1) * 2 + i) * 5 : ep.last_obs.data() + i * 5;
        // Bound: (hi - lo) / 510 of this agent's map at that step (<= 1 / 510 here).
        for (int p = 0; p < 4; ++p) {
          EXPECT_NEAR(b.obs[static_cast<std::size_t>(i)](k, p), want[p], 1.0 / 510 + 1e-6);
          EXPECT_NEAR(b.next_obs[static_cast<std::size_t>(i)](k, p), want_next[p],
                      1.0 / 510 + 1e-6);
          EXPECT_EQ(b.state(k, p * 2 + i), b.obs[static_cast<std::size_t>(i)](k, p));
        }
        EXPECT_EQ(b.obs[static_cast<std::size_t>(i)](k, 4), want[4]);  // tails exact
        EXPECT_EQ(b.state(k, 8 + i), want[4]);
        EXPECT_EQ(b.action[static_cast<std::size_t>(k * 2 + i)], (t + i) % 3);
      }
      EXPECT_EQ(b.not_done[static_cast<std::size_t>(k)], t == 3 ? 0.0f : 1.0f);
      // The next mask of the last transition is the episode's last mask (action 1 of agent 1 off).
      EXPECT_EQ(b.next_mask[static_cast<std::size_t>(k * 6 + 4)], t == 3 ? 0 : 1);
    }
  }
  EXPECT_EQ(seen, (std::set<int>{0, 1, 2, 3}));
}

TEST(TransitionReplay, KeepsAStateThatIsNotTheObservationsSideBySide) {
  const TaskSpec s = mapped_task();
  const Rollout ep = episode(s, 3, 1.0f, /*own_state=*/true);
  TransitionReplay replay(s, 10);
  replay.add_episode(ep);
  EXPECT_TRUE(replay.stores_states());
  // Rows then states: 10 rows of 2 * (4 + 8 + 4) + 6 + 2 + 8 + 1 = 49 B, and 10 x 10 floats.
  EXPECT_EQ(replay.row_bytes(), 49u);
  EXPECT_EQ(replay.allocated_bytes(), 10u * 49u + 10u * 10u * 4u);
  Rng rng(3);
  TransitionBatch b;
  replay.sample(16, rng, b);
  for (int k = 0; k < 16; ++k) {
    const int t = static_cast<int>(b.reward(k, 0)) - 1;
    for (int j = 0; j < 10; ++j)
      EXPECT_EQ(b.state(k, j), ep.state[static_cast<std::size_t>(t * 10 + j)]);
  }
}

TEST(TransitionReplay, OverwritesTheOldestRowsFirst) {
  // Capacity 5 rows; two episodes of 2 steps need 3 rows each. The second episode's final
  // row overwrites row 0, the first episode's step 0 (reward 1), so the transitions left are
  // episode 1's step 1 (reward 2) and episode 2's steps (rewards 3 and 4).
  const TaskSpec s = mapped_task();
  TransitionReplay replay(s, 5);
  replay.add_episode(episode(s, 2, 1.0f, false));
  EXPECT_EQ(replay.transitions(), 2);
  replay.add_episode(episode(s, 2, 3.0f, false));
  EXPECT_EQ(replay.transitions(), 3);
  Rng rng(11);
  TransitionBatch b;
  std::set<float> rewards;
  for (int draw = 0; draw < 20; ++draw) {
    replay.sample(4, rng, b);
    for (int k = 0; k < 4; ++k) rewards.insert(b.reward(k, 0));
  }
  EXPECT_EQ(rewards, (std::set<float>{2.0f, 3.0f, 4.0f}));
}

}  // namespace
}  // namespace cosearch::learning
