#include "analysis/run_writer.h"

#include <algorithm>

#include "analysis/tables.h"
#include "core/assert.h"

namespace cosearch::analysis {
namespace {

std::optional<double> non_negative(double v) {
  return v < 0 ? std::nullopt : std::optional<double>(v);
}

// Counts rows and reports progress every kProgressRows.
struct ProgressCounter {
  const RunWriter::Progress& fn;
  std::size_t done = 0;
  void tick() {
    if (++done % RunWriter::kProgressRows == 0 && fn) fn(done);
  }
};

// Inserts `rows` through multi-row INSERT statements of kBatchRows rows each (one VDBE program
// run per batch instead of per row: about 1.5x faster bulk inserts), then single-row ones for
// the remainder. `head` is "INSERT INTO t(a, b, ...) VALUES ", `bind(st, first, row)` binds
// one row's `columns` parameters starting at index `first`.
constexpr int kBatchRows = 32;

template <class Row, class Bind>
void insert_rows(Connection& c, const std::string& head, int columns, const std::vector<Row>& rows,
                 ProgressCounter& pc, Bind bind) {
  std::string one = "(";
  for (int i = 0; i < columns; ++i) one += i ? ",?" : "?";
  one += ")";
  std::string many = head;
  for (int r = 0; r < kBatchRows; ++r) {
    if (r) many += ",";
    many += one;
  }
  const std::size_t full = rows.size() / kBatchRows * kBatchRows;
  if (full > 0) {
    Statement& st = c.cached(many);
    for (std::size_t i = 0; i < full; i += kBatchRows) {
      for (int r = 0; r < kBatchRows; ++r) {
        bind(st, 1 + r * columns, rows[i + static_cast<std::size_t>(r)]);
        pc.tick();
      }
      st.run();
    }
  }
  if (full < rows.size()) {
    Statement& st = c.cached(head + one);
    for (std::size_t i = full; i < rows.size(); ++i) {
      bind(st, 1, rows[i]);
      st.run();
      pc.tick();
    }
  }
}

// All of `rows` into table `t` (analysis/tables.h: its columns and their bindings) for run `id`.
template <class Row>
void insert_table(Connection& c, const tables::Table<Row>& t, std::int64_t id,
                  const std::vector<Row>& rows, ProgressCounter& pc) {
  insert_rows(
      c, tables::insert_head(t), tables::written_columns(t), rows, pc,
      [&t, id](Statement& st, int first, const Row& r) { tables::bind_row(st, first, id, t, r); });
}

}  // namespace

std::string_view run_status_name(RunStatus status) {
  switch (status) {
    case RunStatus::kDone:
      return "done";
    case RunStatus::kFailed:
      return "failed";
    case RunStatus::kInterrupted:
      return "interrupted";
  }
  return "failed";
}

std::string_view tpm_stage_name(TpmStage stage) {
  return stage == TpmStage::kInitial ? "initial" : "final";
}

RunWriter::RunWriter(RunInfo info) : info_{std::move(info)}, t0_{std::chrono::steady_clock::now()} {
  if (info_.started_at.empty()) info_.started_at = utc_now_iso();
}

void RunWriter::add_param(std::string key, std::string value) {
  params_.emplace_back(std::move(key), std::move(value));
}
void RunWriter::add_episode(const EpisodeRow& row) {
  episodes_.push_back(row);
  if (observer_ != nullptr) observer_->on_episode(row);
}
void RunWriter::add_episode_bounds(const EpisodeBoundRow& row) { bounds_.push_back(row); }
void RunWriter::add_train_episode(TrainEpisodeRow row) { train_.push_back(std::move(row)); }

void RunWriter::add_cycle(const CycleRow& row) {
  if (!wants(TraceLevel::kCycles)) return;
  cycles_.push_back(row);
  if (observer_ != nullptr) observer_->on_cycle(row);
}
void RunWriter::add_uav_cycle(const UavCycleRow& row) {
  if (!wants(TraceLevel::kCycles)) return;
  uav_cycles_.push_back(row);
  if (observer_ != nullptr) observer_->on_uav_cycle(row);
}
void RunWriter::add_target(const TargetRow& row) {
  if (!wants(TraceLevel::kCycles)) return;
  targets_.push_back(row);
  if (observer_ != nullptr) observer_->on_target(row);
}
void RunWriter::add_tpm_cell(const TpmCellRow& row) {
  if (!wants(TraceLevel::kCycles)) return;
  tpm_.push_back(row);
  if (observer_ != nullptr) observer_->on_tpm_cell(row);
}
void RunWriter::add_tpm_change(const TpmChangeRow& row) {
  if (!wants(TraceLevel::kCycles)) return;
  tpm_changes_.push_back(row);
  if (observer_ != nullptr) observer_->on_tpm_change(row);
}
void RunWriter::add_tpm(std::int64_t episode, TpmStage stage, std::int64_t nx, std::int64_t ny,
                        std::span<const double> p) {
  COSEARCH_ASSERT(static_cast<std::int64_t>(p.size()) == nx * ny, "add_tpm: p.size() != nx * ny");
  if (!wants(TraceLevel::kCycles)) return;
  // Stored in key order (x, then y) so the rows append to the table's B-tree.
  for (std::int64_t x = 0; x < nx; ++x) {
    for (std::int64_t y = 0; y < ny; ++y) {
      tpm_.push_back(TpmCellRow{.episode = episode,
                                .stage = stage,
                                .x = x,
                                .y = y,
                                .p = p[static_cast<std::size_t>(y * nx + x)]});
      if (observer_ != nullptr) observer_->on_tpm_cell(tpm_.back());
    }
  }
}

void RunWriter::add_slot(const SlotRow& row) {
  if (!wants(TraceLevel::kFull)) return;
  slots_.push_back(row);
  if (observer_ != nullptr) observer_->on_slot(row);
}
void RunWriter::add_jammer_slot(const JammerSlotRow& row) {
  if (!wants(TraceLevel::kFull)) return;
  jammer_slots_.push_back(row);
  if (observer_ != nullptr) observer_->on_jammer_slot(row);
}
void RunWriter::add_event(const EventRow& row) {
  if (wants(TraceLevel::kFull)) events_.push_back(row);
}
void RunWriter::add_event_type(std::int64_t type, std::string_view name) {
  if (!wants(TraceLevel::kFull) || type < 0) return;
  const auto i = static_cast<std::size_t>(type);
  if (i >= event_type_names_.size()) event_type_names_.resize(i + 1);
  if (event_type_names_[i].empty()) event_type_names_[i] = std::string(name);
}

void RunWriter::reserve(std::size_t slots, std::size_t events) {
  if (wants(TraceLevel::kFull)) {
    slots_.reserve(slots);
    events_.reserve(events);
  }
}

std::size_t RunWriter::row_count() const {
  return params_.size() + episodes_.size() + bounds_.size() + train_.size() + cycles_.size() +
         uav_cycles_.size() + targets_.size() + tpm_.size() + tpm_changes_.size() + slots_.size() +
         jammer_slots_.size() + events_.size() +
         static_cast<std::size_t>(std::count_if(event_type_names_.begin(), event_type_names_.end(),
                                                [](const std::string& s) { return !s.empty(); }));
}

void RunWriter::finish_times() {
  if (info_.finished_at.empty()) info_.finished_at = utc_now_iso();
  if (info_.wall_s < 0) {
    info_.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
}

void RunWriter::clear() {
  params_ = {};
  episodes_ = {};
  bounds_ = {};
  train_ = {};
  cycles_ = {};
  uav_cycles_ = {};
  targets_ = {};
  tpm_ = {};
  tpm_changes_ = {};
  slots_ = {};
  jammer_slots_ = {};
  events_ = {};
  event_type_names_ = {};
}

std::int64_t insert_run_row(Connection& c, const RunInfo& info, RunStatus status,
                            std::string_view error) {
  Statement& st = c.cached(
      "INSERT INTO runs(kind, status, started_at, finished_at, wall_s, scenario_path, "
      "scenario_text, overrides, seed, git_revision, spectrum_policy, search_policy, episodes, "
      "trace_level, batch, label, error, host, threads, uavs, channels, jammers, grid_x, grid_y, "
      "slots_per_cycle, cycle_limit) "
      "VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
  int i = 1;
  st.bind_text(i++, info.kind.empty() ? std::string_view("run") : std::string_view(info.kind));
  st.bind_text(i++, run_status_name(status));
  st.bind_text_or_null(i++, info.started_at);
  st.bind_text_or_null(i++, info.finished_at);
  st.bind_optional(i++, non_negative(info.wall_s));
  st.bind_text_or_null(i++, info.scenario_path);
  st.bind_text_or_null(i++, info.scenario_text);
  st.bind_text_or_null(i++, info.overrides);
  st.bind_int(i++, static_cast<std::int64_t>(info.seed));
  st.bind_text_or_null(i++, info.git_revision);
  st.bind_text_or_null(i++, info.spectrum_policy);
  st.bind_text_or_null(i++, info.search_policy);
  st.bind_int(i++, info.episodes);
  st.bind_text(i++, trace_level_name(info.trace_level));
  st.bind_text_or_null(i++, info.batch);
  st.bind_text_or_null(i++, info.label);
  st.bind_text_or_null(i++, error);
  st.bind_text_or_null(i++, info.host);
  st.bind_optional(i++, info.threads);
  st.bind_optional(i++, info.uavs);
  st.bind_optional(i++, info.channels);
  st.bind_optional(i++, info.jammers);
  st.bind_optional(i++, info.grid_x);
  st.bind_optional(i++, info.grid_y);
  st.bind_optional(i++, info.slots_per_cycle);
  st.bind_optional(i++, info.cycle_limit);
  st.run();
  return c.last_insert_rowid();
}

std::int64_t RunWriter::commit(Store& store, const Progress& progress) {
  return commit(store, RunStatus::kDone, "", progress);
}

std::int64_t RunWriter::commit(Store& store, RunStatus status, std::string_view error,
                               const Progress& progress) {
  finish_times();
  const std::int64_t run_id = store.write_transaction([&](Connection& c) {
    const std::int64_t id = insert_run_row(c, info_, status, error);
    ProgressCounter pc{progress};
    // One table after another, in the order of analysis/tables.h.
    std::vector<tables::ParamRow> params;
    params.reserve(params_.size());
    for (const auto& [k, v] : params_) params.push_back({k, v});
    insert_table(c, tables::kRunParams, id, params, pc);
    insert_table(c, tables::kEpisodes, id, episodes_, pc);
    insert_table(c, tables::kEpisodeBounds, id, bounds_, pc);
    insert_table(c, tables::kTrainEpisodes, id, train_, pc);
    insert_table(c, tables::kCycles, id, cycles_, pc);
    insert_table(c, tables::kUavCycles, id, uav_cycles_, pc);
    insert_table(c, tables::kTargets, id, targets_, pc);
    insert_table(c, tables::kTpm, id, tpm_, pc);
    insert_table(c, tables::kTpmChanges, id, tpm_changes_, pc);
    insert_table(c, tables::kSlots, id, slots_, pc);
    insert_table(c, tables::kJammerSlots, id, jammer_slots_, pc);
    insert_table(c, tables::kEvents, id, events_, pc);
    std::vector<tables::EventTypeRow> types;
    for (std::size_t t = 0; t < event_type_names_.size(); ++t) {
      if (!event_type_names_[t].empty()) {
        types.push_back({static_cast<std::int64_t>(t), event_type_names_[t]});
      }
    }
    insert_table(c, tables::kEventTypes, id, types, pc);
    return id;
  });
  clear();
  return run_id;
}

std::int64_t RunWriter::abandon(Store& store, RunStatus status, std::string_view error) {
  COSEARCH_ASSERT(status != RunStatus::kDone, "abandon() records a failed or interrupted run");
  clear();
  finish_times();
  return store.write_transaction(
      [&](Connection& c) { return insert_run_row(c, info_, status, error); });
}

}  // namespace cosearch::analysis
