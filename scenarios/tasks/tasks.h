#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "des/kernel.h"
#include "learning/task.h"
#include "learning/trainer.h"
#include "mission/policy.h"
#include "mission/search_mission.h"
#include "mission/upload_link.h"
#include "radio/channel_policy.h"
#include "radio/slot_engine.h"
#include "scenarios/config/scenario.h"

/// The learning tasks of MODEL §5 as learning::Task adapters over the same co-simulation
/// components that `cosearch run` uses (the kernel, the radio slot engine, the search mission).
namespace cosearch::scenarios {

/// A channel policy whose choices are set from outside (the RL step).
class ExternalChannelPolicy final : public radio::ChannelPolicy {
 public:
  void set(std::span<const int> channels) { channels_.assign(channels.begin(), channels.end()); }
  void choose(const radio::SlotContext& ctx, std::span<int> out) override;
  std::string_view name() const override { return "external"; }

 private:
  std::vector<int> channels_;
};

/// Spectrum collaboration (problem P2): one agent per UAV, one decision per slot.
/// Observation: the RSSI of all M channels the UAV saw in the previous slot, (dBm + 100) / 100.
/// State: every agent's observation, concatenated (paper Eq. 39). Action: a channel.
/// Reward r_i = (1 - varsigma_i) R_i / R_free,i: the slot's rate as a fraction of the UAV's
/// interference-free rate, less the switch penalty when it changed channel.
/// Episode: `slots` upload slots (MODEL §5: 1000) with UAV positions drawn uniformly over the area
/// at reset and held, jammer phases drawn per episode; the first observation is the RSSI of a
/// slot in which no UAV transmitted. With learning.spectrum_windows (the default) the slots
/// come in the co-simulation's windows: every N_c slots the next window opens one search cycle
/// (timing.cycle_s) after the last, the jammers running on in between, and with
/// radio.sensing_slot each window starts with a listen-only slot whose RSSI is the next
/// observation. Episodes are truncated, never terminated.
class SpectrumTask final : public learning::Task {
 public:
  SpectrumTask(const Scenario& scenario, int slots);
  learning::TaskSpec spec() const override;
  void reset(std::uint64_t seed) override;
  learning::StepOutcome step(std::span<const int> actions, std::span<float> rewards) override;
  void observation(int agent, std::span<float> out) const override;
  void action_mask(int agent, std::span<std::uint8_t> out) const override;
  void state(std::span<float> out) const override;
  void episode_metrics(std::vector<learning::Metric>& out) const override;

  radio::SlotEngine& engine() { return *engine_; }

 private:
  Scenario scenario_;
  int n_, m_, slots_;
  std::unique_ptr<des::Kernel> kernel_;
  std::unique_ptr<radio::SlotEngine> engine_;
  ExternalChannelPolicy policy_;
  std::vector<float> rssi_;  // N x M, normalised
  void set_rssi(const radio::SlotResult& r);
  void open_window();
  des::Time window_start_{};
  int slot_in_window_ = 0;
  int step_ = 0;
  double rate_sum_ = 0, free_sum_ = 0;
  std::uint64_t jammed_ = 0, collided_ = 0, switches_ = 0;
};

/// Search collaboration (problem P3): one agent per UAV, one decision per search cycle, with
/// perfect spectrum collaboration (the paper's training setting).
/// Observation (`learning.search_obs`), then the UAV's cell (x / N_x, y / N_y) and its last
/// heading one-hot (8):
/// - map: the UAV's LTPM as a map of p (N_y x N_x x 1), the paper's o_i;
/// - ego: the same LTPM seen from the UAV (N_y x N_x x 2): channel 0 the work left in the cell
///   at offset (col - N_x/2, row - N_y/2) from the UAV (0 once resolved, 0.5 + u/2 while
///   unresolved, u = exp(-k_q |Q|)), channel 1 the mean of the 2 x 2 block at twice that
///   offset, so the whole area is always in view; cells outside the area count 0 (MODEL §5.2);
/// - ego with `learning.search_teammates`: two more channels (N_y x N_x x 4), channel 2 = 1 at
///   the offset of each teammate's cell, channel 3 = a quarter per teammate in the 2 x 2 block
///   at twice the offset (the station broadcasts every UAV's cell with the fused map);
/// - with `learning.search_teammate_headings` as well: two more (N_y x N_x x 6), channels 4 and
///   5 the same marks at the cell each teammate reaches next if it keeps its last heading
///   (none where that cell is outside the area), so the view shows where the teammates go.
/// State: the GTPM, then every UAV's cell and last heading. The GTPM follows the observation:
/// - map: a map of p (N_y x N_x x 1), the paper's GTPM*;
/// - ego: every UAV's ego view of it, stacked (N_y x N_x x 2N; channels 2i, 2i + 1 are UAV i's),
///   so the critics see each UAV's surroundings as its actor does. Action: 8 headings and
/// hover under the MODEL §3 mask. Reward (shared): the drop in total uncertainty, scaled by
/// 1 / (number of UAVs x cells per footprint), minus `learning.search_time_cost` per cycle,
/// plus the potential-based term of `learning.search_shaping` when set.
/// Terminated when
/// every cell is resolved, truncated at the cycle limit.
/// What the search observation holds (`learning.search_obs`, `learning.search_teammates`).
struct SearchObsLayout {
  SearchObs kind = SearchObs::kEgo;
  bool teammates = false;  ///< ego only: channels 2, 3 mark the teammates' cells
  bool headings = false;   ///< with teammates: channels 4, 5 mark the cells they head into
  static SearchObsLayout of(const LearningConfig& c) {
    return {c.search_obs, c.search_teammates, c.search_teammate_headings};
  }
  bool operator==(const SearchObsLayout&) const = default;
};

class SearchTask final : public learning::Task {
 public:
  explicit SearchTask(const Scenario& scenario);
  learning::TaskSpec spec() const override;
  void reset(std::uint64_t seed) override;
  learning::StepOutcome step(std::span<const int> actions, std::span<float> rewards) override;
  void observation(int agent, std::span<float> out) const override;
  void action_mask(int agent, std::span<std::uint8_t> out) const override;
  void state(std::span<float> out) const override;
  void episode_metrics(std::vector<learning::Metric>& out) const override;
  /// The headings of `learning.imitation_teacher` (greedy, tour, rollout or oracle-tour) in the
  /// current decision view: the imitation teacher of `learning.imitation_episodes` (MODEL §5.2).
  bool reference_actions(std::span<int> out) override;
  /// The headings of `learning.anchor_teacher`, the anchor's labels; reference_actions() when
  /// that key is empty.
  bool anchor_actions(std::span<int> out) override;

  mission::SearchMission& mission() { return *mission_; }
  /// The observation of UAV `agent` of `uavs`, whose map is `ltpm` (as observation()); out
  /// holds observation_size(grid, layout) floats. Also what a learned search policy plays back.
  static void write_observation(const mission::Grid& grid, const mission::TpmModel& model,
                                const mission::Tpm& ltpm, std::span<const mission::UavState> uavs,
                                int agent, SearchObsLayout layout, std::span<float> out);
  static learning::MapShape observation_map(const mission::Grid& grid, SearchObsLayout layout);
  static int observation_size(const mission::Grid& grid, SearchObsLayout layout);
  static learning::MapShape state_map(const mission::Grid& grid, SearchObs obs, int uavs);
  /// The layout a map of `channels` channels was made with (1 map, 2 ego, 4 ego + teammates,
  /// 6 ego + teammates and their headings);
  /// nullopt for any other count.
  static std::optional<SearchObsLayout> layout_of(int channels);
  /// The shaping potential of `learning.search_shaping` = coef: -coef x the mean over `uavs`
  /// of the Chebyshev distance (cells) to the nearest unresolved cell of `gtpm`, over
  /// max(N_x, N_y); 0 when every cell is resolved.
  static double shaping_potential(const mission::Grid& grid, const mission::TpmModel& model,
                                  const mission::Tpm& gtpm, std::span<const mission::UavState> uavs,
                                  double coef);

 private:
  /// The discount the shaping assumes: PpoConfig's gamma.
  static constexpr double kShapingGamma = 0.99;
  double potential() const;  ///< shaping_potential() of the mission now (0 when off)
  /// `teacher`'s headings in the current decision view, into out.
  bool teach(mission::SearchPolicy& teacher, std::span<int> out);

  Scenario scenario_;
  double time_cost_, shaping_, reward_scale_;
  double potential_ = 0;
  des::Kernel kernel_;
  mission::PerfectUploadLink link_;
  mission::ExternalSearchPolicy policy_;
  std::unique_ptr<mission::SearchMission> mission_;
  std::vector<mission::Action> actions_;
  std::unique_ptr<mission::SearchPolicy> teacher_;  // learning.imitation_teacher
  std::unique_ptr<mission::SearchPolicy> anchor_teacher_;  // learning.anchor_teacher, if set
  std::vector<mission::Action> teacher_actions_;
};

/// The learner's configuration for `task` ("spectrum" or "search") under `algorithm`, from a
/// scenario's [learning] keys: the network shapes and learning rates of MODEL §1 and §5 and
/// every hyperparameter key (docs/QMIX.md); `episodes` is the run's length, which also sets
/// the epsilon anneal. The caller sets what the command line owns (environments, rollout
/// length, seed, threads, checkpoint). What `cosearch train` trains and `cosearch bench
/// learner` times.
learning::TrainerConfig trainer_config(const LearningConfig& lc, std::string_view task,
                                       learning::Algorithm algorithm, int episodes);

}  // namespace cosearch::scenarios
