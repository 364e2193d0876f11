#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "learning/algo/mixer.h"
#include "learning/algo/ppo.h"

namespace cosearch::learning {

/// QMIX / IQL settings; defaults follow SPEC and pymarl (Rashid et al. 2018): mixer embed
/// 32, hypernet 64, double Q, target networks every 200 updates, 5000-episode replay,
/// batches of 32 episodes, epsilon 1 -> 0.05 over 50,000 steps. Adam replaces pymarl's
/// RMSprop (same lr 5e-4) so that one optimiser serves every algorithm.
struct QmixConfig {
  bool mixer = true;               ///< QMIX; false = IQL (independent Q-learners)
  bool share_parameters = false;   ///< one Q network for all agents (+ agent id)
  NetShape agent{};                ///< the Q network's trunk (like the actor's)
  int mixer_embed = 32;
  int hypernet_embed = 64;
  double lr = 5e-4;
  double adam_eps = 1e-5;
  double max_grad_norm = 10.0;
  double gamma = 0.99;
  bool double_q = true;
  int target_update_interval = 200;  ///< in updates
  int buffer_episodes = 5000;
  int batch_episodes = 32;
  double epsilon_start = 1.0;
  double epsilon_finish = 0.05;
  int epsilon_anneal_steps = 50000;  ///< environment steps (summed over environments)
  int updates_per_episode = 1;
};

ConfigProblems validate(const QmixConfig& cfg);

/// QMIX and IQL over the multi-agent task interface. Episodes (Rollouts of one environment,
/// last_* holding the final inputs) go into a replay buffer; each update samples
/// batch_episodes of them. Targets use masked argmax (double Q) over the next step's
/// allowed actions. QMIX learns from the team reward (the mean of the agents' rewards),
/// IQL each agent from its own reward.
class Qmix {
 public:
  Qmix(const TaskSpec& task, const QmixConfig& config, std::uint64_t seed);
  Qmix(const Qmix&) = delete;  // params_ points into this object's networks
  Qmix& operator=(const Qmix&) = delete;
  Qmix(Qmix&&) = default;

  const TaskSpec& task() const { return task_; }
  const QmixConfig& config() const { return cfg_; }
  std::int64_t updates() const { return updates_; }
  std::int64_t env_steps() const { return env_steps_; }
  /// The current exploration rate (linear in env_steps).
  double epsilon() const;

  /// Epsilon-greedy among the allowed actions for `in.envs` environments; counts in.envs
  /// environment steps.
  void act(const StepBatch& in, std::span<std::int32_t> actions);
  /// Greedy (masked argmax of Q) for one agent.
  int greedy_action(int agent, std::span<const float> obs, std::span<const std::uint8_t> mask);
  /// Adds one finished episode (a Rollout of one environment) to the replay buffer,
  /// replacing the oldest once buffer_episodes are held.
  void add_episode(const Rollout& episode);
  std::size_t buffered_episodes() const { return buffer_.size(); }
  /// One update from a sampled batch; returns the loss (requires batch_episodes buffered).
  double train_step();

  void save(CheckpointWriter& w) const;
  void load(CheckpointReader& r);
  static void read_header(CheckpointReader& r, TaskSpec& task, QmixConfig& cfg);

 private:
  NetSpec agent_spec() const;
  void agent_input(int k, const float* obs, int rows, MatrixF& out) const;
  void collect_params();

  TaskSpec task_;
  QmixConfig cfg_;
  std::vector<Net<float>> q_, q_target_;
  Mixer<float> mixer_, mixer_target_;
  ParamList<float> params_;
  Adam<float> opt_;
  Rng act_rng_;
  Rng update_rng_;
  std::int64_t updates_ = 0;
  std::int64_t env_steps_ = 0;
  std::vector<Rollout> buffer_;
  std::size_t next_slot_ = 0;
  MatrixF in_;
  MaskMatrix mask_;
  Net<float>::Cache cache_;
};

}  // namespace cosearch::learning
