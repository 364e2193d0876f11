#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "analysis/rows.h"
#include "analysis/sqlite.h"

// The tables a RunWriter fills, each described once: its columns after run_id, in order, with
// their SQL declaration and how a row's field binds to them. schema.cpp writes the CREATE
// TABLE statements from these descriptions and run_writer.cpp its INSERT statements and
// bindings, so a column cannot be added to one and forgotten in the other. The columns are
// documented in analysis/SCHEMA.md.

namespace cosearch::analysis::tables {

/// One column: its name, its SQL declaration, and the binding of a row's value to parameter
/// `index`; a generated column (computed by SQLite) has no binding and is not written.
template <class Row>
struct Column {
  std::string_view name;
  std::string_view decl;
  void (*bind)(Statement& st, int index, const Row& row) = nullptr;
};

/// A child table of `runs`: run_id first, then `columns`; `key` is its primary key clause and
/// `after` the statements that follow its CREATE TABLE (indexes), or "".
template <class Row>
struct Table {
  std::string_view name;
  std::span<const Column<Row>> columns;
  std::string_view key;
  std::string_view after = "";
};

/// The parameters a written row binds: run_id and every column that has a binding.
template <class Row>
int written_columns(const Table<Row>& t) {
  return 1 +
         static_cast<int>(std::count_if(t.columns.begin(), t.columns.end(),
                                        [](const Column<Row>& c) { return c.bind != nullptr; }));
}

/// "INSERT INTO name(run_id, a, b, ...) VALUES " (the value tuples follow).
template <class Row>
std::string insert_head(const Table<Row>& t) {
  std::string s = "INSERT INTO " + std::string(t.name) + "(run_id";
  for (const Column<Row>& c : t.columns) {
    if (c.bind == nullptr) continue;
    s += ", ";
    s += c.name;
  }
  return s + ") VALUES ";
}

/// Binds run_id and `row`'s columns from parameter `first` on.
template <class Row>
void bind_row(Statement& st, int first, std::int64_t run_id, const Table<Row>& t, const Row& row) {
  st.bind_int(first, run_id);
  int p = first + 1;
  for (const Column<Row>& c : t.columns) {
    if (c.bind != nullptr) c.bind(st, p++, row);
  }
}

/// The CREATE TABLE statement (and what follows it), names padded to one column as the rest
/// of the schema is written.
template <class Row>
std::string create_sql(const Table<Row>& t) {
  constexpr std::string_view kRunId = "run_id";
  std::size_t width = kRunId.size();
  for (const Column<Row>& c : t.columns) width = std::max(width, c.name.size());
  auto line = [&](std::string_view name, std::string_view decl) {
    return "  " + std::string(name) + std::string(width + 1 - name.size(), ' ') +
           std::string(decl) + ",\n";
  };
  std::string s = "CREATE TABLE IF NOT EXISTS " + std::string(t.name) + "(\n";
  s += line(kRunId, "INTEGER NOT NULL REFERENCES runs ON DELETE CASCADE");
  for (const Column<Row>& c : t.columns) s += line(c.name, c.decl);
  s += "  " + std::string(t.key) + "\n) STRICT, WITHOUT ROWID;\n";
  s += t.after;
  return s;
}

// ---- Bindings ----------------------------------------------------------------------------

inline void bind_value(Statement& st, int i, std::int64_t v) { st.bind_int(i, v); }
inline void bind_value(Statement& st, int i, std::uint64_t v) {
  st.bind_int(i, static_cast<std::int64_t>(v));  // seeds and sequence numbers: the same bits
}
inline void bind_value(Statement& st, int i, double v) { st.bind_double(i, v); }
inline void bind_value(Statement& st, int i, bool v) { st.bind_int(i, v ? 1 : 0); }
inline void bind_value(Statement& st, int i, std::string_view v) { st.bind_text(i, v); }
inline void bind_value(Statement& st, int i, const std::string& v) { st.bind_text(i, v); }
inline void bind_value(Statement& st, int i, const std::optional<std::int64_t>& v) {
  st.bind_optional(i, v);
}
inline void bind_value(Statement& st, int i, const std::optional<double>& v) {
  st.bind_optional(i, v);
}
inline void bind_value(Statement& st, int i, const std::optional<bool>& v) {
  st.bind_optional(i, v ? std::optional<std::int64_t>(*v ? 1 : 0) : std::nullopt);
}

/// Binds the field `M` of the row as it is.
template <auto M, class Row>
void field(Statement& st, int i, const Row& r) {
  bind_value(st, i, r.*M);
}

/// A wall time: NULL when negative (not measured).
template <auto M, class Row>
void wall_time(Statement& st, int i, const Row& r) {
  const double v = r.*M;
  if (v < 0) {
    st.bind_null(i);
  } else {
    st.bind_double(i, v);
  }
}

// ---- The rows that are not in rows.h -------------------------------------------------------

/// A run parameter (`run_params`).
struct ParamRow {
  std::string_view key;
  std::string_view value;
};

/// An event type's name (`event_types`).
struct EventTypeRow {
  std::int64_t type = 0;
  std::string_view name;
};

// ---- The tables --------------------------------------------------------------------------

inline constexpr Column<ParamRow> kRunParamsColumns[] = {
    {"key", "TEXT NOT NULL", field<&ParamRow::key>},
    {"value", "TEXT NOT NULL", field<&ParamRow::value>},
};
inline constexpr Table<ParamRow> kRunParams{
    "run_params", kRunParamsColumns, "PRIMARY KEY (run_id, key)",
    "CREATE INDEX IF NOT EXISTS run_params_by_key ON run_params(key, value);\n"};

inline constexpr Column<EpisodeRow> kEpisodesColumns[] = {
    {"episode", "INTEGER NOT NULL", field<&EpisodeRow::episode>},
    {"seed", "INTEGER", field<&EpisodeRow::seed>},
    {"cycles", "INTEGER NOT NULL", field<&EpisodeRow::cycles>},
    {"completed", "INTEGER NOT NULL CHECK (completed IN (0, 1))", field<&EpisodeRow::completed>},
    {"cycles_to_completion",
     "INTEGER GENERATED ALWAYS AS (CASE WHEN completed THEN cycles END) VIRTUAL"},
    {"initial_coverage", "REAL", field<&EpisodeRow::initial_coverage>},
    {"final_coverage", "REAL", field<&EpisodeRow::final_coverage>},
    {"targets", "INTEGER", field<&EpisodeRow::targets>},
    {"targets_found", "INTEGER", field<&EpisodeRow::targets_found>},
    {"wrongly_cleared", "INTEGER", field<&EpisodeRow::wrongly_cleared>},
    {"slots", "INTEGER NOT NULL", field<&EpisodeRow::slots>},
    {"mean_sum_rate_bps", "REAL", field<&EpisodeRow::mean_sum_rate_bps>},
    {"genie_sum_rate_bps", "REAL", field<&EpisodeRow::genie_sum_rate_bps>},
    {"upload_success_rate", "REAL", field<&EpisodeRow::upload_success_rate>},
    {"switches", "INTEGER", field<&EpisodeRow::switches>},
    {"jammed_uav_slots", "INTEGER", field<&EpisodeRow::jammed_uav_slots>},
    {"collided_uav_slots", "INTEGER", field<&EpisodeRow::collided_uav_slots>},
    {"total_reward", "REAL", field<&EpisodeRow::total_reward>},
    {"wall_s", "REAL", wall_time<&EpisodeRow::wall_s>},
};
inline constexpr Table<EpisodeRow> kEpisodes{"episodes", kEpisodesColumns,
                                             "PRIMARY KEY (run_id, episode)"};

inline constexpr Column<EpisodeBoundRow> kEpisodeBoundsColumns[] = {
    {"episode", "INTEGER NOT NULL", field<&EpisodeBoundRow::episode>},
    {"look_count", "INTEGER NOT NULL", field<&EpisodeBoundRow::look_count>},
    {"confirmation", "INTEGER NOT NULL", field<&EpisodeBoundRow::confirmation>},
    {"reach", "INTEGER NOT NULL", field<&EpisodeBoundRow::reach>},
    {"tour", "INTEGER", field<&EpisodeBoundRow::tour>},
    {"best", "INTEGER NOT NULL", field<&EpisodeBoundRow::best>},
};
inline constexpr Table<EpisodeBoundRow> kEpisodeBounds{"episode_bounds", kEpisodeBoundsColumns,
                                                       "PRIMARY KEY (run_id, episode)"};

inline constexpr Column<CycleRow> kCyclesColumns[] = {
    {"episode", "INTEGER NOT NULL", field<&CycleRow::episode>},
    {"cycle", "INTEGER NOT NULL", field<&CycleRow::cycle>},
    {"time_s", "REAL", field<&CycleRow::time_s>},
    {"coverage", "REAL", field<&CycleRow::coverage>},
    {"uncertainty", "REAL", field<&CycleRow::uncertainty>},
    {"uploads_ok", "INTEGER", field<&CycleRow::uploads_ok>},
    {"reward", "REAL", field<&CycleRow::reward>},
};
inline constexpr Table<CycleRow> kCycles{"cycles", kCyclesColumns,
                                         "PRIMARY KEY (run_id, episode, cycle)"};

inline void bind_heading(Statement& st, int i, const UavCycleRow& r) {
  if (r.heading < 0) {
    st.bind_null(i);
  } else {
    st.bind_int(i, r.heading);
  }
}
inline constexpr Column<UavCycleRow> kUavCyclesColumns[] = {
    {"episode", "INTEGER NOT NULL", field<&UavCycleRow::episode>},
    {"cycle", "INTEGER NOT NULL", field<&UavCycleRow::cycle>},
    {"uav", "INTEGER NOT NULL", field<&UavCycleRow::uav>},
    {"x", "INTEGER NOT NULL", field<&UavCycleRow::x>},
    {"y", "INTEGER NOT NULL", field<&UavCycleRow::y>},
    {"heading", "INTEGER CHECK (heading BETWEEN 0 AND 8)", bind_heading},
    {"mu", "INTEGER NOT NULL CHECK (mu IN (0, 1))", field<&UavCycleRow::mu>},
    {"data_bits", "REAL", field<&UavCycleRow::data_bits>},
    {"r_max_bits", "REAL", field<&UavCycleRow::r_max_bits>},
};
inline constexpr Table<UavCycleRow> kUavCycles{"uav_cycles", kUavCyclesColumns,
                                               "PRIMARY KEY (run_id, episode, cycle, uav)"};

inline void bind_found(Statement& st, int i, const TargetRow& r) {
  st.bind_optional(i, r.found ? std::optional<std::int64_t>(*r.found ? 1 : 0) : std::nullopt);
}
inline constexpr Column<TargetRow> kTargetsColumns[] = {
    {"episode", "INTEGER NOT NULL", field<&TargetRow::episode>},
    {"target", "INTEGER NOT NULL", field<&TargetRow::target>},
    {"x", "INTEGER NOT NULL", field<&TargetRow::x>},
    {"y", "INTEGER NOT NULL", field<&TargetRow::y>},
    {"found", "INTEGER CHECK (found IN (0, 1))", bind_found},
};
inline constexpr Table<TargetRow> kTargets{"targets", kTargetsColumns,
                                           "PRIMARY KEY (run_id, episode, target)"};

inline void bind_stage(Statement& st, int i, const TpmCellRow& r) {
  st.bind_text(i, tpm_stage_name(r.stage));
}
inline constexpr Column<TpmCellRow> kTpmColumns[] = {
    {"episode", "INTEGER NOT NULL", field<&TpmCellRow::episode>},
    {"stage", "TEXT NOT NULL CHECK (stage IN ('initial', 'final'))", bind_stage},
    {"x", "INTEGER NOT NULL", field<&TpmCellRow::x>},
    {"y", "INTEGER NOT NULL", field<&TpmCellRow::y>},
    {"p", "REAL NOT NULL", field<&TpmCellRow::p>},
};
inline constexpr Table<TpmCellRow> kTpm{"tpm", kTpmColumns,
                                        "PRIMARY KEY (run_id, episode, stage, x, y)"};

inline constexpr Column<TpmChangeRow> kTpmChangesColumns[] = {
    {"episode", "INTEGER NOT NULL", field<&TpmChangeRow::episode>},
    {"cycle", "INTEGER NOT NULL", field<&TpmChangeRow::cycle>},
    {"x", "INTEGER NOT NULL", field<&TpmChangeRow::x>},
    {"y", "INTEGER NOT NULL", field<&TpmChangeRow::y>},
    {"p", "REAL NOT NULL", field<&TpmChangeRow::p>},
};
inline constexpr Table<TpmChangeRow> kTpmChanges{"tpm_changes", kTpmChangesColumns,
                                                 "PRIMARY KEY (run_id, episode, cycle, x, y)"};

inline constexpr Column<SlotRow> kSlotsColumns[] = {
    {"episode", "INTEGER NOT NULL", field<&SlotRow::episode>},
    {"cycle", "INTEGER NOT NULL", field<&SlotRow::cycle>},
    {"slot", "INTEGER NOT NULL", field<&SlotRow::slot>},
    {"uav", "INTEGER NOT NULL", field<&SlotRow::uav>},
    {"channel", "INTEGER NOT NULL", field<&SlotRow::channel>},
    {"time_s", "REAL", field<&SlotRow::time_s>},
    {"sinr_db", "REAL", field<&SlotRow::sinr_db>},
    {"rate_bps", "REAL", field<&SlotRow::rate_bps>},
    {"jammed", "INTEGER NOT NULL", field<&SlotRow::jammed>},
    {"collided", "INTEGER NOT NULL", field<&SlotRow::collided>},
    {"switched", "INTEGER NOT NULL", field<&SlotRow::switched>},
};
inline constexpr Table<SlotRow> kSlots{"slots", kSlotsColumns,
                                       "PRIMARY KEY (run_id, episode, cycle, slot, uav)"};

inline constexpr Column<JammerSlotRow> kJammerSlotsColumns[] = {
    {"episode", "INTEGER NOT NULL", field<&JammerSlotRow::episode>},
    {"cycle", "INTEGER NOT NULL", field<&JammerSlotRow::cycle>},
    {"slot", "INTEGER NOT NULL", field<&JammerSlotRow::slot>},
    {"jammer", "INTEGER NOT NULL", field<&JammerSlotRow::jammer>},
    {"channel", "INTEGER NOT NULL", field<&JammerSlotRow::channel>},
    {"overlap", "REAL NOT NULL", field<&JammerSlotRow::overlap>},
};
inline constexpr Table<JammerSlotRow> kJammerSlots{
    "jammer_slots", kJammerSlotsColumns,
    "PRIMARY KEY (run_id, episode, cycle, slot, jammer, channel)"};

inline constexpr Column<EventRow> kEventsColumns[] = {
    {"episode", "INTEGER NOT NULL", field<&EventRow::episode>},
    {"seq", "INTEGER NOT NULL", field<&EventRow::seq>},
    {"time_ns", "INTEGER NOT NULL", field<&EventRow::time_ns>},
    {"type", "INTEGER NOT NULL", field<&EventRow::type>},
    {"priority", "INTEGER NOT NULL", field<&EventRow::priority>},
};
inline constexpr Table<EventRow> kEvents{"events", kEventsColumns,
                                         "PRIMARY KEY (run_id, episode, seq)"};

inline constexpr Column<EventTypeRow> kEventTypesColumns[] = {
    {"type", "INTEGER NOT NULL", field<&EventTypeRow::type>},
    {"name", "TEXT NOT NULL", field<&EventTypeRow::name>},
};
inline constexpr Table<EventTypeRow> kEventTypes{"event_types", kEventTypesColumns,
                                                 "PRIMARY KEY (run_id, type)"};

inline constexpr Column<TrainEpisodeRow> kTrainEpisodesColumns[] = {
    {"task", "TEXT NOT NULL", field<&TrainEpisodeRow::task>},
    {"algo", "TEXT NOT NULL", field<&TrainEpisodeRow::algo>},
    {"episode", "INTEGER NOT NULL", field<&TrainEpisodeRow::episode>},
    {"reward", "REAL", field<&TrainEpisodeRow::reward>},
    {"steps", "INTEGER", field<&TrainEpisodeRow::steps>},
    {"wall_s", "REAL", wall_time<&TrainEpisodeRow::wall_s>},
    {"genie_fraction", "REAL", field<&TrainEpisodeRow::genie_fraction>},
    {"cycles", "INTEGER", field<&TrainEpisodeRow::cycles>},
    {"coverage", "REAL", field<&TrainEpisodeRow::coverage>},
    {"policy_loss", "REAL", field<&TrainEpisodeRow::policy_loss>},
    {"value_loss", "REAL", field<&TrainEpisodeRow::value_loss>},
    {"entropy", "REAL", field<&TrainEpisodeRow::entropy>},
    // Schema version 2 (last, where ALTER TABLE ADD COLUMN puts them in a version-1 file).
    {"imitation", "INTEGER", field<&TrainEpisodeRow::imitation>},
    {"anchor_loss", "REAL", field<&TrainEpisodeRow::anchor_loss>},
};
inline constexpr Table<TrainEpisodeRow> kTrainEpisodes{"train_episodes", kTrainEpisodesColumns,
                                                       "PRIMARY KEY (run_id, task, algo, episode)"};

}  // namespace cosearch::analysis::tables
