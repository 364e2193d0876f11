#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "learning/algo/mixer.h"
#include "learning/algo/ppo.h"
#include "learning/algo/replay.h"

namespace cosearch::learning {

/// QMIX / IQL settings. The learner follows pymarl's q_learner (Rashid et al. 2018): mixer
/// embed 32, hypernet 64, double Q, gradient norm clipped at 10, lr 5e-4, epsilon 1 -> 0.05
/// linearly. Beyond pymarl (docs/QMIX.md): the agent networks are feed-forward, so the
/// replay holds transitions and an update samples `batch_size` of them; updates come every
/// `update_every` environment steps, `minibatches` gradient steps each (pymarl: one step of
/// 32 episodes per episode), so the replay ratio is minibatches * batch_size / update_every
/// sampled transitions per environment step; the target networks are copied every
/// `target_update_steps` environment steps (pymarl counts 200 episodes); epsilon anneals
/// over a number of episodes that the trainer derives from a fraction of the run. Adam
/// replaces pymarl's RMSprop (same lr) so that one optimiser serves every algorithm.
struct QmixConfig {
  bool mixer = true;              ///< QMIX; false = IQL (independent Q-learners)
  bool share_parameters = false;  ///< one Q network for all agents (+ agent id)
  NetShape agent{};               ///< the Q network's trunk (like the actor's)
  int mixer_embed = 32;
  int hypernet_embed = 64;
  double lr = 5e-4;
  double adam_eps = 1e-5;
  double max_grad_norm = 10.0;
  double gamma = 0.99;
  bool double_q = true;
  int buffer_steps = 50000;        ///< replay capacity in stored steps
  int batch_size = 32;             ///< transitions per minibatch
  int update_every = 4;            ///< environment steps (summed over envs) between rounds
  int minibatches = 1;             ///< gradient steps per round
  int learning_starts = 1000;      ///< transitions held before the first round
  int target_update_steps = 2000;  ///< environment steps between target-network copies
  double epsilon_start = 1.0;
  double epsilon_finish = 0.05;
  int epsilon_anneal_episodes = 50;  ///< finished episodes over which epsilon falls linearly
};

/// Every problem of cfg (keys prefixed "qmix.").
ConfigProblems validate(const QmixConfig& cfg);

/// QMIX and IQL over the multi-agent task interface. Finished episodes (Rollouts of one
/// environment, last_* holding the final inputs) go into a TransitionReplay; act() counts
/// environment steps and train_due() runs the update rounds they call for. Targets take the
/// masked argmax (double Q: of the online network) over the next step's allowed actions.
/// QMIX learns from the team reward (the mean of the agents' rewards), IQL each agent from
/// its own reward.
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
  std::int64_t episodes() const { return episodes_; }
  const TransitionReplay& replay() const { return replay_; }
  /// The current exploration rate (linear in finished episodes).
  double epsilon() const;

  /// Epsilon-greedy among the allowed actions for `in.envs` environments; counts in.envs
  /// environment steps.
  void act(const StepBatch& in, std::span<std::int32_t> actions);
  /// Greedy (masked argmax of Q) for one agent.
  int greedy_action(int agent, std::span<const float> obs, std::span<const std::uint8_t> mask);
  /// Adds one finished episode (a Rollout of one environment) to the replay.
  void add_episode(const Rollout& episode);
  /// Runs the update rounds that the environment steps counted so far call for (none until
  /// the replay holds learning_starts transitions; rounds missed before that are skipped).
  /// Returns the gradient steps taken; last_loss() is the mean TD loss of the latest round.
  int train_due();
  double last_loss() const { return last_loss_; }
  /// One gradient step on a sampled minibatch; returns its TD loss. Requires a transition
  /// in the replay. Allocates nothing once warm (after the first call).
  double train_step();

  void save(CheckpointWriter& w) const;
  void load(CheckpointReader& r);
  static void read_header(CheckpointReader& r, TaskSpec& task, QmixConfig& cfg);

 private:
  NetSpec agent_spec() const;
  void agent_input(int k, const float* obs, int rows, MatrixF& out) const;
  void collect_params();
  // The steps of train_step, by concern.
  const MatrixF& batch_input(std::size_t k, bool next);
  void q_values();
  double td_gradient();
  void apply_gradient();
  void update_targets_if_due();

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
  std::int64_t episodes_ = 0;
  std::int64_t rounds_ = 0;            // update rounds passed (run or skipped)
  std::int64_t last_target_step_ = 0;  // env_steps_ at the latest target copy
  double last_loss_ = 0;
  TransitionReplay replay_;
  // Acting.
  MatrixF in_;
  MaskMatrix mask_;
  Net<float>::Cache cache_;
  // Training workspace, sized by the first train_step and reused.
  struct Workspace {
    TransitionBatch batch;
    std::vector<MatrixF> in, next_in;  // shared parameters: the stacked inputs with agent id
    std::vector<Net<float>::Cache> online, online_next, target_next;
    MatrixF chosen, target, dq;  // (B, agents)
    MatrixF qtot, qtot_target, dqtot;
    Mixer<float>::Cache mix, mix_target;
    std::vector<MatrixF> dout;
  } ws_;
};

}  // namespace cosearch::learning
