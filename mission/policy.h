#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "mission/config.h"
#include "mission/grid.h"
#include "mission/sensor.h"
#include "mission/tpm.h"

namespace cosearch::mission {

/// What a search policy may look at when it decides (MODEL §5, search observation and state):
/// every UAV's LTPM, the GTPM, positions, last headings and action masks. All references stay
/// valid for the duration of one SearchPolicy call.
struct SearchView {
  const Grid& grid;
  const Footprint& footprint;
  const TpmModel& model;
  std::uint64_t cycle;             ///< the cycle just sensed and fused; the move leads to cycle+1
  std::span<const UavState> uavs;  ///< positions where cycle `cycle` sensed
  std::span<const ActionMask> masks;
  std::span<const Tpm> ltpm;  ///< one per UAV (after the broadcast: equal to the GTPM)
  const Tpm& gtpm;
  std::span<const double> uncertainty;  ///< u = exp(-k_q |Q|) of every GTPM cell, cached
  std::span<const int> unresolved;      ///< the GTPM's unresolved cells, ascending index
  /// The true target cells. No UAV could know them: only the `oracle-tour` reference reads
  /// them (MODEL §5.5), to measure how near the bound a policy that knew the layout would play.
  std::span<const Cell> truth = {};
};

/// Chooses every UAV's next action once per search cycle, after the broadcast (MODEL §2, T4).
/// Implementations must pick only actions their mask allows; the mission rejects others.
/// Classical policies live here; a learned policy, or an RL task adapter that sets actions
/// from outside, implements the same interface in scenarios.
class SearchPolicy {
 public:
  virtual ~SearchPolicy() = default;
  /// Called when an episode starts (cycle 0 not yet sensed), with the initial maps.
  virtual void begin_episode(const SearchView& /*view*/) {}
  /// Writes one action per UAV to `out` (out.size() == view.uavs.size()).
  virtual void choose(const SearchView& view, std::span<Action> out) = 0;
};

/// Replays actions set from outside (an RL task adapter): set_actions() before the decision
/// the mission is about to take. Throws std::logic_error when asked before actions were set.
class ExternalSearchPolicy final : public SearchPolicy {
 public:
  void set_actions(std::span<const Action> actions);
  void choose(const SearchView& view, std::span<Action> out) override;

 private:
  std::vector<Action> actions_;
  bool fresh_ = false;
};

/// The classical policies by name: "lawnmower", "spiral", "greedy", "tour", "rollout" or
/// "oracle-tour" (MODEL §5.5 references; "rollout" with `rollout`'s settings; "oracle-tour"
/// reads SearchView::truth). Throws InputError (key "search.policy") for any other name.
std::unique_ptr<SearchPolicy> make_search_policy(std::string_view name,
                                                 const RolloutSettings& rollout = {});

/// The multiagent rollout of greedy (MODEL §5.5): each UAV in turn takes the action whose
/// simulated continuation under greedy ends the search soonest on average.
/// Throws std::invalid_argument unless samples, horizon >= 1 and margin >= 0.
std::unique_ptr<SearchPolicy> make_rollout_policy(const RolloutSettings& settings);

/// The names make_search_policy knows.
std::span<const std::string_view> search_policy_names();

}  // namespace cosearch::mission
