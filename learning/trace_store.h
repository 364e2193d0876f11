#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "learning/rollout.h"

namespace cosearch::learning {

/// The entries of a vector that differ (bitwise) from the previous step's, so that a search
/// map is stored as the few cells that changed per cycle instead of every cell.
struct Delta {
  std::vector<std::int32_t> index;
  std::vector<float> value;
};

/// out = the entries of cur whose bits differ from prev (same length).
void encode_delta(std::span<const float> prev, std::span<const float> cur, Delta& out);
/// Applies a delta in place: inout[index[k]] = value[k] (inout holds the previous vector).
void apply_delta(const Delta& delta, std::span<float> inout);

/// Where the trainer logs each rollout and reads its update batch back from. The SQLite
/// store in analysis implements it (as an event trace, observations as deltas); the
/// in-memory store below serves tests and training without a database. A rollout read back
/// must equal the one written bit for bit, which is what makes replayed updates identical.
class TraceStore {
 public:
  virtual ~TraceStore() = default;
  /// Logs one rollout; returns its id (0, 1, 2, ... in writing order).
  virtual std::int64_t write_rollout(const Rollout& rollout) = 0;
  /// Reads rollout `id` into out (resizing it). Throws learning::Error for an unknown id.
  virtual void read_rollout(std::int64_t id, Rollout& out) const = 0;
  virtual std::int64_t rollout_count() const = 0;
};

/// TraceStore in memory. Observations and states are kept as deltas against the same
/// environment's (and agent's) previous step within the rollout; the rest verbatim.
class MemoryTraceStore final : public TraceStore {
 public:
  std::int64_t write_rollout(const Rollout& rollout) override;
  void read_rollout(std::int64_t id, Rollout& out) const override;
  std::int64_t rollout_count() const override { return static_cast<std::int64_t>(stored_.size()); }
  /// Observation and state floats actually kept (with their indices) over all rollouts.
  std::int64_t stored_obs_entries() const;

 private:
  struct Stored {
    Rollout rest;                 // obs and state left empty
    std::vector<Delta> obs;       // [t][e][i]
    std::vector<Delta> state;     // [t][e]
  };
  std::vector<Stored> stored_;
};

}  // namespace cosearch::learning
