#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "analysis/rows.h"
#include "analysis/run_writer.h"
#include "des/kernel.h"
#include "des/random.h"
#include "mission/bounds.h"
#include "mission/search_mission.h"
#include "mission/upload_link.h"
#include "radio/channel_policy.h"
#include "radio/slot_engine.h"
#include "scenarios/config/scenario.h"

namespace cosearch::scenarios {

/// The mission's upload window T2 run by the radio: N_c spectrum slots on the same kernel,
/// mu_i from the window's R_i >= tau_0 R_max,i (MODEL §3, Eq. 26).
class RadioUploadLink final : public mission::UploadLink {
 public:
  /// UAVs fly at `altitude_m` over the centres of cells of side `cell_m`.
  RadioUploadLink(radio::SlotEngine& slots, double cell_m, double altitude_m);
  void begin_upload(std::uint64_t cycle, std::span<const mission::UavState> uavs,
                    des::Time start) override;
  std::span<const std::uint8_t> mu() const override { return mu_; }

  /// The window of the last upload (valid after its last slot).
  const radio::WindowResult& last_window() const { return slots_.last_window(); }
  /// The search cycle whose window is running or ran last (from 0).
  std::uint64_t cycle() const { return cycle_; }
  /// Slots run in the current window so far.
  int slot_in_window() const { return slot_in_window_; }
  void count_slot() { ++slot_in_window_; }

 private:
  static void on_window(void* ctx, const radio::WindowResult& w);

  radio::SlotEngine& slots_;
  double cell_m_, altitude_m_;
  std::vector<radio::UavPosition> pos_;
  std::vector<std::uint8_t> mu_;
  std::uint64_t cycle_ = 0;
  int slot_in_window_ = 0;
};

/// What one episode produced, for the summary table and the episodes row.
struct EpisodeStats {
  mission::EpisodeSummary search;
  std::uint64_t slots = 0;
  double sum_rate_bps_total = 0;  ///< sum over slots of the UAVs' summed rate
  double genie_rate_bps_total = 0;
  std::uint64_t uav_cycles = 0, uploads_ok = 0;
  std::uint64_t switches = 0, jammed = 0, collided = 0;
  double total_reward = 0;
  /// The episode's lower bounds on its cycles, when the world computes them (set_bounds).
  std::optional<mission::CompletionBounds> bounds;
  double mean_sum_rate_bps() const { return slots ? sum_rate_bps_total / double(slots) : 0; }
  double genie_fraction() const {
    return genie_rate_bps_total > 0 ? sum_rate_bps_total / genie_rate_bps_total : 0;
  }
  double upload_success() const { return uav_cycles ? double(uploads_ok) / double(uav_cycles) : 0; }
};

/// The co-simulation, assembled from a scenario: one kernel; the radio's slot engine with its
/// jammers; the mission's search cycle; the channel and search policies chosen by name; and,
/// when a RunWriter is given, a recorder that stores what the trace level asks for. This is
/// the composition root: the only place that knows every concrete type.
class World {
 public:
  /// `spectrum` and `search` name the policies ("perfect" for spectrum: every upload succeeds
  /// and no radio slot runs). Throws InputError for unknown names.
  World(const Scenario& scenario, const std::string& spectrum, const std::string& search);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Runs episode `episode` (its layout and streams come from the scenario seed and the
  /// episode index, so episode k is the same whichever episodes ran before) and records it
  /// into `writer` when given. Returns false if `stop` was raised mid-way (nothing recorded).
  bool run_episode(std::int64_t episode, analysis::RunWriter* writer, EpisodeStats& out,
                   const std::atomic<bool>* stop = nullptr);

  /// Also computes each episode's lower bounds (MODEL §6: look count, confirmation, reach and
  /// the exact team tour) from its initial map, layout and start cells, into
  /// EpisodeStats::bounds and the `episode_bounds` table. Off by default: the tour's dynamic
  /// programme costs tens of ms for 15 targets, more than a greedy episode.
  void set_bounds(bool on) { bounds_ = on; }

  des::Kernel& kernel() { return kernel_; }
  mission::SearchMission& mission() { return *mission_; }
  radio::SlotEngine* slots() { return slots_.get(); }
  const Scenario& scenario() const { return scenario_; }
  bool perfect_spectrum() const { return perfect_; }
  /// A fingerprint of every event executed so far (time and type, in order; OMNeT++'s run
  /// fingerprint): equal for equal traces, different as soon as one event differs.
  std::uint64_t fingerprint() const { return fingerprint_; }
  /// The seeds of episode `e`: des::episode_seeds(run.seed, e), the rule train and serve share.
  des::SeedTree episode_seeds(std::int64_t e) const;

 private:
  class Recorder;
  friend class Recorder;

  Scenario scenario_;
  bool perfect_;
  des::Kernel kernel_;
  std::unique_ptr<radio::SlotEngine> slots_;
  std::unique_ptr<radio::ChannelPolicy> channel_policy_;
  std::unique_ptr<mission::UploadLink> link_;
  RadioUploadLink* radio_link_ = nullptr;
  std::unique_ptr<mission::SearchPolicy> search_policy_;
  std::unique_ptr<mission::SearchMission> mission_;
  std::unique_ptr<Recorder> recorder_;
  std::uint64_t fingerprint_ = 0x6a09e667f3bcc908ULL;
  bool bounds_ = false;
};

/// RunInfo for a run of `scenario` (policies, sizes, revision) before any episode.
analysis::RunInfo make_run_info(const Scenario& scenario, const std::string& kind,
                                const std::string& spectrum, const std::string& search);

/// The build's `git describe --dirty`, taken at build time (cmake/GitRevision.cmake).
std::string git_revision();

}  // namespace cosearch::scenarios
