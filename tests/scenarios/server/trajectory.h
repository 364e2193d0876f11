#pragma once
// The deterministic episode that every server test drives, through the server and in-process
// alike: the same seed and the same action rule must give byte-identical trajectories.

#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "core/random.h"
#include "learning/task.h"

namespace cosearch::scenarios::server::testing {

/// Agent `agent`'s action at step `t`: the first allowed action at or after
/// (7 t + 3 agent + seed) mod A, cyclically. The Python tests use the same rule.
inline int rule_action(std::int64_t t, int agent, std::uint64_t seed,
                       std::span<const std::uint8_t> mask) {
  const auto a_count = static_cast<std::uint64_t>(mask.size());
  const std::uint64_t start = (static_cast<std::uint64_t>(t) * 7 +
                               static_cast<std::uint64_t>(agent) * 3 + seed) % a_count;
  for (std::uint64_t k = 0; k < a_count; ++k) {
    const std::uint64_t a = (start + k) % a_count;
    if (mask[a]) return static_cast<int>(a);
  }
  return -1;
}

template <class T>
void append_bytes(std::vector<std::uint8_t>& out, std::span<const T> v) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(v.data());
  out.insert(out.end(), p, p + v.size_bytes());
}

/// The bytes of one step's reply arrays in the trajectory's order: reward (absent after a
/// reset), obs, mask, state.
struct Trajectory {
  std::vector<std::uint8_t> bytes;
  std::vector<learning::Metric> metrics;
  std::int64_t steps = 0;
  double reward_sum = 0;
};

/// Runs episode `episode` of seed `seed` (the rule a server reset with that seed follows)
/// whole, in-process, with the rule's actions.
inline Trajectory run_in_process(learning::Task& task, std::uint64_t seed,
                                 std::uint64_t episode = 0) {
  Trajectory tr;
  task.reset(core::episode_seed(seed, episode));
  const learning::TaskSpec s = task.spec();
  const auto n = static_cast<std::size_t>(s.num_agents);
  const auto d = static_cast<std::size_t>(s.obs_dim);
  const auto m = static_cast<std::size_t>(s.num_actions);
  std::vector<float> obs(n * d), state(static_cast<std::size_t>(s.state_dim)), reward(n);
  std::vector<std::uint8_t> mask(n * m);
  std::vector<int> actions(n);
  auto record = [&](bool with_reward) {
    for (std::size_t i = 0; i < n; ++i) {
      task.observation(static_cast<int>(i), std::span<float>(obs).subspan(i * d, d));
      task.action_mask(static_cast<int>(i), std::span<std::uint8_t>(mask).subspan(i * m, m));
    }
    task.state(state);
    if (with_reward) append_bytes(tr.bytes, std::span<const float>(reward));
    append_bytes(tr.bytes, std::span<const float>(obs));
    append_bytes(tr.bytes, std::span<const std::uint8_t>(mask));
    append_bytes(tr.bytes, std::span<const float>(state));
  };
  record(false);
  for (;;) {
    for (std::size_t i = 0; i < n; ++i) {
      actions[i] = rule_action(tr.steps, static_cast<int>(i), seed,
                               std::span<const std::uint8_t>(mask).subspan(i * m, m));
    }
    const learning::StepOutcome o = task.step(actions, reward);
    ++tr.steps;
    for (const float r : reward) tr.reward_sum += r;
    record(true);
    if (o.done()) break;
  }
  task.episode_metrics(tr.metrics);
  return tr;
}

}  // namespace cosearch::scenarios::server::testing
