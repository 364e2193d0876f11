#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/config_problem.h"
#include "learning/checkpoint.h"
#include "learning/nn/net.h"
#include "learning/nn/optim.h"
#include "learning/nn/value_norm.h"
#include "learning/rollout.h"

namespace cosearch::learning {

/// The layers of one network between the task's input and the head.
struct NetShape {
  std::vector<int> conv_channels{};  ///< 3x3 conv layers on the input's map (needs a map)
  std::vector<int> hidden{64, 64};
  Activation activation = Activation::kReLU;
  bool layer_norm = false;
  bool operator==(const NetShape&) const = default;
};

/// PPO-clip settings; defaults follow MODEL §1 and the official MAPPO implementation
/// (Yu et al. 2022): Adam lr 5e-4, eps 1e-5, 15 epochs, 1 minibatch, clip 0.2, entropy 0.01,
/// gradient clip 10, Huber value loss (delta 10) clipped, value normalisation on.
struct PpoConfig {
  bool centralized_critic = true;  ///< MAPPO: critics on the global state; false = IPPO
  bool share_parameters = false;   ///< one actor and one critic for all agents (+ agent id)
  NetShape actor{};
  NetShape critic{};
  double actor_lr = 5e-4;
  double critic_lr = 5e-4;
  double adam_eps = 1e-5;
  int epochs = 15;
  int minibatches = 1;
  double clip = 0.2;
  double entropy_coef = 0.01;
  double value_loss_coef = 1.0;
  double max_grad_norm = 10.0;
  double huber_delta = 10.0;  ///< 0: squared error e^2/2
  bool clip_value_loss = true;
  bool value_norm = true;
  bool normalize_advantages = true;
  double gamma = 0.99;
  double gae_lambda = 0.95;
};

/// Every problem of cfg (keys prefixed "ppo.").
ConfigProblems validate(const PpoConfig& cfg);

/// Figures of one update (means over epochs and minibatches, over all networks).
struct PpoStats {
  double policy_loss = 0;
  double value_loss = 0;
  double entropy = 0;
  double approx_kl = 0;
  double clip_fraction = 0;
  double actor_grad_norm = 0;
  double critic_grad_norm = 0;
  double anchor_loss = 0;  ///< update() with set_anchor(): the labels' mean cross-entropy
};

/// The current inputs of `envs` parallel environments, [e][i][...] (see Rollout).
struct StepBatch {
  int envs = 0;
  std::span<const float> obs;          ///< envs * agents * obs_dim
  std::span<const std::uint8_t> mask;  ///< envs * agents * num_actions
  std::span<const float> state;        ///< envs * state_dim (MAPPO critics only)
};

/// MAPPO / IPPO: per-agent actors on local observations with masked categorical heads,
/// critics on the global state (MAPPO) or on the local observation (IPPO), PPO-clip with GAE.
/// Owns its networks, optimisers, value normalisers and random streams, so that a
/// checkpoint restores everything that the next updates depend on.
class Ppo {
 public:
  Ppo(const TaskSpec& task, const PpoConfig& config, std::uint64_t seed);

  const TaskSpec& task() const { return task_; }
  const PpoConfig& config() const { return cfg_; }
  std::int64_t updates() const { return updates_; }

  /// Samples one action per agent and environment among the allowed ones; writes the
  /// actions, their log-probabilities and the critics' (normalised) values, [e][i]. An empty
  /// `values` span skips the critics (the trainer evaluates them after the step instead).
  void act(const StepBatch& in, std::span<std::int32_t> actions, std::span<float> log_probs,
           std::span<float> values);
  /// The most probable allowed action per agent and environment (evaluation).
  void act_greedy(const StepBatch& in, std::span<std::int32_t> actions);
  /// Agent `agent`'s most probable allowed action for one observation (playback).
  int greedy_action(int agent, std::span<const float> obs, std::span<const std::uint8_t> mask);
  /// The critics' outputs [e][i] (normalised when value normalisation is on).
  void values(const StepBatch& in, std::span<float> values);
  /// One PPO update (epochs x minibatches) from a complete rollout.
  PpoStats update(const Rollout& rollout);
  /// One behaviour-cloning update from a rollout whose `action` holds a teacher's labels:
  /// update() with the actors' clipped surrogate replaced by the cross-entropy -log pi(a|o)
  /// of the labels (the entropy bonus kept), and the critics trained as in update() on the
  /// returns of the actions that were executed. PpoStats::policy_loss is the cross-entropy.
  /// `train_critics` false leaves the critics as they are (pure imitation, where nothing reads
  /// them); the actors' update is the same either way.
  PpoStats imitate(const Rollout& rollout, bool train_critics = true);
  /// DAgger's aggregate dataset for imitate() (Ross, Gordon and Bagnell 2011): each network
  /// keeps its last `samples` labelled samples (the oldest overwritten), and each of
  /// imitate()'s epochs draws as many samples as the rollout holds from them, uniformly with
  /// replacement, for its minibatches; so the actors learn from every state visited so far,
  /// not from the latest rollout alone (the critics still learn from the rollout). 0, the
  /// default: each imitate() learns from its own rollout. A training setting, like
  /// TrainerConfig::imitation_episodes, not part of the checkpoint; update() releases it.
  /// Memory: samples x (actor input + actions) x 4 bytes per network.
  void set_imitation_memory(int samples);
  /// The teacher's anchor for update() (TrainerConfig::imitation_anchor): the actors' loss
  /// gains `coef` x the cross-entropy -log pi(l|o) of the rollout's `label` l, on every sample
  /// that has one (l >= 0), beside the clipped surrogate and the entropy bonus.
  /// PpoStats::anchor_loss is its mean cross-entropy. 0, the default: plain PPO. A training
  /// setting, like set_imitation_memory(), not part of the checkpoint; imitate() ignores it.
  void set_anchor(double coef);

  /// Writes everything (spec, config, weights, Adam moments, value normalisers, counters,
  /// random streams).
  void save(CheckpointWriter& w) const;
  /// Restores a save() into this object; throws learning::Error when the checkpoint is of
  /// another algorithm, task or shape.
  void load(CheckpointReader& r);
  /// Reads the spec and config that a checkpoint's header holds (to construct a Ppo for it).
  static void read_header(CheckpointReader& r, TaskSpec& task, PpoConfig& cfg);
  /// The actors alone: save()'s header, then each actor's parameters (a policy file,
  /// learning/policy.h). load_actors() restores them into a learner built for that header;
  /// its critics, optimisers and random streams stay as constructed.
  /// `half`: the weights rounded to binary16 (the file records it; load_actors() reads either).
  void save_actors(CheckpointWriter& w, bool half = false) const;
  void load_actors(CheckpointReader& r);
  /// Sets this learner's actors to `from`'s weights (a warm start: TrainerConfig::init_policy).
  /// Everything else stays as constructed: the critics, the actors' Adam moments, the value
  /// normalisers, the random streams and this learner's config. Throws learning::Error when
  /// the actors differ in number or shape (NetSpec: input, map, layers, actions).
  void copy_actors(const Ppo& from);
  /// Why the actors of a learner of (`task`, `cfg`) cannot take those of one of (`other`,
  /// `other_cfg`) in copy_actors(): their number or shape differs; "" when they fit.
  static std::string actors_mismatch(const TaskSpec& task, const PpoConfig& cfg,
                                     const TaskSpec& other, const PpoConfig& other_cfg);

  Net<float>& actor(int k) { return actors_[static_cast<std::size_t>(k)]; }
  Net<float>& critic(int k) { return critics_[static_cast<std::size_t>(k)]; }
  int num_networks() const { return static_cast<int>(actors_.size()); }
  /// The net specs derived from the task and config (also used by benchmarks).
  static NetSpec actor_spec(const TaskSpec& task, const PpoConfig& cfg);
  static NetSpec critic_spec(const TaskSpec& task, const PpoConfig& cfg);

 private:
  void write_header(CheckpointWriter& w) const;
  void check_header(CheckpointReader& r);  // read_header(), refusing another task or layout
  // Rows of network k's inputs for `rows` (t, e) pairs of [r][i][...] data.
  void actor_input(int k, const float* obs, int rows, MatrixF& out) const;
  void critic_input(int k, const float* obs, const float* state, int rows, MatrixF& out) const;
  void mask_input(int k, const std::uint8_t* mask, int rows, MaskMatrix& out) const;
  // Index into [r][i] arrays of network k's j-th sample.
  std::size_t sample_index(int k, std::size_t j) const;
  std::size_t samples_per_row() const;

  TaskSpec task_;
  PpoConfig cfg_;
  std::vector<Net<float>> actors_;
  std::vector<Net<float>> critics_;
  std::vector<Adam<float>> actor_opt_;
  std::vector<Adam<float>> critic_opt_;
  std::vector<ValueNorm> value_norm_;
  Rng act_rng_;
  Rng update_rng_;
  std::int64_t updates_ = 0;
  bool imitating_ = false;  // the actors' loss of the update in progress (imitate())
  bool critics_frozen_ = false;  // the update in progress leaves the critics (imitate())

  // Forward passes of all actors and critics (side by side on several threads).
  void forward_all(const StepBatch& in, bool with_actors, bool with_critics);
  // One network's update data, and the workspaces of its actor and critic sides (kept
  // between updates, so that an update allocates nothing once the sizes are known).
  struct Batch {
    bool whole = true;  // one minibatch of every sample in order (no index copy)
    MatrixF x, cx;
    MaskMatrix m;
    Eigen::VectorXi act, label;  // label: -1 where the sample has none (Rollout::label)
    Eigen::VectorXf old_logp, old_v, adv, ret;
    std::vector<std::vector<Eigen::Index>> perm;  // per epoch
  };
  struct ActorWork {
    MatrixF xb, logp, dlogits, danchor;
    MaskMatrix mb;
    Net<float>::Cache cache;
    Eigen::VectorXf c_logp, c_ent, c_anchor, zero, h;
    Eigen::VectorXi ab, lb;
  };
  struct CriticWork {
    MatrixF cxb, dv;
    Net<float>::Cache cache;
    std::vector<float> returns;
  };
  void update_actor(int k, const Batch& b, ActorWork& w, PpoStats& s);
  void update_critic(int k, const Batch& b, CriticWork& w, PpoStats& s);
  // The three parts of update(): GAE per (env, agent) into adv and ret; network k's batch
  // (inputs, targets, normalised advantages, the epochs' minibatch orders); every network's
  // epochs, side by side, and their mean statistics.
  void compute_advantages(const Rollout& r, std::vector<float>& adv, std::vector<float>& ret) const;
  void fill_batch(int k, const Rollout& r, const std::vector<float>& adv,
                  const std::vector<float>& ret);
  PpoStats update_networks();
  std::vector<Batch> batches_;
  // set_imitation_memory(): per network, the actor's side of a Batch with capacity rows, of
  // which `size` are filled and `next` is overwritten next; its perm holds the epochs' draws.
  struct Memory {
    Batch data;
    Eigen::Index size = 0, next = 0;
  };
  void remember(int k);  // batches_[k] into memory_[k], and the epochs' draws from it
  std::vector<Memory> memory_;
  int memory_capacity_ = 0;
  double anchor_ = 0;  // set_anchor()
  std::vector<ActorWork> actor_work_;
  std::vector<CriticWork> critic_work_;

  // Workspaces per network (reused, so rollouts at a fixed batch allocate nothing).
  std::vector<MatrixF> ain_, cin_;
  std::vector<MaskMatrix> mask_;
  std::vector<Net<float>::Cache> acache_, ccache_;
  MatrixF in_, logp_;
  MaskMatrix mask1_;
  Net<float>::Cache cache_;
};

}  // namespace cosearch::learning
