#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "analysis/rows.h"
#include "analysis/store.h"
#include "mission/tpm.h"

namespace cosearch::scenarios::view {

/// What the page needs of a run besides its episodes: sizes, policies, the trace level and
/// the fixed scene (GCS, jammers, footprint), all in grid cells.
struct RunMeta {
  std::int64_t run_id = 0;
  std::string kind, status, trace_level = "cycles", label, spectrum, search;
  std::int64_t episodes = 0;  ///< episodes stored
  std::int64_t nx = 0, ny = 0, uavs = 0, channels = 0, slots_per_cycle = 0, cycle_limit = 0;
  double cell_m = 0;
  int footprint_reach = 1;                 ///< the sensor footprint's half-width, cells
  double eta_0 = 0.05, eta_1 = 0.95;       ///< a cell is resolved at p <= eta_0 or p >= eta_1
  mission::TpmModel tpm = mission::make_tpm_model({}, {});  ///< the resolved tests, in Q
  double gcs_x = 0, gcs_y = 0;             ///< cell units (cell (0, 0) spans [0, 1))
  std::vector<double> jammer_x, jammer_y;  ///< cell units
};

/// One UAV at the end of a cycle.
struct UavAt {
  std::int64_t x = 0, y = 0;
  bool mu = false;
  std::int64_t heading = -1;
};

/// A GTPM cell whose p changed in a cycle.
struct MapChange {
  std::int64_t x = 0, y = 0;
  double p = 0;
};

/// One search cycle as the page draws it. `slots` and `jammed` are empty below trace full.
struct CycleFrame {
  std::int64_t cycle = 0;  ///< from 1
  double coverage = 0, time_s = 0;
  std::int64_t uploads_ok = 0;
  double uploaded_bits = 0;  ///< sum over UAVs of R_i
  std::vector<UavAt> uavs;
  std::vector<MapChange> changes;
  /// Slot-major, then UAV: channel and flags (1 jammed, 2 collided), uavs per slot.
  std::vector<std::int16_t> channel;
  std::vector<std::uint8_t> flags;
  /// Per slot: jammed channels as a bit set (channels 0..63).
  std::vector<std::uint64_t> jammed;
  bool has_slots = false;
};

/// Everything the page shows of one episode; frames are built from it on demand.
struct EpisodeData {
  RunMeta meta;
  std::int64_t episode = 0;
  double initial_coverage = 0;
  std::vector<double> initial_p;  ///< p[y * nx + x]; empty below trace cycles
  struct Target {
    std::int64_t x = 0, y = 0;
    int found = -1;  ///< 1 declared present, 0 cleared, -1 unresolved
  };
  std::vector<Target> targets;
  std::vector<CycleFrame> cycles;  ///< cycles[k - 1] is cycle k
  bool complete = false;           ///< the episode has ended (always, in a replay)
  bool has_map_changes = false;    ///< map_changes rows exist (older databases lack them)
};

/// The run's metadata from run_list and its resolved scenario (runs.scenario_text). Throws
/// InputError when the run does not exist.
RunMeta load_run_meta(analysis::Store& store, std::int64_t run_id);

/// Run metadata from a scenario's resolved text, for a live run before anything is stored.
void fill_scene(RunMeta& meta, const std::string& scenario_text, std::uint64_t seed);

/// One stored episode through the documented views (trajectories, coverage_curve, tpm_map,
/// map_changes, target_layout, slot_choices, jammed_channels). Throws InputError when the
/// episode does not exist.
EpisodeData load_episode(analysis::Store& store, std::int64_t run_id, std::int64_t episode);

/// The runs of the database, as JSON: {"type":"runs","runs":[{...}, ...]}.
std::string runs_json(analysis::Store& store);

/// The header message of an episode: meta, initial map, targets, per-cycle series, what the
/// trace level lacks. `live` marks a running episode.
std::string header_json(const EpisodeData& ep, bool live);

/// Frames of cycles [from, from + count) clipped to what exists, as one message
/// {"type":"frames","frames":[...]}. Each frame holds only the map cells that changed.
std::string frames_json(const EpisodeData& ep, std::int64_t from, std::int64_t count);

/// A cell's p as the page draws it: 0 resolved absent, 1000 resolved present (the mission's
/// own tests in log-odds, with their tolerance: filler cells sit exactly at eta_0), else p in
/// thousandths clamped to [1, 999].
int cell_code(double p, const mission::TpmModel& model);

/// The JSON of one cycle's frame (at most a few KB: UAVs, changed cells, slots).
std::string frame_json(const EpisodeData& ep, const CycleFrame& f);

}  // namespace cosearch::scenarios::view
