// End-to-end check that PPO learns through the conv trunk: a spatial task whose map is a
// two-channel HWC grid, where the right move depends on where two cells lie relative to each
// other, which no single input carries. A broken map layout, conv pass or map/tail split
// leaves the policy near its random walk.
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "learning/rng.h"
#include "learning/trainer.h"

namespace cosearch::learning {
namespace {

/// One agent on an n x n grid walks to a goal cell. The map (n x n x 2, channels innermost)
/// holds the goal's one-hot in channel 0 and the agent's in channel 1. Actions N, E, S, W and
/// stay, moves off the grid masked. Reward 1 on reaching the goal (terminated), -0.05 a
/// step; truncated after 3n steps. Start and goal are distinct cells drawn from the seed.
class GridGoalTask final : public Task {
 public:
  static constexpr int kN = 5;
  static constexpr int kDx[5] = {0, 1, 0, -1, 0};
  static constexpr int kDy[5] = {1, 0, -1, 0, 0};

  TaskSpec spec() const override {
    TaskSpec s{.num_agents = 1, .obs_dim = kN * kN * 2, .state_dim = kN * kN * 2,
               .num_actions = 5, .max_steps = 3 * kN};
    s.obs_map = s.state_map = MapShape{kN, kN, 2};
    return s;
  }
  void reset(std::uint64_t seed) override {
    Rng rng{seed};
    const int a = static_cast<int>(rng.uniform_int(kN * kN));
    int g = static_cast<int>(rng.uniform_int(kN * kN - 1));
    if (g >= a) ++g;
    place(a % kN, a / kN, g % kN, g / kN);
  }
  void place(int x, int y, int gx, int gy) {
    x_ = x;
    y_ = y;
    gx_ = gx;
    gy_ = gy;
    steps_ = 0;
  }
  StepOutcome step(std::span<const int> actions, std::span<float> rewards) override {
    x_ += kDx[actions[0]];
    y_ += kDy[actions[0]];
    ++steps_;
    const bool at_goal = x_ == gx_ && y_ == gy_;
    rewards[0] = at_goal ? 1.0f : -0.05f;
    return {.terminated = at_goal, .truncated = !at_goal && steps_ >= 3 * kN};
  }
  void observation(int, std::span<float> out) const override {
    std::fill(out.begin(), out.end(), 0.0f);
    out[static_cast<std::size_t>((gy_ * kN + gx_) * 2)] = 1.0f;
    out[static_cast<std::size_t>((y_ * kN + x_) * 2 + 1)] = 1.0f;
  }
  void action_mask(int, std::span<std::uint8_t> out) const override {
    for (int a = 0; a < 5; ++a) {
      const int x = x_ + kDx[a], y = y_ + kDy[a];
      out[static_cast<std::size_t>(a)] = x >= 0 && y >= 0 && x < kN && y < kN ? 1 : 0;
    }
  }
  void state(std::span<float> out) const override { observation(0, out); }

 private:
  int x_ = 0, y_ = 0, gx_ = 0, gy_ = 0, steps_ = 0;
};

// The fraction of the n^2 (n^2 - 1) start/goal pairs from which the greedy policy reaches the
// goal along a shortest path (Manhattan distance steps).
double shortest_path_fraction(Policy& p) {
  constexpr int n = GridGoalTask::kN;
  GridGoalTask t;
  std::vector<float> obs(n * n * 2);
  std::vector<std::uint8_t> mask(5);
  std::vector<float> r(1);
  int ok = 0, pairs = 0;
  for (int a = 0; a < n * n; ++a) {
    for (int g = 0; g < n * n; ++g) {
      if (a == g) continue;
      ++pairs;
      t.place(a % n, a / n, g % n, g / n);
      const int d = std::abs(a % n - g % n) + std::abs(a / n - g / n);
      for (int s = 0; s < d; ++s) {
        t.observation(0, obs);
        t.action_mask(0, mask);
        const int act = p.act(0, obs, mask);
        if (t.step(std::span<const int>(&act, 1), r).terminated) {
          ++ok;
          break;
        }
      }
    }
  }
  return double(ok) / pairs;
}

TEST(Navigation, PpoThroughConvLayersLearnsShortestPaths) {
  const std::string ckpt =
      (std::filesystem::temp_directory_path() / ("cosearch_nav_" + std::to_string(::getpid()))).string();
  TrainerConfig cfg{.algorithm = Algorithm::kMappo, .episodes = 6000, .num_envs = 16,
                    .rollout_steps = 16, .seed = 7, .checkpoint_path = ckpt};
  cfg.ppo.actor.conv_channels = cfg.ppo.critic.conv_channels = {8};
  cfg.ppo.actor.hidden = cfg.ppo.critic.hidden = {64};
  cfg.ppo.epochs = 4;
  cfg.ppo.minibatches = 4;
  const TrainResult res = train([](int) { return std::make_unique<GridGoalTask>(); }, cfg);
  EXPECT_EQ(res.episodes, cfg.episodes);  // reported, though the last rollout ends more
  auto policy = Policy::load(ckpt);
  const double trained = shortest_path_fraction(*policy);
  // The untrained network of the same seed, for scale.
  TrainerConfig none = cfg;
  none.episodes = 1;
  train([](int) { return std::make_unique<GridGoalTask>(); }, none);
  const double untrained = shortest_path_fraction(*Policy::load(ckpt));
  std::filesystem::remove(ckpt);
  std::printf("shortest paths: %.3f trained, %.3f untrained, %lld env steps\n", trained, untrained,
              static_cast<long long>(res.env_steps));
  EXPECT_GT(trained, 0.9);
  EXPECT_LT(untrained, 0.3);
}

}  // namespace
}  // namespace cosearch::learning
