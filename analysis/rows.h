#pragma once

// Plain rows of the results database (analysis/SCHEMA.md documents every column). analysis
// knows nothing of radio or mission: the assembly in scenarios fills these from their results.
// Numbering used throughout: episodes from 0; search cycles from 1 (cycle k is the k-th search
// cycle, values are taken at its end, after fusion; "cycle 0" is the initial state, kept in
// EpisodeRow::initial_coverage and the `tpm` rows of stage kInitial); slots from 0 within the
// upload window of their cycle; UAVs, jammers, targets from 0; grid cells (x, y) from 0.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "des/trace_level.h"

namespace cosearch::analysis {

/// How much of a run is stored (des/trace_level.h, where the scenario reader can name it).
using des::TraceLevel;
using des::trace_level_from_name;
using des::trace_level_name;

/// How a run ended. Only kDone runs have rows outside `runs`.
enum class RunStatus { kDone, kFailed, kInterrupted };
/// "done", "failed" or "interrupted".
std::string_view run_status_name(RunStatus status);

/// The `runs` row: what was run, with what, by whom. Text left empty and unset optionals are
/// stored as NULL. The writer fills started_at (at construction), finished_at and wall_s (at
/// commit) when they are left empty / negative.
struct RunInfo {
  std::string kind = "run";       ///< the subcommand: "run", "sweep", "train", "bench", ...
  std::string started_at{};       ///< ISO 8601 UTC, "2026-12-12T07:15:15.123Z"
  std::string finished_at{};      ///< ISO 8601 UTC
  double wall_s = -1;             ///< wall-clock duration, s
  std::string scenario_path{};    ///< as given on the command line
  std::string scenario_text{};    ///< the full resolved scenario (every key, after overrides)
  std::string overrides{};        ///< the command-line overrides, "jammer.count=5 radio.x=1"
  std::uint64_t seed = 0;         ///< scenario seed (stored as its signed 64-bit pattern)
  std::string git_revision{};     ///< `git describe` of the build
  std::string spectrum_policy{};  ///< "genie", "sweep-predict", a checkpoint path, ...
  std::string search_policy{};    ///< "greedy", "lawnmower", a checkpoint path, ...
  std::int64_t episodes = 0;      ///< episodes requested
  TraceLevel trace_level = TraceLevel::kCycles;
  std::string batch{};                     ///< groups the runs of one `cosearch sweep` invocation
  std::string label{};                     ///< the sweep cell, "jammer.count=3,jammer.phase=random"
  std::string host{};                      ///< optional: machine name
  std::optional<std::int64_t> threads{};   ///< optional: worker threads of the job
  std::optional<std::int64_t> uavs{};      ///< N
  std::optional<std::int64_t> channels{};  ///< M
  std::optional<std::int64_t> jammers{};   ///< jammer count
  std::optional<std::int64_t> grid_x{};    ///< N_x cells
  std::optional<std::int64_t> grid_y{};    ///< N_y cells
  std::optional<std::int64_t> slots_per_cycle{};  ///< N_c
  std::optional<std::int64_t> cycle_limit{};      ///< cycles after which an episode is cut
};

/// One evaluated episode (trace level summary and up).
struct EpisodeRow {
  std::int64_t episode = 0;
  std::uint64_t seed = 0;             ///< the episode's own seed, if it has one
  std::int64_t cycles = 0;            ///< search cycles run (== cycles to completion if completed)
  bool completed = false;             ///< every cell resolved before the cycle limit
  double initial_coverage = 0;        ///< eta_c before the first cycle, in [0, 1]
  double final_coverage = 0;          ///< eta_c after the last cycle, in [0, 1]
  std::int64_t targets = 0;           ///< targets placed
  std::int64_t targets_found = 0;     ///< targets whose cell ended declared present
  std::int64_t wrongly_cleared = 0;   ///< targets whose cell ended declared absent
  std::int64_t slots = 0;             ///< spectrum slots run (cycles x N_c)
  double mean_sum_rate_bps = 0;       ///< mean over the slots of the sum over UAVs of the rate
  double genie_sum_rate_bps = 0;      ///< the same for the genie (interference-free rates)
  double upload_success_rate = 0;     ///< fraction of UAV-cycles with mu = 1
  std::int64_t switches = 0;          ///< channel switches, summed over UAVs and slots
  std::int64_t jammed_uav_slots = 0;  ///< UAV-slots on a jammed channel
  std::int64_t collided_uav_slots = 0;  ///< UAV-slots sharing a channel with another UAV
  double total_reward = 0;              ///< the episode's summed (team) reward, task-defined
  double wall_s = -1;                   ///< optional wall time of the episode, s (< 0: NULL)
};

/// Lower bounds on an episode's cycles to completion (`episode_bounds`, any trace level; runs
/// that ask for them: `cosearch run --bounds`). MODEL §6; mission::CompletionBounds.
struct EpisodeBoundRow {
  std::int64_t episode = 0;
  std::int64_t look_count = 0;       ///< readings needed / readings per cycle
  std::int64_t confirmation = 0;     ///< target looks / (UAVs x targets per footprint)
  std::int64_t reach = 0;            ///< the latest cell's earliest sighting + its looks
  std::optional<std::int64_t> tour;  ///< exact minimum-makespan team tour (unset: > 16 targets)
  std::int64_t best = 0;             ///< the largest of them
};

/// One search cycle's team state (trace level cycles and up).
struct CycleRow {
  std::int64_t episode = 0;
  std::int64_t cycle = 1;       ///< from 1
  double time_s = 0;            ///< simulated time at the end of the cycle
  double coverage = 0;          ///< eta_c after this cycle's fusion, in [0, 1]
  double uncertainty = 0;       ///< sum over cells of u = exp(-K_q |Q|) after fusion
  std::int64_t uploads_ok = 0;  ///< UAVs with mu = 1 in this cycle
  double reward = 0;            ///< the search reward of this cycle (drop in uncertainty)
};

/// One UAV in one search cycle (trace level cycles and up): the `uav_cycles` table.
struct UavCycleRow {
  std::int64_t episode = 0;
  std::int64_t cycle = 1;  ///< from 1
  std::int64_t uav = 0;
  std::int64_t x = 0;  ///< cell the UAV sensed from in this cycle
  std::int64_t y = 0;
  std::int64_t heading = -1;  ///< action chosen at the end of the cycle: 0..7, 8 hover; -1 NULL
  bool mu = false;            ///< upload succeeded (paper Eq. 26)
  double data_bits = 0;       ///< R_i(t), bits delivered in the upload window
  double r_max_bits = 0;      ///< R_max,i(t), N_c x the interference-free rate x slot length
};

/// One target of an episode's layout (trace level cycles and up).
struct TargetRow {
  std::int64_t episode = 0;
  std::int64_t target = 0;
  std::int64_t x = 0;
  std::int64_t y = 0;
  std::optional<bool>
      found{};  ///< at the end: true declared present, false cleared, unset unresolved
};

/// Which map a `tpm` row belongs to.
enum class TpmStage { kInitial, kFinal };
/// "initial" or "final".
std::string_view tpm_stage_name(TpmStage stage);

/// One cell of the initial or final GTPM (trace level cycles and up).
struct TpmCellRow {
  std::int64_t episode = 0;
  TpmStage stage = TpmStage::kInitial;
  std::int64_t x = 0;
  std::int64_t y = 0;
  double p = 0;  ///< probability of a target, in [0, 1]
};

/// One cell of the GTPM whose probability changed in one search cycle (trace level cycles and
/// up): the map after cycle k is the initial map with every change of cycles 1..k applied.
struct TpmChangeRow {
  std::int64_t episode = 0;
  std::int64_t cycle = 1;  ///< from 1
  std::int64_t x = 0;
  std::int64_t y = 0;
  double p = 0;  ///< probability of a target after this cycle's fusion, in [0, 1]
};

/// One UAV in one spectrum slot (trace level full).
struct SlotRow {
  std::int64_t episode = 0;
  std::int64_t cycle = 1;  ///< from 1; the cycle whose upload window holds the slot
  std::int64_t slot = 0;   ///< from 0 within the window
  std::int64_t uav = 0;
  std::int64_t channel = 0;
  double time_s = 0;    ///< simulated start of the slot
  double sinr_db = 0;   ///< (piecewise slots: the SINR of the longest sub-interval)
  double rate_bps = 0;  ///< (piecewise slots: the length-weighted rate)
  bool jammed = false;
  bool collided = false;
  bool switched = false;  ///< channel differs from the previous slot's
};

/// One jammer on one channel during one slot (trace level full). A jammer that hops inside
/// the slot gives two rows, each with the fraction of the slot it spent there.
struct JammerSlotRow {
  std::int64_t episode = 0;
  std::int64_t cycle = 1;
  std::int64_t slot = 0;
  std::int64_t jammer = 0;
  std::int64_t channel = 0;
  double overlap = 1;  ///< fraction of the slot, in (0, 1]
};

/// One executed kernel event (trace level full); see EventRecorder.
struct EventRow {
  std::int64_t episode = 0;
  std::uint64_t seq = 0;  ///< the kernel's sequence number (unique within an episode)
  std::int64_t time_ns = 0;
  std::int64_t type = 0;  ///< the kernel's event type id; names in event_types
  std::int64_t priority = 0;
};

/// One training episode of one algorithm on one task (any trace level): the learning curves.
struct TrainEpisodeRow {
  std::string task{};  ///< "spectrum", "search", "joint"
  std::string algo{};  ///< "mappo", "ippo", "qmix", "iql"
  std::int64_t episode = 0;
  double reward = 0;       ///< the episode's return (summed over steps, mean over agents)
  std::int64_t steps = 0;  ///< decisions in the episode (slots or cycles)
  double wall_s = -1;      ///< < 0: NULL
  std::optional<double> genie_fraction{};  ///< spectrum: sum rate / genie sum rate
  std::optional<std::int64_t> cycles{};    ///< search: cycles run
  std::optional<double> coverage{};        ///< search: final coverage
  std::optional<double> policy_loss{};
  std::optional<double> value_loss{};
  std::optional<double> entropy{};
  /// MAPPO/IPPO: the episode ended in an imitation rollout (policy_loss is then the
  /// cross-entropy of the teacher's headings); NULL for QMIX/IQL.
  std::optional<bool> imitation{};
  /// MAPPO/IPPO with learning.imitation_anchor, after the imitation: the latest update's mean
  /// cross-entropy of the anchor's labels; NULL otherwise.
  std::optional<double> anchor_loss{};
};

/// Sees every row a RunWriter keeps, as it is added (rows above the trace level are not
/// shown): a live view of a run before its commit. Called on the thread adding the rows; the
/// default implementations ignore the row.
class RowObserver {
 public:
  virtual ~RowObserver() = default;
  virtual void on_episode(const EpisodeRow& /*row*/) {}
  virtual void on_cycle(const CycleRow& /*row*/) {}
  virtual void on_uav_cycle(const UavCycleRow& /*row*/) {}
  virtual void on_target(const TargetRow& /*row*/) {}
  virtual void on_tpm_cell(const TpmCellRow& /*row*/) {}
  virtual void on_tpm_change(const TpmChangeRow& /*row*/) {}
  virtual void on_slot(const SlotRow& /*row*/) {}
  virtual void on_jammer_slot(const JammerSlotRow& /*row*/) {}
};

}  // namespace cosearch::analysis
