#pragma once

// Small tasks with known optima for the learning tests.

#include <array>
#include <vector>

#include "learning/rng.h"
#include "learning/task.h"

namespace cosearch::learning::testing {

/// One agent, one step: a context c in {0, 1, 2} (one-hot), 4 actions of which action 3 is
/// always masked; reward 1 for action (c + 1) % 3, else 0. Optimal return 1.
class BanditTask final : public Task {
 public:
  TaskSpec spec() const override {
    return TaskSpec{.num_agents = 1, .obs_dim = 3, .state_dim = 3, .num_actions = 4, .max_steps = 1};
  }
  void reset(std::uint64_t seed) override {
    Rng rng{seed};
    context_ = static_cast<int>(rng.uniform_int(3));
  }
  StepOutcome step(std::span<const int> actions, std::span<float> rewards) override {
    rewards[0] = actions[0] == (context_ + 1) % 3 ? 1.0f : 0.0f;
    return {.terminated = true};
  }
  void observation(int, std::span<float> out) const override {
    for (int k = 0; k < 3; ++k) out[static_cast<std::size_t>(k)] = k == context_ ? 1.0f : 0.0f;
  }
  void action_mask(int, std::span<std::uint8_t> out) const override {
    out[0] = out[1] = out[2] = 1;
    out[3] = 0;
  }
  void state(std::span<float> out) const override { observation(0, out); }
  void set_context(int c) { context_ = c; }

 private:
  int context_ = 0;
};

/// BanditTask with a teacher whose choice, (c + 2) % 3, earns nothing: a policy that plays it
/// learned from the teacher's labels, not from the reward (imitation tests).
class TaughtBanditTask final : public Task {
 public:
  TaskSpec spec() const override { return bandit_.spec(); }
  void reset(std::uint64_t seed) override {
    bandit_.reset(seed);
    std::vector<float> obs(3);
    bandit_.observation(0, obs);
    context_ = obs[0] > 0 ? 0 : obs[1] > 0 ? 1 : 2;
  }
  StepOutcome step(std::span<const int> a, std::span<float> r) override {
    return bandit_.step(a, r);
  }
  void observation(int i, std::span<float> out) const override { bandit_.observation(i, out); }
  void action_mask(int i, std::span<std::uint8_t> out) const override {
    bandit_.action_mask(i, out);
  }
  void state(std::span<float> out) const override { bandit_.state(out); }
  bool reference_actions(std::span<int> out) override {
    out[0] = (context_ + 2) % 3;
    return true;
  }

 private:
  BanditTask bandit_;
  int context_ = 0;
};

/// Two agents, one step, constant observation; shared reward from a 3x3 coordination matrix
/// with its unique optimum 4 at joint action (0, 0), a 3 at (2, 2) and a 2 at (1, 1).
class MatrixGameTask final : public Task {
 public:
  static constexpr std::array<std::array<float, 3>, 3> kPayoff{
      {{4, 0, 0}, {0, 2, 0}, {0, 0, 3}}};
  TaskSpec spec() const override {
    return TaskSpec{.num_agents = 2, .obs_dim = 1, .state_dim = 1, .num_actions = 3, .max_steps = 1};
  }
  void reset(std::uint64_t) override {}
  StepOutcome step(std::span<const int> a, std::span<float> rewards) override {
    const float r = kPayoff[static_cast<std::size_t>(a[0])][static_cast<std::size_t>(a[1])] / 4.0f;
    rewards[0] = rewards[1] = r;
    return {.terminated = true};
  }
  void observation(int, std::span<float> out) const override { out[0] = 1.0f; }
  void action_mask(int, std::span<std::uint8_t> out) const override { out[0] = out[1] = out[2] = 1; }
  void state(std::span<float> out) const override { out[0] = 1.0f; }
};

/// The two-step game of the QMIX paper (Rashid et al. 2018, Fig. 3): in state 1 agent 1's
/// action picks state 2A (action 0: every joint action pays 7) or 2B (action 1: payoff
/// [[0, 1], [1, 8]]). Both agents see the state (one-hot of 1, 2A, 2B). Optimal return 8.
class TwoStepGameTask final : public Task {
 public:
  TaskSpec spec() const override {
    return TaskSpec{.num_agents = 2, .obs_dim = 3, .state_dim = 3, .num_actions = 2, .max_steps = 2};
  }
  void reset(std::uint64_t) override { s_ = 0; }
  StepOutcome step(std::span<const int> a, std::span<float> rewards) override {
    float r = 0;
    bool end = false;
    if (s_ == 0) {
      s_ = a[0] == 0 ? 1 : 2;
    } else {
      if (s_ == 1) {
        r = 7;
      } else {
        static constexpr float kB[2][2] = {{0, 1}, {1, 8}};
        r = kB[a[0]][a[1]];
      }
      end = true;
    }
    rewards[0] = rewards[1] = r;
    return {.terminated = end};
  }
  void observation(int, std::span<float> out) const override {
    for (int k = 0; k < 3; ++k) out[static_cast<std::size_t>(k)] = k == s_ ? 1.0f : 0.0f;
  }
  void action_mask(int, std::span<std::uint8_t> out) const override { out[0] = out[1] = 1; }
  void state(std::span<float> out) const override { observation(0, out); }

 private:
  int s_ = 0;
};

}  // namespace cosearch::learning::testing
