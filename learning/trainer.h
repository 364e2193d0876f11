#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "learning/algo/ppo.h"
#include "learning/algo/qmix.h"
#include "learning/policy.h"
#include "learning/task.h"
#include "learning/trace_store.h"

namespace cosearch::learning {

/// What train() runs. The algorithm's own settings come from `ppo` (MAPPO/IPPO: the
/// critic input follows the algorithm) or `qmix` (QMIX/IQL: the mixer follows it).
struct TrainerConfig {
  Algorithm algorithm = Algorithm::kMappo;
  int episodes = 100;           ///< stop once this many episodes have ended
  int num_envs = 1;             ///< parallel environments, batched through the networks
  int rollout_steps = 0;        ///< PPO: steps per env per update; 0 = the task's max_steps
  std::uint64_t seed = 1;       ///< all learner randomness and every episode seed derive from it
  int threads = 1;              ///< Eigen threads (results are reproducible per thread count)
  std::string checkpoint_path;  ///< "" = none; written at the end (and every save_every)
  int save_every = 0;           ///< episodes between checkpoints (0: only at the end)
  /// MAPPO/IPPO: the first rollouts, until this many episodes have ended, imitate the task's
  /// reference policy (Task::reference_actions) instead of updating by PPO: DAgger (Ross,
  /// Gordon and Bagnell 2011) with a linear mix, each step executing the teacher's actions with
  /// probability beta = 1 - episodes ended / imitation_episodes and the learner's sampled ones
  /// otherwise, every step labelled with the teacher's, and Ppo::imitate as the update. PPO
  /// then goes on from the imitating networks. 0: pure PPO. An imitation rollout's `action`
  /// (and so its trace) holds the teacher's labels, not the mixed actions executed.
  /// imitation_episodes >= episodes is pure imitation: nothing reads the critics, so they are
  /// neither evaluated nor trained (the checkpoint's critics are as initialised).
  int imitation_episodes = 0;
  /// Imitation only: DAgger's aggregate dataset, the last this many labelled samples per
  /// network, which every imitation update draws its minibatches from (Ppo::set_imitation_memory).
  /// 0: each imitation update learns from its own rollout.
  int imitation_memory = 0;
  /// MAPPO/IPPO, after the imitation (or from the start with imitation_episodes 0): the
  /// teacher goes on labelling every step the learner executes (Rollout::label), and the
  /// actors' PPO loss gains imitation_anchor x the cross-entropy of those labels
  /// (Ppo::set_anchor): the policy may improve on the teacher where the advantages say so,
  /// but is pulled back to the teacher's choice where they do not. 0: plain PPO.
  double imitation_anchor = 0;
  /// MAPPO/IPPO: a checkpoint or policy file whose actors the run starts from (init_actors:
  /// the critics, the actors' Adam moments and every stream are the run's own, from `seed`),
  /// to go on from a shipped or earlier policy instead of from scratch. "" = none.
  std::string init_policy{};
  PpoConfig ppo{};
  QmixConfig qmix{};
  /// Asked after every update (PPO) or episode (QMIX/IQL): true ends training early, with
  /// the checkpoint written as at the end and TrainResult::stopped set (e.g. on a signal).
  std::function<bool()> stop_requested{};
};

/// One finished episode, passed to the per-episode callback.
struct EpisodeReport {
  std::int64_t episode = 0;  ///< 0, 1, ... in the order episodes end
  int env = 0;
  double reward = 0;         ///< the episode return, averaged over agents
  double mean_reward = 0;    ///< reward per step (reward / steps)
  int steps = 0;
  bool terminated = false;   ///< false: truncated at max_steps
  double wall_s = 0;         ///< since train() started
  std::vector<Metric> metrics;  ///< the task's episode_metrics()
  /// The learner's state when the episode ended: updates done so far and the figures of the
  /// latest one (PPO: `ppo`; QMIX/IQL: `td_loss`, the mean TD loss of the latest episode's
  /// train steps, and `epsilon`). Both are meaningless while `updates` is 0.
  std::int64_t updates = 0;
  bool imitation = false;  ///< ended in an imitation rollout (TrainerConfig::imitation_episodes)
  PpoStats ppo{};
  double td_loss = 0;
  double epsilon = 0;
};
using EpisodeCallback = std::function<void(const EpisodeReport&)>;

struct TrainResult {
  std::int64_t episodes = 0;   ///< reported to the callback (at most config.episodes)
  std::int64_t env_steps = 0;  ///< steps summed over environments
  std::int64_t updates = 0;
  double wall_s = 0;
  double setup_s = 0;    ///< of wall_s: building the environments and networks, before step one
  bool stopped = false;  ///< ended early by config.stop_requested
};

/// Trains `config.algorithm` on tasks from `factory` until config.episodes episodes have
/// ended. Each rollout (PPO) or episode (QMIX/IQL) is written to `store` when given, and
/// the update reads its batch back from it. Writes config.checkpoint_path when set.
TrainResult train(const TaskFactory& factory, const TrainerConfig& config,
                  const EpisodeCallback& on_episode = {}, TraceStore* store = nullptr);

/// Checks that config.init_policy (when set) is a MAPPO/IPPO checkpoint or policy file whose
/// actors fit a run of `config` on `task`, from the file's header alone; throws
/// learning::Error otherwise (a file that is not one names itself; actors that do not fit
/// are described, theirs and the run's). train() makes the same check when it loads the
/// actors: this one lets a caller fail before it writes anything.
void check_init_policy(const TrainerConfig& config, const TaskSpec& task);
/// Repeats the PPO updates of a stored training run (rollouts 0..n-1 of `store`) from the
/// same seed, and writes the checkpoint: the weights equal the original run's bit for bit
/// (on the same thread count). A rollout that starts before config.imitation_episodes
/// episodes have ended (counted from the rollouts' own ends) replays as Ppo::imitate, as in
/// train(). Throws learning::Error for QMIX/IQL.
void replay_updates(const TaskSpec& task, const TrainerConfig& config, const TraceStore& store,
                    const std::string& checkpoint_path);

}  // namespace cosearch::learning
