#pragma once

#include <cstdint>
#include <vector>

#include "learning/nn/tensor.h"
#include "learning/rng.h"
#include "learning/rollout.h"

namespace cosearch::learning {

/// A sampled minibatch of transitions, agent-major for the per-agent networks. Sized once by
/// TransitionReplay::sample and reused, so that a warm sample allocates nothing.
struct TransitionBatch {
  std::vector<MatrixF> obs;             ///< [agent] (B, obs_dim): the inputs before the action
  std::vector<MatrixF> next_obs;        ///< [agent] (B, obs_dim): the inputs after it
  MatrixF state, next_state;            ///< (B, state_dim)
  std::vector<std::uint8_t> next_mask;  ///< [b][agent][num_actions] of the next inputs
  std::vector<std::int32_t> action;     ///< [b][agent]
  MatrixF reward;                       ///< (B, agents)
  std::vector<float> not_done;          ///< [b]: 0 when the transition terminated the episode
};

/// The QMIX / IQL replay: a ring of steps bounded in bytes, holding whole episodes so that
/// every stored step but an episode's final inputs starts a transition whose successor is
/// the next row. Observations are stored compactly (docs/QMIX.md has the arithmetic):
/// - the map part of each agent's observation (TaskSpec::obs_map) as u8 codes of an affine
///   scale per agent and step (lo + code * (hi - lo) / 255), so a value comes back within
///   (hi - lo) / 510 of what was stored; the rest of the observation stays float;
/// - the global state not at all when it equals the agents' observations side by side (maps
///   interleaved by channel in agent order, then the non-map parts in agent order), as the
///   spectrum state and the search ego state are: it is rebuilt from the stored observations.
///   Only when some step's state differs is a full-float state ring allocated (once).
class TransitionReplay {
 public:
  /// Holds up to `capacity_steps` rows (steps plus one final row per episode), allocated
  /// in full by the first add_episode.
  TransitionReplay(const TaskSpec& task, std::int64_t capacity_steps);

  /// Adds a finished episode (a Rollout of one environment with its last_* inputs),
  /// overwriting the oldest rows once full. Its steps + 1 must fit the capacity.
  void add_episode(const Rollout& episode);
  /// Transitions that sample() can draw from.
  std::int64_t transitions() const { return transitions_; }
  std::int64_t capacity() const { return capacity_; }
  /// Bytes of one row, and of the storage allocated so far (the state ring included).
  std::size_t row_bytes() const { return row_bytes_; }
  std::size_t allocated_bytes() const;
  /// True once some step's state could not be rebuilt from its observations.
  bool stores_states() const { return !states_.empty(); }

  /// Draws `batch` transitions uniformly (with replacement) into `out`. Requires
  /// transitions() > 0.
  void sample(int batch, Rng& rng, TransitionBatch& out) const;

 private:
  std::uint8_t* row(std::int64_t r) {
    return rows_.data() + static_cast<std::size_t>(r) * row_bytes_;
  }
  const std::uint8_t* row(std::int64_t r) const {
    return rows_.data() + static_cast<std::size_t>(r) * row_bytes_;
  }
  void write_row(const float* obs, const float* state, const std::uint8_t* mask,
                 const std::int32_t* action, const float* reward, std::uint8_t flags);
  bool state_is_derived(const float* obs, const float* state) const;
  void read_obs(const std::uint8_t* src, int agent, float* out) const;
  void read_state(std::int64_t r, float* out) const;

  TaskSpec task_;
  std::int64_t capacity_ = 0;
  int map_ = 0;             // map floats per agent observation
  int tail_ = 0;            // non-map floats per agent observation
  bool derivable_ = false;  // the shapes allow the state to be the observations side by side
  std::size_t agent_bytes_ = 0;
  std::size_t mask_offset_ = 0, action_offset_ = 0, reward_offset_ = 0, flags_offset_ = 0;
  std::size_t row_bytes_ = 0;
  std::vector<std::uint8_t> rows_;
  std::vector<float> states_;  // [row][state_dim], only once a state was not derivable
  std::int64_t next_ = 0;      // the row written next
  std::int64_t held_ = 0;      // rows holding data
  std::int64_t transitions_ = 0;
};

}  // namespace cosearch::learning
