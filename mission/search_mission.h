#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "des/kernel.h"
#include "des/random.h"
#include "mission/config.h"
#include "mission/fusion.h"
#include "mission/grid.h"
#include "mission/policy.h"
#include "mission/sensor.h"
#include "mission/tpm.h"
#include "mission/upload_link.h"

namespace cosearch::mission {

/// What one search cycle did, emitted after its broadcast (T4). The spans point into the
/// mission and stay valid until its next decision.
struct CycleResult {
  std::uint64_t cycle = 0;
  des::Time time;                  ///< the broadcast instant
  double coverage = 0.0;           ///< eta_c of the GTPM after fusion (paper Eq. 19)
  double total_uncertainty = 0.0;  ///< sum of u over the GTPM after fusion
  double uncertainty_drop = 0.0;   ///< shared reward r(t) = sum u(t) - sum u(t+1) (MODEL §5)
  int resolved_cells = 0;
  int newly_resolved = 0;            ///< cells of the GTPM resolved by this fusion
  int cells_changed = 0;             ///< GTPM cells whose Q changed in this fusion
  int targets_found = 0;             ///< target cells resolved present
  int targets_wrongly_cleared = 0;   ///< target cells resolved absent
  int false_alarms = 0;              ///< empty cells resolved present
  std::span<const std::uint8_t> mu;  ///< upload outcome per UAV
  std::span<const UavState> uavs;    ///< where each UAV sensed, with its last heading
  bool terminated = false;           ///< every cell resolved: the episode is over
  bool truncated = false;            ///< cycle limit reached first
};

/// The whole episode.
struct EpisodeSummary {
  std::optional<std::uint64_t> cycles_to_completion;  ///< sensing cycles until all resolved
  std::uint64_t cycles = 0;                           ///< cycles run
  double initial_coverage = 0.0;
  double final_coverage = 0.0;
  int targets = 0;
  int targets_found = 0;
  int targets_wrongly_cleared = 0;
  int false_alarms = 0;
  bool truncated = false;
};

/// Sees every cycle's result (a recorder, a progress line). Must not drive the mission.
class CycleObserver {
 public:
  virtual ~CycleObserver() = default;
  virtual void on_cycle(const CycleResult& result, const SearchView& view) = 0;
};

/// The search half of the co-simulation as handlers on a des kernel (MODEL §2, §3). Each cycle
/// t starting at t0 = episode start + t T_S runs, at t0 + the timing offsets:
///   T1 sense: every UAV reads its footprint and updates its LTPM;
///   T2 upload: UploadLink::begin_upload (the assembly's radio slots run here);
///   T3 fuse: GTPM += sum mu_i dQ_i with mu from UploadLink::mu();
///   T4 broadcast: every LTPM := GTPM; the CycleResult goes out; the episode may end;
///   decide: SearchPolicy::choose, then every UAV moves one cell (or hovers).
/// Exactly one mission event is pending at any time. T3 runs at des::kLowestPriority, after
/// any other event of the same instant (a radio slot ending exactly at the fuse offset).
/// Nothing allocates per cycle.
///
/// Running an episode: `start_episode(seeds); auto s = run_episode();`
/// Stepping with external actions (an RL adapter with an ExternalSearchPolicy):
///   start_episode(seeds); run_cycle();          // cycle 0 sensed; observe view()
///   while (!done()) { ext.set_actions(a); run_cycle(); /* reward = last_result() */ }
class SearchMission {
 public:
  /// Registers the handlers on `kernel`. Throws InputError when `cfg` is invalid (the
  /// assembly should first run validate(cfg, upload_window_s) to report every problem).
  /// `link` and `policy` must outlive the mission.
  SearchMission(des::Kernel& kernel, MissionConfig cfg, UploadLink& link, SearchPolicy& policy);
  SearchMission(const SearchMission&) = delete;
  SearchMission& operator=(const SearchMission&) = delete;

  /// Starts an episode at kernel.now() with a new target layout from `seeds` (streams
  /// "mission.targets", "mission.prior_error", "mission.sensor/uav=i"), or with the layout of
  /// SeedTree(tpm.layout_seed) when that is set. Cancels a running one.
  void start_episode(const des::SeedTree& seeds);
  /// The same with a given ground truth (tests, scenario files).
  void start_episode(const des::SeedTree& seeds, TargetLayout layout);

  /// Runs the kernel (every component's events, not only the mission's) up to the next
  /// decision instant: the pending decision, if any, and the next cycle's T1..T4. Returns
  /// false when the episode is over (the cycle that ended it has run).
  bool run_cycle();
  /// Runs cycles until the episode ends and returns its summary.
  EpisodeSummary run_episode();

  bool done() const { return done_; }
  EpisodeSummary summary() const;
  const CycleResult& last_result() const { return result_; }
  /// The decision view (valid until the next call on the mission).
  SearchView view() const;

  /// Replaces the policy (between episodes or between cycles).
  void set_policy(SearchPolicy& policy) { policy_ = &policy; }
  /// nullptr detaches.
  void set_cycle_observer(CycleObserver* observer) { observer_ = observer; }

  const MissionConfig& config() const { return cfg_; }
  const Grid& grid() const { return grid_; }
  const Footprint& footprint() const { return footprint_; }
  const TpmModel& model() const { return model_; }
  const TargetLayout& layout() const { return layout_; }
  const Tpm& gtpm() const { return gtpm_; }
  const Tpm& initial_map() const { return initial_; }
  std::span<const Tpm> ltpms() const { return ltpm_; }
  std::span<const UavState> uavs() const { return uavs_; }
  std::span<const ActionMask> masks() const { return masks_; }
  std::span<const Cell> start_cells() const { return starts_; }
  /// The next cycle to be sensed (= cycles sensed so far).
  std::uint64_t next_cycle() const { return next_cycle_; }
  /// Absolute time of stage `offset_s` of cycle `cycle` in this episode.
  des::Time stage_time(std::uint64_t cycle, des::Time offset) const;

 private:
  struct Stage {
    std::uint64_t cycle;
  };
  struct Sense : Stage {};
  struct Upload : Stage {};
  struct Fuse : Stage {};
  struct Broadcast : Stage {};
  struct Decide : Stage {};
  friend class des::Kernel;
  void operator()(const Sense& e);
  void operator()(const Upload& e);
  void operator()(const Fuse& e);
  void operator()(const Broadcast& e);
  void operator()(const Decide& e);
  void reset_maps();
  void mark_dirty(int cell);
  void update_masks();

  des::Kernel& kernel_;
  MissionConfig cfg_;
  UploadLink* link_;
  SearchPolicy* policy_;
  CycleObserver* observer_ = nullptr;

  Grid grid_;
  Footprint footprint_;
  TpmModel model_;
  std::vector<Cell> starts_;
  des::Time cycle_, t_sense_, t_upload_, t_fuse_, t_broadcast_, t_decide_;
  des::EventType<Sense> ev_sense_;
  des::EventType<Upload> ev_upload_;
  des::EventType<Fuse> ev_fuse_;
  des::EventType<Broadcast> ev_broadcast_;
  des::EventType<Decide> ev_decide_;
  des::EventId pending_;

  // Episode state.
  TargetLayout layout_;
  Tpm initial_;
  Tpm gtpm_;
  std::vector<Tpm> ltpm_;
  std::vector<PendingUpdates> pending_updates_;
  std::vector<des::Rng> sensor_rng_;
  std::vector<UavState> uavs_;
  std::vector<ActionMask> masks_;
  std::vector<Action> actions_;
  std::vector<std::uint8_t> mu_;
  std::vector<double> u_;        // uncertainty of every GTPM cell
  std::vector<int> unresolved_;  // unresolved GTPM cells, ascending
  void rebuild_unresolved();
  FusionWork fusion_;
  std::vector<int> dirty_;
  std::vector<std::uint64_t> dirty_mark_;
  std::uint64_t dirty_epoch_ = 0;
  std::vector<int> scratch_cells_;
  des::Time episode_start_;
  std::uint64_t next_cycle_ = 0;
  bool done_ = true;
  int resolved_ = 0;
  int false_alarms_ = 0;
  double total_u_ = 0.0;
  double initial_coverage_ = 0.0;
  CycleResult result_;
  EpisodeSummary summary_;
};

}  // namespace cosearch::mission
