#include "analysis/schema.h"

#include <string>

#include "analysis/tables.h"

namespace cosearch::analysis {
namespace {

// Every statement is IF NOT EXISTS: a later build may add tables (never change existing ones)
// within a schema version, and opening an older file of the same version adds them.
// Every child table is WITHOUT ROWID with the natural key as primary key, so the rows of a
// run (written in key order) append to the end of one B-tree and a run's rows are contiguous.
// STRICT makes SQLite check the column types. Columns are documented in analysis/SCHEMA.md.
constexpr std::string_view kTablesHead = R"sql(
CREATE TABLE IF NOT EXISTS meta(
  key   TEXT PRIMARY KEY,
  value TEXT NOT NULL
) STRICT;

CREATE TABLE IF NOT EXISTS runs(
  run_id          INTEGER PRIMARY KEY,
  kind            TEXT NOT NULL DEFAULT 'run',
  status          TEXT NOT NULL CHECK (status IN ('done', 'failed', 'interrupted')),
  started_at      TEXT,
  finished_at     TEXT,
  wall_s          REAL,
  scenario_path   TEXT,
  scenario_text   TEXT,
  overrides       TEXT,
  seed            INTEGER,
  git_revision    TEXT,
  spectrum_policy TEXT,
  search_policy   TEXT,
  episodes        INTEGER,
  trace_level     TEXT NOT NULL CHECK (trace_level IN ('summary', 'cycles', 'full')),
  batch           TEXT,
  label           TEXT,
  error           TEXT,
  host            TEXT,
  threads         INTEGER,
  uavs            INTEGER,
  channels        INTEGER,
  jammers         INTEGER,
  grid_x          INTEGER,
  grid_y          INTEGER,
  slots_per_cycle INTEGER,
  cycle_limit     INTEGER
) STRICT;
CREATE INDEX IF NOT EXISTS runs_by_batch ON runs(batch, label);

)sql";

// The tables after the child tables of runs (the study's), in the same raw form.
constexpr std::string_view kTablesTail = R"sql(
CREATE TABLE IF NOT EXISTS study_cells(
  cell             TEXT PRIMARY KEY,
  study            TEXT NOT NULL,
  kind             TEXT NOT NULL CHECK (kind IN ('train', 'eval')),
  section          TEXT NOT NULL,
  task             TEXT,
  algo             TEXT,
  seed             INTEGER,
  params           TEXT NOT NULL,
  spectrum         TEXT,
  search           TEXT,
  spectrum_learned INTEGER CHECK (spectrum_learned IN (0, 1)),
  search_learned   INTEGER CHECK (search_learned IN (0, 1)),
  train_seed       INTEGER,
  run_id           INTEGER NOT NULL REFERENCES runs ON DELETE CASCADE,
  wall_s           REAL,
  cpu_s            REAL,
  finished_at      TEXT,
  command          TEXT
) STRICT;
CREATE INDEX IF NOT EXISTS study_cells_by_run ON study_cells(run_id);
)sql";

// Run-level means are weighted so that they equal the mean over all slots (rates) or all
// UAV-cycles (upload success) of the run, not the mean of per-episode means: episodes that
// complete early have fewer slots.
constexpr std::string_view kViews = R"sql(
CREATE VIEW throughput AS
SELECT e.run_id, e.episode,
       e.mean_sum_rate_bps / 1e6 AS mean_sum_rate_mbps,
       e.genie_sum_rate_bps / 1e6 AS genie_sum_rate_mbps,
       e.mean_sum_rate_bps / NULLIF(e.genie_sum_rate_bps, 0) AS genie_fraction,
       e.upload_success_rate,
       CAST(e.switches AS REAL) / NULLIF(e.slots, 0) AS switches_per_slot,
       CAST(e.jammed_uav_slots AS REAL) / NULLIF(e.slots * r.uavs, 0) AS jammed_fraction,
       CAST(e.collided_uav_slots AS REAL) / NULLIF(e.slots * r.uavs, 0) AS collided_fraction,
       e.slots
FROM episodes e JOIN runs r USING (run_id);

CREATE VIEW coverage_curve AS
SELECT run_id, episode, cycle, coverage FROM (
  SELECT e.run_id, e.episode, 0 AS cycle, e.initial_coverage AS coverage
  FROM episodes e
  WHERE EXISTS (SELECT 1 FROM cycles c WHERE c.run_id = e.run_id AND c.episode = e.episode)
  UNION ALL
  SELECT run_id, episode, cycle, coverage FROM cycles)
ORDER BY run_id, episode, cycle;

CREATE VIEW search_steps AS
SELECT run_id, episode, cycles_to_completion, cycles, completed, final_coverage,
       targets, targets_found, wrongly_cleared
FROM episodes;

CREATE VIEW run_list AS
SELECT run_id, kind, status, started_at, finished_at, wall_s, scenario_path, overrides, seed,
       git_revision, spectrum_policy, search_policy, episodes, trace_level, batch, label,
       uavs, channels, jammers, grid_x, grid_y, slots_per_cycle, cycle_limit, error
FROM runs;

CREATE VIEW run_summary AS
SELECT r.run_id, r.kind, r.status, r.label, r.spectrum_policy, r.search_policy, r.seed,
       r.jammers, r.trace_level,
       count(e.episode) AS episodes,
       sum(e.mean_sum_rate_bps * e.slots) / NULLIF(sum(e.slots), 0) / 1e6 AS mean_sum_rate_mbps,
       sum(e.mean_sum_rate_bps * e.slots) / NULLIF(sum(e.genie_sum_rate_bps * e.slots), 0)
         AS genie_fraction,
       sum(e.upload_success_rate * e.cycles) / NULLIF(sum(e.cycles), 0) AS upload_success_rate,
       CAST(sum(e.switches) AS REAL) / NULLIF(sum(e.slots), 0) AS switches_per_slot,
       avg(e.completed) AS completion_rate,
       avg(e.cycles_to_completion) AS mean_cycles_to_completion,
       avg(e.cycles) AS mean_cycles,
       avg(e.final_coverage) AS mean_final_coverage,
       avg(e.targets_found) AS mean_targets_found,
       avg(e.wrongly_cleared) AS mean_wrongly_cleared,
       r.started_at, r.wall_s, r.git_revision, r.error
FROM runs r LEFT JOIN episodes e USING (run_id)
GROUP BY r.run_id;

CREATE VIEW sweep_summary AS
SELECT r.batch, r.label, r.spectrum_policy, r.search_policy, r.jammers,
       count(DISTINCT r.run_id) AS runs,
       count(e.episode) AS episodes,
       sum(e.mean_sum_rate_bps * e.slots) / NULLIF(sum(e.slots), 0) / 1e6 AS mean_sum_rate_mbps,
       min(e.mean_sum_rate_bps) / 1e6 AS min_sum_rate_mbps,
       max(e.mean_sum_rate_bps) / 1e6 AS max_sum_rate_mbps,
       sum(e.mean_sum_rate_bps * e.slots) / NULLIF(sum(e.genie_sum_rate_bps * e.slots), 0)
         AS genie_fraction,
       sum(e.upload_success_rate * e.cycles) / NULLIF(sum(e.cycles), 0) AS upload_success_rate,
       avg(e.completed) AS completion_rate,
       avg(e.cycles_to_completion) AS mean_cycles_to_completion,
       avg(e.cycles) AS mean_cycles,
       avg(e.final_coverage) AS mean_final_coverage,
       min(r.run_id) AS first_run_id,
       max(r.run_id) AS last_run_id
FROM runs r JOIN episodes e USING (run_id)
WHERE r.status = 'done'
GROUP BY r.batch, r.label, r.spectrum_policy, r.search_policy, r.jammers;

CREATE VIEW run_parameters AS
SELECT p.run_id, r.batch, r.label, p.key, p.value
FROM run_params p JOIN runs r USING (run_id);

CREATE VIEW training_curve AS
SELECT t.run_id, r.seed, r.label, t.task, t.algo, t.episode, t.reward, t.steps,
       t.genie_fraction, t.cycles, t.coverage, t.policy_loss, t.value_loss, t.entropy, t.wall_s,
       t.imitation, t.anchor_loss
FROM train_episodes t JOIN runs r USING (run_id);

CREATE VIEW trajectories AS
SELECT run_id, episode, uav, cycle, x, y, heading, mu, data_bits, r_max_bits
FROM uav_cycles;

CREATE VIEW target_layout AS
SELECT run_id, episode, target, x, y, found
FROM targets;

CREATE VIEW tpm_map AS
SELECT run_id, episode, stage, x, y, p
FROM tpm;

CREATE VIEW map_changes AS
SELECT run_id, episode, cycle, x, y, p
FROM tpm_changes;

CREATE VIEW slot_choices AS
SELECT s.run_id, s.episode, s.cycle, s.slot,
       (s.cycle - 1) * r.slots_per_cycle + s.slot AS slot_index,
       s.time_s, s.uav, s.channel, s.sinr_db, s.rate_bps / 1e6 AS rate_mbps,
       s.jammed, s.collided, s.switched
FROM slots s JOIN runs r USING (run_id);

CREATE VIEW jammed_channels AS
SELECT j.run_id, j.episode, j.cycle, j.slot,
       (j.cycle - 1) * r.slots_per_cycle + j.slot AS slot_index,
       j.channel, count(*) AS jammers, max(j.overlap) AS overlap
FROM jammer_slots j JOIN runs r USING (run_id)
GROUP BY j.run_id, j.episode, j.cycle, j.slot, j.channel;

CREATE VIEW study_runs AS
SELECT c.cell, c.study, c.kind, c.section, c.task, c.algo, c.seed, c.params, c.spectrum,
       c.search, c.spectrum_learned, c.search_learned, c.train_seed, c.run_id, c.wall_s,
       c.cpu_s, c.finished_at, c.command, r.jammers
FROM study_cells c JOIN runs r USING (run_id);

CREATE VIEW study_training_curve AS
SELECT c.section, c.task, c.algo, c.params, t.episode,
       count(*) AS seeds,
       avg(t.reward) AS mean_reward, min(t.reward) AS min_reward, max(t.reward) AS max_reward,
       avg(CAST(t.reward AS REAL) / NULLIF(t.steps, 0)) AS mean_reward_per_step,
       avg(t.genie_fraction) AS mean_genie_fraction, min(t.genie_fraction) AS min_genie_fraction,
       max(t.genie_fraction) AS max_genie_fraction,
       avg(t.cycles) AS mean_cycles, min(t.cycles) AS min_cycles, max(t.cycles) AS max_cycles
FROM study_cells c JOIN train_episodes t USING (run_id)
WHERE c.kind = 'train'
GROUP BY c.section, c.task, c.algo, c.params, t.episode;

CREATE VIEW study_evaluations AS
SELECT c.section, c.spectrum, c.search, c.spectrum_learned, c.search_learned, c.params,
       s.jammers, count(*) AS runs, sum(s.episodes) AS episodes,
       avg(s.genie_fraction) AS genie_fraction, min(s.genie_fraction) AS min_genie_fraction,
       max(s.genie_fraction) AS max_genie_fraction,
       avg(s.upload_success_rate) AS upload_success_rate,
       avg(s.switches_per_slot) AS switches_per_slot,
       avg(s.mean_sum_rate_mbps) AS mean_sum_rate_mbps,
       avg(s.mean_cycles) AS mean_cycles, min(s.mean_cycles) AS min_mean_cycles,
       max(s.mean_cycles) AS max_mean_cycles,
       avg(s.completion_rate) AS completion_rate,
       avg(s.mean_final_coverage) AS mean_final_coverage
FROM study_cells c JOIN run_summary s USING (run_id)
WHERE c.kind = 'eval'
GROUP BY c.section, c.spectrum, c.search, c.spectrum_learned, c.search_learned, c.params,
         s.jammers;

CREATE VIEW event_trace AS
SELECT e.run_id, e.episode, e.seq, e.time_ns, e.time_ns * 1e-9 AS time_s, e.type,
       t.name, e.priority
FROM events e LEFT JOIN event_types t ON t.run_id = e.run_id AND t.type = e.type;
)sql";

// meta and runs, then the child tables of runs from their descriptions (analysis/tables.h,
// shared with the RunWriter), then the study's tables.
const std::string& tables_sql() {
  static const std::string sql = [] {
    std::string t(kTablesHead);
    auto add = [&t](const auto& table) { t += tables::create_sql(table) + "\n"; };
    add(tables::kRunParams);
    add(tables::kEpisodes);
    add(tables::kCycles);
    add(tables::kUavCycles);
    add(tables::kTargets);
    add(tables::kTpm);
    add(tables::kTpmChanges);
    add(tables::kSlots);
    add(tables::kJammerSlots);
    add(tables::kEvents);
    add(tables::kEventTypes);
    add(tables::kTrainEpisodes);
    add(tables::kEpisodeBounds);
    t += kTablesTail.substr(1);  // the raw literal's leading newline
    return t;
  }();
  return sql;
}

}  // namespace

std::string_view schema_tables_sql() { return tables_sql(); }
std::string_view schema_views_sql() { return kViews; }

const std::vector<ViewInfo>& documented_views() {
  static const std::vector<ViewInfo> views = {
      {"throughput",
       "per run and episode: mean sum rate (Mbit/s), genie fraction, uploads, switches"},
      {"coverage_curve", "per run, episode and cycle: coverage (cycle 0 = initial)"},
      {"search_steps", "per run and episode: cycles to completion (NULL if not completed)"},
      {"run_list", "every run: status, times, scenario, seed, revision, policies, error"},
      {"run_summary", "per run: episodes, slot-weighted throughput, completion, coverage"},
      {"sweep_summary", "per sweep batch and cell: runs, throughput, cycles, coverage"},
      {"run_parameters", "per run: the sweep grid's key = value assignments"},
      {"training_curve", "per training run, task, algorithm and episode: reward and extras"},
      {"trajectories", "per run, episode, UAV and cycle: cell, heading, mu (trace >= cycles)"},
      {"target_layout", "per run and episode: target cells and how they ended"},
      {"tpm_map", "per run, episode and stage (initial/final): the GTPM cell by cell"},
      {"map_changes", "per run, episode, cycle and changed cell: the GTPM's new p (trace >= cycles)"},
      {"slot_choices", "per UAV and slot: channel, SINR, rate, jammed/collided (trace full)"},
      {"jammed_channels", "per slot and channel: jammers on it (trace full)"},
      {"event_trace", "every kernel event with its type name (trace full)"},
      {"study_runs", "per study cell: its section, task, algorithm, seed, methods and run"},
      {"study_training_curve",
       "per study training section, algorithm, grid point and episode: mean, min, max over seeds"},
      {"study_evaluations",
       "per study evaluation section and method pair: genie fraction, uploads, cycles over runs"},
  };
  return views;
}

}  // namespace cosearch::analysis
