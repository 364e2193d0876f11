#include "analysis/run_writer.h"

#include <algorithm>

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
  return params_.size() + episodes_.size() + train_.size() + cycles_.size() + uav_cycles_.size() +
         targets_.size() + tpm_.size() + tpm_changes_.size() + slots_.size() + jammer_slots_.size() + events_.size() +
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

    {
      Statement& st = c.cached("INSERT INTO run_params(run_id, key, value) VALUES (?,?,?)");
      for (const auto& [k, v] : params_) {
        st.bind_int(1, id);
        st.bind_text(2, k);
        st.bind_text(3, v);
        st.run();
        pc.tick();
      }
    }
    {
      Statement& st = c.cached(
          "INSERT INTO episodes(run_id, episode, seed, cycles, completed, initial_coverage, "
          "final_coverage, targets, targets_found, wrongly_cleared, slots, mean_sum_rate_bps, "
          "genie_sum_rate_bps, upload_success_rate, switches, jammed_uav_slots, "
          "collided_uav_slots, total_reward, wall_s) "
          "VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
      for (const EpisodeRow& r : episodes_) {
        st.bind_int(1, id);
        st.bind_int(2, r.episode);
        st.bind_int(3, static_cast<std::int64_t>(r.seed));
        st.bind_int(4, r.cycles);
        st.bind_int(5, r.completed ? 1 : 0);
        st.bind_double(6, r.initial_coverage);
        st.bind_double(7, r.final_coverage);
        st.bind_int(8, r.targets);
        st.bind_int(9, r.targets_found);
        st.bind_int(10, r.wrongly_cleared);
        st.bind_int(11, r.slots);
        st.bind_double(12, r.mean_sum_rate_bps);
        st.bind_double(13, r.genie_sum_rate_bps);
        st.bind_double(14, r.upload_success_rate);
        st.bind_int(15, r.switches);
        st.bind_int(16, r.jammed_uav_slots);
        st.bind_int(17, r.collided_uav_slots);
        st.bind_double(18, r.total_reward);
        st.bind_optional(19, non_negative(r.wall_s));
        st.run();
        pc.tick();
      }
    }
    {
      Statement& st = c.cached(
          "INSERT INTO train_episodes(run_id, task, algo, episode, reward, steps, wall_s, "
          "genie_fraction, cycles, coverage, policy_loss, value_loss, entropy) "
          "VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?)");
      for (const TrainEpisodeRow& r : train_) {
        st.bind_int(1, id);
        st.bind_text(2, r.task);
        st.bind_text(3, r.algo);
        st.bind_int(4, r.episode);
        st.bind_double(5, r.reward);
        st.bind_int(6, r.steps);
        st.bind_optional(7, non_negative(r.wall_s));
        st.bind_optional(8, r.genie_fraction);
        st.bind_optional(9, r.cycles);
        st.bind_optional(10, r.coverage);
        st.bind_optional(11, r.policy_loss);
        st.bind_optional(12, r.value_loss);
        st.bind_optional(13, r.entropy);
        st.run();
        pc.tick();
      }
    }
    insert_rows(c,
                "INSERT INTO cycles(run_id, episode, cycle, time_s, coverage, uncertainty, "
                "uploads_ok, reward) VALUES ",
                8, cycles_, pc, [id](Statement& st, int p, const CycleRow& r) {
                  st.bind_int(p, id);
                  st.bind_int(p + 1, r.episode);
                  st.bind_int(p + 2, r.cycle);
                  st.bind_double(p + 3, r.time_s);
                  st.bind_double(p + 4, r.coverage);
                  st.bind_double(p + 5, r.uncertainty);
                  st.bind_int(p + 6, r.uploads_ok);
                  st.bind_double(p + 7, r.reward);
                });
    insert_rows(c,
                "INSERT INTO uav_cycles(run_id, episode, cycle, uav, x, y, heading, mu, "
                "data_bits, r_max_bits) VALUES ",
                10, uav_cycles_, pc, [id](Statement& st, int p, const UavCycleRow& r) {
                  st.bind_int(p, id);
                  st.bind_int(p + 1, r.episode);
                  st.bind_int(p + 2, r.cycle);
                  st.bind_int(p + 3, r.uav);
                  st.bind_int(p + 4, r.x);
                  st.bind_int(p + 5, r.y);
                  if (r.heading < 0) {
                    st.bind_null(p + 6);
                  } else {
                    st.bind_int(p + 6, r.heading);
                  }
                  st.bind_int(p + 7, r.mu ? 1 : 0);
                  st.bind_double(p + 8, r.data_bits);
                  st.bind_double(p + 9, r.r_max_bits);
                });
    {
      Statement& st = c.cached(
          "INSERT INTO targets(run_id, episode, target, x, y, found) VALUES (?,?,?,?,?,?)");
      for (const TargetRow& r : targets_) {
        st.bind_int(1, id);
        st.bind_int(2, r.episode);
        st.bind_int(3, r.target);
        st.bind_int(4, r.x);
        st.bind_int(5, r.y);
        st.bind_optional(6, r.found ? std::optional<std::int64_t>(*r.found ? 1 : 0) : std::nullopt);
        st.run();
        pc.tick();
      }
    }
    insert_rows(c, "INSERT INTO tpm(run_id, episode, stage, x, y, p) VALUES ", 6, tpm_, pc,
                [id](Statement& st, int p, const TpmCellRow& r) {
                  st.bind_int(p, id);
                  st.bind_int(p + 1, r.episode);
                  st.bind_text(p + 2, tpm_stage_name(r.stage));
                  st.bind_int(p + 3, r.x);
                  st.bind_int(p + 4, r.y);
                  st.bind_double(p + 5, r.p);
                });
    insert_rows(c, "INSERT INTO tpm_changes(run_id, episode, cycle, x, y, p) VALUES ", 6,
                tpm_changes_, pc, [id](Statement& st, int p, const TpmChangeRow& r) {
                  st.bind_int(p, id);
                  st.bind_int(p + 1, r.episode);
                  st.bind_int(p + 2, r.cycle);
                  st.bind_int(p + 3, r.x);
                  st.bind_int(p + 4, r.y);
                  st.bind_double(p + 5, r.p);
                });
    insert_rows(c,
                "INSERT INTO slots(run_id, episode, cycle, slot, uav, channel, time_s, sinr_db, "
                "rate_bps, jammed, collided, switched) VALUES ",
                12, slots_, pc, [id](Statement& st, int p, const SlotRow& r) {
                  st.bind_int(p, id);
                  st.bind_int(p + 1, r.episode);
                  st.bind_int(p + 2, r.cycle);
                  st.bind_int(p + 3, r.slot);
                  st.bind_int(p + 4, r.uav);
                  st.bind_int(p + 5, r.channel);
                  st.bind_double(p + 6, r.time_s);
                  st.bind_double(p + 7, r.sinr_db);
                  st.bind_double(p + 8, r.rate_bps);
                  st.bind_int(p + 9, r.jammed ? 1 : 0);
                  st.bind_int(p + 10, r.collided ? 1 : 0);
                  st.bind_int(p + 11, r.switched ? 1 : 0);
                });
    insert_rows(c,
                "INSERT INTO jammer_slots(run_id, episode, cycle, slot, jammer, channel, overlap) "
                "VALUES ",
                7, jammer_slots_, pc, [id](Statement& st, int p, const JammerSlotRow& r) {
                  st.bind_int(p, id);
                  st.bind_int(p + 1, r.episode);
                  st.bind_int(p + 2, r.cycle);
                  st.bind_int(p + 3, r.slot);
                  st.bind_int(p + 4, r.jammer);
                  st.bind_int(p + 5, r.channel);
                  st.bind_double(p + 6, r.overlap);
                });
    insert_rows(c, "INSERT INTO events(run_id, episode, seq, time_ns, type, priority) VALUES ", 6,
                events_, pc, [id](Statement& st, int p, const EventRow& r) {
                  st.bind_int(p, id);
                  st.bind_int(p + 1, r.episode);
                  st.bind_int(p + 2, static_cast<std::int64_t>(r.seq));
                  st.bind_int(p + 3, r.time_ns);
                  st.bind_int(p + 4, r.type);
                  st.bind_int(p + 5, r.priority);
                });
    {
      Statement& st = c.cached("INSERT INTO event_types(run_id, type, name) VALUES (?,?,?)");
      for (std::size_t t = 0; t < event_type_names_.size(); ++t) {
        if (event_type_names_[t].empty()) continue;
        st.bind_int(1, id);
        st.bind_int(2, static_cast<std::int64_t>(t));
        st.bind_text(3, event_type_names_[t]);
        st.run();
        pc.tick();
      }
    }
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
