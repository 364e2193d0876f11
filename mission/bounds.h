#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "mission/grid.h"
#include "mission/sensor.h"
#include "mission/tpm.h"

namespace cosearch::mission {

/// Lower bounds on the search cycles needed to resolve every cell of an initial map from given
/// start cells (MODEL §6), so results can be reported as a fraction of what is possible. All
/// assume ideal readings (every reading agrees with the truth: a target needs its detections,
/// an empty cell its misses) and ignore the turn limit; "cycles" count sensing cycles.
struct CompletionBounds {
  /// Readings the unresolved cells need / readings all footprints give per cycle, rounded up.
  int look_count = 0;
  /// Looks the target cells need / (UAVs x most target cells one footprint can hold): every
  /// target centre needs its confirming looks (3 from the prior p = 0.159), at most one per
  /// footprint per cycle at the default separation; 45 / 3 = 15 cycles for the paper.
  int confirmation = 0;
  /// The latest cell: earliest cycle any UAV can see it + ceil(looks / UAVs).
  int reach = 0;
  /// The minimum-makespan team tour over the unresolved targets (dynamic programming over
  /// subsets, exact for its model): each target is watched by one UAV for the cycles its
  /// looks need, one target per UAV per cycle, flights at one cell per cycle between
  /// footprints (Chebyshev). Empty when there are more than 16 such targets.
  std::optional<int> tour;

  /// The largest of the bounds.
  int best() const;
};

/// A minimum-makespan team tour of the model of CompletionBounds::tour: UAV u (at starts[u])
/// watches nodes routes[u][0], routes[u][1], ... in that order, node j for need[j] cycles.
struct TeamTour {
  int makespan = 0;                      ///< cycles until the last watch ends
  std::vector<std::vector<int>> routes;  ///< per UAV, indices into the nodes
};

/// Plans the team tour exactly; at most 16 nodes. Dynamic programming over subsets of nodes:
/// one table of the best orders from each node, which no UAV's start enters (O(2^n n^2)),
/// each UAV's cost of every subset from it (O(2^n n) per UAV), the split among the UAVs
/// (O(3^n) per UAV), and each UAV's order over its own share. The planner keeps its tables between
/// calls, so that repeated planning allocates nothing once it has seen its largest instance.
class TeamTourPlanner {
 public:
  static constexpr int kMaxNodes = 16;
  /// `skip_ruled_out = false` searches every split of the stage before the last UAV's instead
  /// of skipping those a feasible split's makespan rules out; the plan is the same either way
  /// (the tests check it), only slower.
  explicit TeamTourPlanner(bool skip_ruled_out = true) : skip_{skip_ruled_out} {}
  /// Throws std::invalid_argument for more than kMaxNodes nodes or need.size() != nodes.size().
  const TeamTour& plan(std::span<const Cell> nodes, std::span<const int> need,
                       std::span<const Cell> starts, int reach);

 private:
  static constexpr int kFar = 1 << 28;       // no order: larger than any makespan, 2 kFar < INT_MAX
  static constexpr long kFarSum = 1L << 50;  // a skipped split's sum of costs
  int feasible_makespan(int n, std::size_t uavs, std::size_t states);
  void order_share(std::uint32_t mine, std::span<const Cell> nodes, std::span<const int> need,
                   Cell start, int reach, std::vector<int>& route);

  bool skip_;
  TeamTour tour_;
  std::vector<int> hop_;              // [j][k], kMaxNodes wide: cycles from watching j to k
  std::vector<int> from_;             // [S][j], kMaxNodes wide: the best order of S from j
  std::vector<int> first_;            // [j]: a UAV's first look at j
  std::vector<int> cost_;             // [u][S]: UAV u's makespan for S
  std::vector<int> best_, next_;      // [S]: the best split of S among UAVs 0..u
  std::vector<long> sum_, next_sum_;  // [S]: the sum of the UAVs' costs in that split
  std::vector<std::uint32_t> share_;  // [u][S]: UAV u's part of S in that split
  std::vector<std::uint32_t> sets_;   // [u]: UAV u's set in the feasible split
  std::vector<int> ids_;              // the nodes of the share being ordered
  std::vector<int> f_;                // [S][j] over the share: earliest end of the last watch
  std::vector<std::int16_t> parent_;  // [S][j] over the share: the node watched before j
};

/// The bounds for `initial` with ground truth `truth` and the team at `starts`.
CompletionBounds completion_bounds(const Tpm& initial, const TargetLayout& truth,
                                   std::span<const Cell> starts, const Footprint& footprint,
                                   const TpmModel& model);

/// Readings cell Q `q` needs to resolve under ideal readings (detections for a target,
/// misses otherwise); 0 when it is already resolved.
int looks_needed(double q, bool target, const TpmModel& model);

}  // namespace cosearch::mission
