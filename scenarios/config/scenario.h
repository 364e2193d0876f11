#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "des/trace_level.h"
#include "mission/config.h"
#include "radio/config.h"

namespace cosearch::scenarios {

/// [run]: what to run and how much to keep.
struct RunConfig {
  std::uint64_t seed = 1;
  int episodes = 1;
  des::TraceLevel trace = des::TraceLevel::kCycles;
  std::string spectrum = "sweep-predict";  ///< channel policy (or a checkpoint path)
  std::string search = "greedy";           ///< search policy (or a checkpoint path)
};

/// How the search observation shows the UAV's map (`learning.search_obs`).
/// kMap: the LTPM as a map of p (the paper's o_i). kEgo (the default): the same LTPM seen
/// from the UAV, as two windows of the work left, centred on its cell (see SearchTask).
enum class SearchObs : std::uint8_t { kMap, kEgo };

/// [learning]: the networks `cosearch train` builds (MODEL §5 and the paper's shapes).
struct LearningConfig {
  std::vector<int> spectrum_hidden{64, 64};  ///< actor 16-64-64-16, critic 48-64-64-1
  /// Two 3x3 conv layers on the map, no pooling. The paper's 16, 32 learns no better over the
  /// full schedule and takes 3.4x as long (docs/BENCHMARKS.md), so the light 8, 8 is the default.
  std::vector<int> search_conv{8, 8};
  std::vector<int> search_hidden{256, 128};  ///< then fully connected, actor 9 / critic 1 out
  double spectrum_actor_lr = 5e-4;
  double spectrum_critic_lr = 5e-4;
  double search_actor_lr = 5e-4;
  double search_critic_lr = 5e-3;
  SearchObs search_obs = SearchObs::kEgo;  ///< kMap: the paper's layout (MODEL §5.2)
  /// Subtracted from the search reward per cycle (MODEL §5's optional time cost; 0: the
  /// paper's reward). The default makes finishing sooner pay (MODEL §5.2).
  double search_time_cost = 0.003;
  /// Ego view only: two more channels mark the teammates' cells as the station broadcasts
  /// them with the fused map (fine and coarse, like the map's). false: the paper's o_i.
  bool search_teammates = false;
  /// Needs search_teammates: two more channels mark the cell each teammate reaches next if
  /// it keeps its last heading (fine and coarse), so the view shows where they are going.
  bool search_teammate_headings = false;
  /// Potential-based shaping of the search reward (Ng, Harada and Russell 1999): adds
  /// gamma * Phi(s') - Phi(s), Phi = -coef x the UAVs' mean Chebyshev distance (in cells,
  /// over the grid's side) to their nearest unresolved cell. 0: none (the paper's reward).
  double search_shaping = 0;
  /// PPO on either task: one actor and one critic for all UAVs, with an agent one-hot
  /// (MAPPO's default for homogeneous agents). false: one network pair per UAV (the paper's).
  bool share_parameters = false;
  /// MAPPO/IPPO on the search task: the first this many training episodes imitate the greedy
  /// heuristic (DAgger with a linear mix, learning::TrainerConfig::imitation_episodes), then
  /// PPO. 0: pure PPO (the paper's MAPPO).
  int imitation_episodes = 0;
  /// Imitation: DAgger's aggregate dataset, the last this many labelled samples per network,
  /// which every imitation update draws from (learning::TrainerConfig::imitation_memory). 0:
  /// each update learns from its own rollout.
  int imitation_memory = 0;
  /// After the imitation, PPO's actors also learn the cross-entropy of the teacher's labels
  /// on the states they visit, this many times (learning::TrainerConfig::imitation_anchor).
  /// 0: plain PPO.
  double imitation_anchor = 0;
  /// The search policy imitated: "greedy", "tour" or "rollout" (mission::make_search_policy names).
  std::string imitation_teacher = "greedy";
  /// The search policy whose labels the anchor uses (imitation_anchor), by the same names;
  /// empty: imitation_teacher, so one teacher serves both.
  std::string anchor_teacher;
  /// The spectrum task plays its slots in the co-simulation's upload windows: N_c upload slots
  /// (each window opened by the sensing slot when radio.sensing_slot), one window per search
  /// cycle, the jammers running on through the rest of the cycle. false: one contiguous run of
  /// slots, the paper's training setting (docs/MODEL.md §5.1).
  bool spectrum_windows = true;
  /// The spectrum task draws each episode's jammer count from this list (uniformly, from
  /// the episode's seed), so that one policy learns every count it will meet. Empty: the
  /// scenario's jammer.count in every episode (the paper's training).
  std::vector<int> spectrum_jammer_counts;

  // The learners' hyperparameters (defaults as learning::PpoConfig and QmixConfig, which
  // cite their sources; docs/QMIX.md). The learning rates of PPO are the *_lr keys above.
  double gamma = 0.99;      ///< discount, every algorithm (MODEL §1)
  double adam_eps = 1e-5;   ///< every optimiser
  double ppo_gae_lambda = 0.95;
  double ppo_clip = 0.2;
  int ppo_epochs = 15;
  int ppo_minibatches = 1;
  double ppo_entropy_coef = 0.01;
  double ppo_value_loss_coef = 1.0;
  double ppo_max_grad_norm = 10.0;
  double q_lr = 5e-4;              ///< QMIX/IQL, both tasks (pymarl's lr)
  int q_buffer_steps = 50000;      ///< replay capacity in stored steps
  int q_batch_size = 32;           ///< transitions per minibatch
  int q_update_every = 4;          ///< environment steps between update rounds
  int q_minibatches = 1;           ///< gradient steps per round
  int q_learning_starts = 1000;    ///< transitions held before the first round
  int q_target_update_steps = 2000;  ///< environment steps between target copies
  double q_epsilon_start = 1.0;
  double q_epsilon_finish = 0.05;
  double q_epsilon_anneal = 0.05;  ///< fraction of the run's episodes epsilon falls over
  bool q_double = true;
  double q_max_grad_norm = 10.0;
  int q_mixer_embed = 32;
  int q_hypernet_embed = 64;
};

/// Where a key's value came from, for error messages ("paper.ini:14", "--jammer.count").
struct KeyOrigin {
  std::string where;
  std::string value;
};

/// One `section.key=value` from the command line.
struct Override {
  std::string key;
  std::string value;
};

/// A scenario: every model parameter (docs/MODEL.md) as one value, read from an INI file, then overridden
/// from the command line, then validated as a whole. Construct through load() or parse().
///
/// File format: `[section]` headers, `key = value` lines, `#` or `;` comments (whole lines, or
/// after whitespace), blank lines. Every key is documented by `cosearch keys`; unknown keys,
/// duplicate keys, malformed lines, values of the wrong type or out of range are InputErrors
/// naming file:line, key and value.
struct Scenario {
  std::string path;  ///< as given ("" for a scenario made from text or defaults)
  radio::RadioConfig radio;
  mission::MissionConfig mission;
  RunConfig run;
  LearningConfig learning;
  std::vector<Override> overrides;  ///< as applied, in order
  std::map<std::string, KeyOrigin> origins;  ///< keys that were set, with where

  /// Reads `path`, applies `overrides`, validates. Throws InputError.
  static Scenario load(const std::string& path, const std::vector<Override>& overrides = {});
  /// The same from text; `name` stands for the file in messages.
  static Scenario parse(std::string_view text, const std::string& name,
                        const std::vector<Override>& overrides = {});
  /// The model defaults, with overrides.
  static Scenario defaults(const std::vector<Override>& overrides = {});

  /// Every key with its value, as a scenario file that load() reads back to the same scenario.
  std::string resolved_text() const;
  /// "key=value key=value" of the overrides.
  std::string overrides_text() const;
  /// The value of one key as text (throws InputError for an unknown key).
  std::string get(std::string_view key) const;
};

/// One documented key: "radio.tx_power_dbm", its kind and one line of help.
struct KeyInfo {
  std::string key;
  std::string kind;  ///< "real", "integer", "bool", "text", "list"
  std::string help;
};
/// Every scenario key, in file order.
std::vector<KeyInfo> scenario_keys();

/// Parses a `--section.key=value` or `section.key=value` argument (InputError when malformed).
Override parse_override(std::string_view arg);

}  // namespace cosearch::scenarios
