#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "analysis/sqlite.h"
#include "learning/trace_store.h"

namespace cosearch::analysis {

/// The learner's rollouts as an event trace in the results database (learning::TraceStore).
/// Table trace_rollouts holds one row per rollout (sizes, spec, final inputs); trace_steps one
/// row per environment step: the agents' observations and the global state as deltas against
/// the same environment's previous step (a search map costs the cells that changed), raw when
/// most entries changed, and the state as a one-byte reference when it is the observations
/// concatenated (the spectrum task's state, paper Eq. 39); masks,
/// actions, log-probabilities, values, rewards and next values as little-endian arrays, the
/// mean reward as a plain column for SQL, and the terminated / truncated flags. Each rollout
/// is its own transaction, so an interrupted training keeps every rollout it finished.
/// A rollout read back equals the one written bit for bit.
class SqliteTraceStore final : public learning::TraceStore {
 public:
  /// Opens the results database at `path` (creating the trace tables if needed) for the
  /// trace named `trace` (a training run's batch id).
  SqliteTraceStore(const std::string& path, std::string trace);

  std::int64_t write_rollout(const learning::Rollout& rollout) override;
  void read_rollout(std::int64_t id, learning::Rollout& out) const override;
  std::int64_t rollout_count() const override;
  const std::string& trace() const { return trace_; }

  /// The most recently written trace in `path`, if any.
  static std::optional<std::string> latest_trace(const std::string& path);

 private:
  mutable Connection conn_;
  std::string trace_;
  std::int64_t count_ = 0;
};

}  // namespace cosearch::analysis
