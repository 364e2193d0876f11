#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "learning/nn/net.h"

namespace cosearch::learning {

/// The dimensions of a multi-agent task. Every agent has the same observation width and
/// action count (the paper's tasks are homogeneous).
struct TaskSpec {
  int num_agents = 0;
  int obs_dim = 0;          ///< per-agent observation width
  int state_dim = 0;        ///< global state width (the centralised critics' input)
  int num_actions = 0;      ///< per agent; an action mask selects the allowed ones
  MapShape obs_map{};       ///< optional map at the start of each observation (HWC)
  MapShape state_map{};     ///< optional map at the start of the state (HWC)
  int max_steps = 0;        ///< the episode's step limit (reaching it truncates)

  bool operator==(const TaskSpec&) const = default;
};

/// How a step ended the episode, if it did. Terminated: a true end (no future reward);
/// truncated: cut by the step limit, so learners bootstrap from the critic.
struct StepOutcome {
  bool terminated = false;
  bool truncated = false;
  bool done() const { return terminated || truncated; }
};

/// A task-defined figure reported per episode (for example coverage or the fraction of the
/// genie's sum rate).
struct Metric {
  std::string name;
  double value = 0;
};

/// The multi-agent environment the learners run on (the RLtools-style step). Adapters in
/// scenarios implement it over the co-simulation; learning knows nothing of the domain.
/// Protocol: reset(seed), then read observation/action_mask/state, step(actions), read again;
/// after a step that ends the episode the reads return the final observation (used to
/// bootstrap on truncation), then the trainer calls reset again.
class Task {
 public:
  virtual ~Task() = default;
  virtual TaskSpec spec() const = 0;
  /// Starts a new episode whose randomness comes from `seed` only.
  virtual void reset(std::uint64_t seed) = 0;
  /// Applies one action per agent (each allowed by its mask); writes one reward per agent.
  virtual StepOutcome step(std::span<const int> actions, std::span<float> rewards) = 0;
  /// Agent `agent`'s current observation (obs_dim floats).
  virtual void observation(int agent, std::span<float> out) const = 0;
  /// Agent `agent`'s current action mask (num_actions entries, 1 = allowed).
  virtual void action_mask(int agent, std::span<std::uint8_t> out) const = 0;
  /// The current global state (state_dim floats).
  virtual void state(std::span<float> out) const = 0;
  /// Figures of the episode that just ended (called after the ending step, before reset).
  virtual void episode_metrics(std::vector<Metric>& out) const { out.clear(); }
  /// The actions a task-defined reference policy (a teacher for imitation) would take now,
  /// one per agent, each allowed by its mask. False, writing nothing, when the task has none.
  virtual bool reference_actions(std::span<int> out) {
    (void)out;
    return false;
  }
  /// The labels of the anchor beside PPO (TrainerConfig::imitation_anchor), in the same form;
  /// by default the imitation's reference policy. A task may keep a second teacher for it.
  virtual bool anchor_actions(std::span<int> out) { return reference_actions(out); }
};

/// Makes the task instance of parallel environment `env_index` (0, 1, ...).
using TaskFactory = std::function<std::unique_ptr<Task>(int env_index)>;

}  // namespace cosearch::learning
