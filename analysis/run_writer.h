#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "analysis/rows.h"
#include "analysis/store.h"

namespace cosearch::analysis {

/// Collects the rows of one run in memory and writes them in ONE transaction at the end
/// (BEGIN IMMEDIATE ... COMMIT, reused prepared statements), so a run that fails, is
/// interrupted or is killed leaves no partial rows. Rows above the run's trace level are
/// dropped on add (check wants() to skip producing them). One writer per run; writers of
/// parallel runs may share one Store.
///
/// Memory until commit: 72 bytes per slot row, 40 per event row (a full-trace paper episode of
/// 500 cycles: 15k slot rows, about 1 MB).
class RunWriter {
 public:
  /// Starts the wall clock; fills info.started_at with now when it is empty.
  explicit RunWriter(RunInfo info);

  RunInfo& info() { return info_; }
  const RunInfo& info() const { return info_; }
  TraceLevel trace_level() const { return info_.trace_level; }
  /// True when rows of `level` are stored for this run.
  bool wants(TraceLevel level) const { return level <= info_.trace_level; }

  /// A sweep-grid assignment or any other key = value worth querying ("jammer.count", "3").
  void add_param(std::string key, std::string value);
  void add_episode(const EpisodeRow& row);
  /// An episode's lower bounds (kept at every trace level).
  void add_episode_bounds(const EpisodeBoundRow& row);
  void add_train_episode(TrainEpisodeRow row);
  // trace level cycles and up
  void add_cycle(const CycleRow& row);
  void add_uav_cycle(const UavCycleRow& row);
  void add_target(const TargetRow& row);
  void add_tpm_cell(const TpmCellRow& row);
  /// A whole map: p[y * nx + x] for 0 <= x < nx, 0 <= y < ny.
  void add_tpm(std::int64_t episode, TpmStage stage, std::int64_t nx, std::int64_t ny,
               std::span<const double> p);
  /// A cell whose GTPM probability changed in a cycle (stored in cycle order, then by cell).
  void add_tpm_change(const TpmChangeRow& row);
  // trace level full
  void add_slot(const SlotRow& row);
  void add_jammer_slot(const JammerSlotRow& row);
  void add_event(const EventRow& row);
  /// The name of a kernel event type id (the first name given for an id wins).
  void add_event_type(std::int64_t type, std::string_view name);

  /// Shows every row kept from now on to `observer` as it is added (nullptr: none). The
  /// observer must outlive the writer or be reset first.
  void set_observer(RowObserver* observer) { observer_ = observer; }

  /// Pre-sizes the buffers (rows expected); optional.
  void reserve(std::size_t slots, std::size_t events);
  /// Rows buffered so far, over all tables (the runs row not counted).
  std::size_t row_count() const;

  /// Called every `kProgressRows` rows while committing, with the rows written so far.
  using Progress = std::function<void(std::size_t rows_written)>;
  static constexpr std::size_t kProgressRows = 65536;

  /// Writes the runs row (status 'done') and every buffered row in one transaction and
  /// returns the new run_id. Fills finished_at and wall_s when unset. On any error the
  /// transaction rolls back (nothing of the run is stored) and StoreError propagates; the
  /// buffers are kept, so the caller may then call abandon(). Clears the buffers on success.
  std::int64_t commit(Store& store, const Progress& progress = {});
  /// As commit(), with the runs row's status set to `status` and `error` (a training run
  /// stopped by a signal keeps its curve and checkpoint: status 'interrupted').
  std::int64_t commit(Store& store, RunStatus status, std::string_view error,
                      const Progress& progress = {});

  /// Records only the runs row, with `status` (kFailed or kInterrupted) and `error`, and
  /// drops every buffered row. Returns the run_id.
  std::int64_t abandon(Store& store, RunStatus status, std::string_view error);

 private:
  void finish_times();
  void clear();

  RunInfo info_;
  std::chrono::steady_clock::time_point t0_;
  std::vector<std::pair<std::string, std::string>> params_;
  std::vector<EpisodeRow> episodes_;
  std::vector<EpisodeBoundRow> bounds_;
  std::vector<TrainEpisodeRow> train_;
  std::vector<CycleRow> cycles_;
  std::vector<UavCycleRow> uav_cycles_;
  std::vector<TargetRow> targets_;
  std::vector<TpmCellRow> tpm_;
  std::vector<TpmChangeRow> tpm_changes_;
  std::vector<SlotRow> slots_;
  std::vector<JammerSlotRow> jammer_slots_;
  std::vector<EventRow> events_;
  std::vector<std::string> event_type_names_;
  RowObserver* observer_ = nullptr;
};

/// Inserts the runs row for `info` with `status` and `error` (empty: NULL) through an open
/// transaction on `c`; returns the run_id. Used by RunWriter; exposed for tools that only
/// register a run.
std::int64_t insert_run_row(Connection& c, const RunInfo& info, RunStatus status,
                            std::string_view error);

}  // namespace cosearch::analysis
