#include "learning/algo/qmix.h"

#include <gtest/gtest.h>

#include "tests/support/allocation_counter.h"

namespace cosearch::learning {
namespace {

// A small task with a map, so that the conv path runs too: 2 agents, a 4 x 4 x 1 map and 2
// more floats each, 5 actions, the state the two observations side by side.
TaskSpec small_task() {
  return TaskSpec{.num_agents = 2,
                  .obs_dim = 18,
                  .state_dim = 36,
                  .num_actions = 5,
                  .obs_map = MapShape{4, 4, 1},
                  .state_map = MapShape{4, 4, 2},
                  .max_steps = 20};
}

Rollout small_episode(const TaskSpec& s, int steps) {
  Rollout r;
  r.resize(steps, 1, s);
  Rng rng(5);
  for (float& v : r.obs) v = static_cast<float>(rng.uniform());
  for (float& v : r.state) v = static_cast<float>(rng.uniform());
  for (float& v : r.last_obs) v = static_cast<float>(rng.uniform());
  for (float& v : r.last_state) v = static_cast<float>(rng.uniform());
  for (std::size_t k = 0; k < r.mask.size(); ++k) r.mask[k] = k % 5 == 3 ? 0 : 1;
  for (std::size_t k = 0; k < r.last_mask.size(); ++k) r.last_mask[k] = k % 5 == 1 ? 0 : 1;
  for (std::size_t k = 0; k < r.action.size(); ++k) r.action[k] = static_cast<int>(k % 3);
  for (std::size_t k = 0; k < r.reward.size(); ++k) r.reward[k] = static_cast<float>(k % 7) * 0.1f;
  r.terminated[static_cast<std::size_t>(steps - 1)] = 1;
  return r;
}

QmixConfig small_config(bool mixer, bool share) {
  QmixConfig c;
  c.mixer = mixer;
  c.share_parameters = share;
  c.agent.conv_channels = {4};
  c.agent.hidden = {16};
  c.buffer_steps = 100;
  c.batch_size = 8;
  c.learning_starts = 8;
  return c;
}

TEST(Qmix, AWarmTrainStepAllocatesNothing) {
  for (bool mixer : {true, false}) {
    for (bool share : {false, true}) {
      Qmix q(small_task(), small_config(mixer, share), 1);
      q.add_episode(small_episode(small_task(), 20));
      const std::uint64_t cold = test_support::allocation_count();
      q.train_step();                                          // sizes every workspace
      EXPECT_GT(test_support::allocation_count() - cold, 0u);  // the counter sees this code
      q.train_step();
      const std::uint64_t before = test_support::allocation_count();
      const double loss = q.train_step();
      EXPECT_EQ(test_support::allocation_count() - before, 0u)
          << "mixer " << mixer << ", shared " << share;
      EXPECT_GT(loss, 0.0);
    }
  }
}

TEST(Qmix, UpdatesEveryFewStepsWithSeveralMinibatches) {
  // update_every 4, minibatches 3, learning_starts 8: act() on 2 environments counts 2 steps.
  // After 6 calls (12 steps) the replay has no transition yet, so rounds 1-3 are skipped;
  // then an episode of 20 steps arrives and 4 more calls (20 steps) call for rounds 4 and 5:
  // 2 rounds of 3 gradient steps.
  QmixConfig c = small_config(true, false);
  c.update_every = 4;
  c.minibatches = 3;
  Qmix q(small_task(), c, 1);
  const TaskSpec s = small_task();
  std::vector<float> obs(2 * 2 * 18, 0.5f), state(2 * 36, 0.5f);
  std::vector<std::uint8_t> mask(2 * 2 * 5, 1);
  std::vector<std::int32_t> actions(4);
  const StepBatch in{2, obs, mask, state};
  for (int k = 0; k < 6; ++k) q.act(in, actions);
  EXPECT_EQ(q.train_due(), 0);
  q.add_episode(small_episode(s, 20));
  for (int k = 0; k < 4; ++k) q.act(in, actions);
  EXPECT_EQ(q.train_due(), 6);
  EXPECT_EQ(q.updates(), 6);
  EXPECT_EQ(q.env_steps(), 20);
  EXPECT_EQ(q.train_due(), 0);  // nothing new is due
}

TEST(Qmix, EpsilonFallsLinearlyOverTheAnnealEpisodes) {
  // 1 -> 0.05 over 10 episodes: after 4 episodes 1 - 0.4 * 0.95 = 0.62; after 10 and more 0.05.
  QmixConfig c = small_config(true, false);
  c.epsilon_anneal_episodes = 10;
  Qmix q(small_task(), c, 1);
  EXPECT_DOUBLE_EQ(q.epsilon(), 1.0);
  const Rollout ep = small_episode(small_task(), 3);
  for (int k = 0; k < 4; ++k) q.add_episode(ep);
  EXPECT_NEAR(q.epsilon(), 0.62, 1e-12);
  for (int k = 0; k < 8; ++k) q.add_episode(ep);
  EXPECT_NEAR(q.epsilon(), 0.05, 1e-12);
}

}  // namespace
}  // namespace cosearch::learning
