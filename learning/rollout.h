#pragma once

#include <cstdint>
#include <vector>

#include "learning/task.h"

namespace cosearch::learning {

/// One rollout of `steps` steps of `envs` parallel environments: everything a PPO update
/// reads, and what the trace store logs. Arrays are time-major: index [t][e][agent][...].
/// The transitions are complete: an update computed from a stored Rollout equals the one
/// computed from the live one bit for bit.
struct Rollout {
  int steps = 0;
  int envs = 0;
  TaskSpec spec{};

  std::vector<float> obs;              ///< [t][e][i][obs_dim], before the step's action
  std::vector<float> state;            ///< [t][e][state_dim]
  std::vector<std::uint8_t> mask;      ///< [t][e][i][num_actions]
  std::vector<std::int32_t> action;    ///< [t][e][i]
  /// [t][e][i] the teacher's action where the trainer asked for one after the imitation
  /// (TrainerConfig::imitation_anchor), -1 elsewhere (imitation's labels are in `action`).
  std::vector<std::int32_t> label;
  std::vector<float> log_prob;         ///< [t][e][i] of the action under the acting policy
  std::vector<float> value;            ///< [t][e][i] critic output (normalised if ValueNorm)
  std::vector<float> reward;           ///< [t][e][i]
  std::vector<float> next_value;       ///< [t][e][i] critic output on the observation after t
  std::vector<std::uint8_t> terminated;  ///< [t][e]
  std::vector<std::uint8_t> truncated;   ///< [t][e]
  /// The inputs after the last step, before any reset ([e][i][...]): QMIX's last target.
  std::vector<float> last_obs;
  std::vector<float> last_state;
  std::vector<std::uint8_t> last_mask;

  /// Sizes every array for (steps, envs, spec), zero-filled.
  void resize(int num_steps, int num_envs, const TaskSpec& task);
  std::size_t agent_index(int t, int e, int i) const {
    return (static_cast<std::size_t>(t) * envs + e) * spec.num_agents + i;
  }
  std::size_t env_index(int t, int e) const { return static_cast<std::size_t>(t) * envs + e; }
  bool operator==(const Rollout&) const = default;
};

}  // namespace cosearch::learning
