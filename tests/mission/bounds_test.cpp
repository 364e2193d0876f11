#include "mission/bounds.h"

#include <algorithm>
#include <climits>
#include <numeric>
#include <stdexcept>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "mission/search_mission.h"

namespace cosearch::mission {
namespace {

const TpmModel default_model = make_tpm_model(SensorConfig{}, TpmConfig{});

TEST(LooksNeeded, TargetCentreThreeDetectionsNeighbourOneMiss) {
  // Centre 1/(2 pi): Q = 1.665 -> -0.533 -> -2.730 -> -4.927: three detections.
  EXPECT_EQ(looks_needed(log_odds_from_probability(0.159155), true, default_model), 3);
  // Edge neighbour e^-0.5 / 2pi = 0.0965: Q = 2.236 + 2.197 = 4.434 >= 2.944: one miss.
  EXPECT_EQ(looks_needed(log_odds_from_probability(0.0965), false, default_model), 1);
  EXPECT_EQ(looks_needed(0.0, false, default_model), 2);
  EXPECT_EQ(looks_needed(default_model.q_absent, false, default_model), 0);
}

TEST(CompletionBounds, OneTargetOneUavByHand) {
  // Target (12,12), one UAV at (12,0), 3 x 3 footprint. Blob: centre 3 looks + 8 neighbours
  // 1 each = 11 looks; look count ceil(11 / 9) = 2; confirmation 3 / 1 = 3. The centre is
  // first seen at cycle 12 - 1 = 11, so reach = 11 + 3 = 14 and the tour (watch cycles
  // 11, 12, 13) also ends after 14 cycles.
  const Grid g{25, 25};
  const std::vector<Cell> targets = {{12, 12}};
  const TargetLayout layout = make_layout(g, targets);
  des::Rng unused(0);
  const Tpm map = initial_tpm(g, prior_centres(layout, TpmConfig{}, unused), TpmConfig{});
  const std::vector<Cell> starts = {{12, 0}};
  const CompletionBounds b =
      completion_bounds(map, layout, starts, make_footprint(300, 200), default_model);
  EXPECT_EQ(b.look_count, 2);
  EXPECT_EQ(b.confirmation, 3);
  EXPECT_EQ(b.reach, 14);
  ASSERT_TRUE(b.tour.has_value());
  EXPECT_EQ(*b.tour, 14);
  EXPECT_EQ(b.best(), 14);
}

TEST(CompletionBounds, TwoTargetsInALineShareOneUavTour) {
  // Targets (12,5) and (12,11), UAV at (12,0): watch (12,5) at cycles 4..6, then move
  // 11 - 5 - 2 = 4 more cycles to first see (12,11) at cycle 10, watch 10..12: 13 cycles.
  // Two UAVs at (12,0) and (13,0) split them: the far one ends at 10 - 1 + 3 = 13 too
  // (first look at 11 - 1 = 10, watch 10..12).
  const Grid g{25, 25};
  const std::vector<Cell> targets = {{12, 5}, {12, 11}};
  const TargetLayout layout = make_layout(g, targets);
  des::Rng unused(0);
  const Tpm map = initial_tpm(g, prior_centres(layout, TpmConfig{}, unused), TpmConfig{});
  const Footprint fp = make_footprint(300, 200);
  const std::vector<Cell> one = {{12, 0}};
  EXPECT_EQ(*completion_bounds(map, layout, one, fp, default_model).tour, 13);
  const std::vector<Cell> far = {{0, 24}};  // first look at (12,11): 12 - 1 = 11; then 6 - 2 = 4
  // (0,24) -> (12,11): Chebyshev 13, first look 12, watch 12..14; -> (12,5): first look
  // 14 + 4 = 18, watch 18..20: 21 cycles.
  EXPECT_EQ(*completion_bounds(map, layout, far, fp, default_model).tour, 21);
}

TEST(CompletionBounds, PaperMapConfirmationFloorIs15) {
  // 15 targets x 3 confirming looks / (3 UAVs x 1 target per footprint) = 15 (MODEL §6);
  // 135 cells: 45 + 120 looks / 27 per cycle = 6.1 -> 7.
  des::Kernel kernel;
  PerfectUploadLink link;
  auto policy = make_search_policy("greedy");
  SearchMission m(kernel, MissionConfig{}, link, *policy);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    m.start_episode(des::SeedTree{seed});
    const CompletionBounds b =
        completion_bounds(m.initial_map(), m.layout(), m.start_cells(), m.footprint(), m.model());
    EXPECT_EQ(b.confirmation, 15);
    if (count_pinwheels(m.layout()) == 0) {
      EXPECT_EQ(b.look_count, 7);
    }
    ASSERT_TRUE(b.tour.has_value());
    EXPECT_GE(*b.tour, 15);
    EXPECT_LE(*b.tour, 40);
    const EpisodeSummary s = m.run_episode();
    if (s.targets_wrongly_cleared == 0) {
      EXPECT_GE(s.cycles, static_cast<std::uint64_t>(b.confirmation));
    }
  }
}

// Each UAV's cycles until its last watch ends (0 with no nodes) when it walks its route of
// `routes` under the tour model step by step (the reference for the planner's dynamic
// programme).
std::vector<int> walk_costs(std::span<const Cell> nodes, std::span<const int> need,
                            std::span<const Cell> starts, int reach,
                            const std::vector<std::vector<int>>& routes) {
  std::vector<int> costs;
  for (std::size_t u = 0; u < routes.size(); ++u) {
    int end = -1;  // last watch cycle
    Cell at = starts[u];
    bool first = true;
    for (int j : routes[u]) {
      const Cell c = nodes[static_cast<std::size_t>(j)];
      const int look = first ? std::max(0, chebyshev(at, c) - reach)
                             : end + std::max(1, chebyshev(at, c) - 2 * reach);
      end = look + need[static_cast<std::size_t>(j)] - 1;
      at = c;
      first = false;
    }
    costs.push_back(end + 1);
  }
  return costs;
}

// Over every assignment of nodes to UAVs and every order (brute force): the best makespan,
// and among the assignments that reach it the least sum of the UAVs' cycles.
std::pair<int, long> brute_force(std::span<const Cell> nodes, std::span<const int> need,
                                 std::span<const Cell> starts, int reach) {
  const int n = static_cast<int>(nodes.size());
  const int u = static_cast<int>(starts.size());
  std::pair<int, long> best{INT_MAX, 0};
  std::vector<int> owner(static_cast<std::size_t>(n), 0);
  for (;;) {
    // Best order per UAV for this assignment: all permutations of its nodes.
    int worst = 0;
    long sum = 0;
    for (int k = 0; k < u; ++k) {
      std::vector<int> mine;
      for (int j = 0; j < n; ++j) {
        if (owner[static_cast<std::size_t>(j)] == k) mine.push_back(j);
      }
      int b = INT_MAX;
      do {
        std::vector<std::vector<int>> one(starts.size());
        one[static_cast<std::size_t>(k)] = mine;
        b = std::min(b, walk_costs(nodes, need, starts, reach, one)[static_cast<std::size_t>(k)]);
      } while (std::next_permutation(mine.begin(), mine.end()));
      worst = std::max(worst, b);
      sum += b;
    }
    best = std::min(best, std::pair<int, long>{worst, sum});
    int j = 0;  // next assignment (base-u counter)
    while (j < n && ++owner[static_cast<std::size_t>(j)] == u)
      owner[static_cast<std::size_t>(j++)] = 0;
    if (j == n) break;
  }
  return best;
}

// A random instance on the paper's grid: n nodes with needs of 1-3 looks and `uavs` starts,
// on row 0 or, with `starts_anywhere`, on any cell.
struct Instance {
  std::vector<Cell> nodes, starts;
  std::vector<int> need;
};
Instance random_instance(des::Rng& rng, int n, int uavs, bool starts_anywhere) {
  Instance in;
  for (int j = 0; j < n; ++j) {
    in.nodes.push_back(
        {static_cast<int>(rng.uniform_int(25)), static_cast<int>(rng.uniform_int(25))});
    in.need.push_back(1 + static_cast<int>(rng.uniform_int(3)));
  }
  for (int k = 0; k < uavs; ++k) {
    const int x = static_cast<int>(rng.uniform_int(25));
    in.starts.push_back({x, starts_anywhere ? static_cast<int>(rng.uniform_int(25)) : 0});
  }
  return in;
}

TEST(TeamTourPlanner, RoutesAchieveTheExactMakespanOfBruteForce) {
  // Random instances of up to 7 nodes and 2 to 4 UAVs on the paper's grid: the planner's
  // routes visit every node once, walk to its makespan, and no assignment and order does
  // better; the tie-break among splits of that makespan, the smaller sum of the UAVs' cycles
  // UAV by UAV, can leave a sum above the least one.
  des::Rng rng(17);
  TeamTourPlanner planner;
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 1 + static_cast<int>(rng.uniform_int(7));
    const int uavs = 2 + static_cast<int>(rng.uniform_int(3));
    const auto [nodes, starts, need] = random_instance(rng, n, uavs, false);
    const TeamTour& t = planner.plan(nodes, need, starts, 1);
    ASSERT_EQ(t.routes.size(), starts.size());
    std::vector<int> seen(static_cast<std::size_t>(n), 0);
    for (const auto& r : t.routes) {
      for (int j : r) ++seen[static_cast<std::size_t>(j)];
    }
    EXPECT_EQ(seen, std::vector<int>(static_cast<std::size_t>(n), 1)) << trial;
    const std::vector<int> costs = walk_costs(nodes, need, starts, 1, t.routes);
    EXPECT_EQ(*std::max_element(costs.begin(), costs.end()), t.makespan) << trial;
    const auto [makespan, sum] = brute_force(nodes, need, starts, 1);
    EXPECT_EQ(t.makespan, makespan) << trial;
    EXPECT_GE(std::accumulate(costs.begin(), costs.end(), 0L), sum) << trial;
  }
}

TEST(TeamTourPlanner, SkippingRuledOutSplitsPlansTheSameTours) {
  // Random instances of up to 16 nodes (the largest the tour policy plans) and 3 or 4 UAVs:
  // the split that skips what a feasible makespan rules out gives the same routes, tie-breaks
  // included, as the split that searches everything.
  des::Rng rng(29);
  TeamTourPlanner fast, full(/*skip_ruled_out=*/false);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + static_cast<int>(rng.uniform_int(TeamTourPlanner::kMaxNodes));
    const int uavs = 3 + static_cast<int>(rng.uniform_int(2));
    const auto [nodes, starts, need] = random_instance(rng, n, uavs, true);
    const TeamTour& a = fast.plan(nodes, need, starts, 1);
    const TeamTour& b = full.plan(nodes, need, starts, 1);
    EXPECT_EQ(a.makespan, b.makespan) << trial;
    EXPECT_EQ(a.routes, b.routes) << trial;
  }
}

TEST(TeamTourPlanner, TwoTargetsByHand) {
  // TwoTargetsInALineShareOneUavTour's instance: one UAV at (12,0) watches (12,5) first
  // (cycles 4..6), then (12,11) (10..12): makespan 13. From (0,24) the order flips: 21.
  TeamTourPlanner planner;
  const std::vector<Cell> nodes = {{12, 5}, {12, 11}};
  const std::vector<int> need = {3, 3};
  const std::vector<Cell> south = {{12, 0}};
  const TeamTour& a = planner.plan(nodes, need, south, 1);
  EXPECT_EQ(a.makespan, 13);
  EXPECT_EQ(a.routes[0], (std::vector<int>{0, 1}));
  const std::vector<Cell> north_west = {{0, 24}};
  const TeamTour& b = planner.plan(nodes, need, north_west, 1);
  EXPECT_EQ(b.makespan, 21);
  EXPECT_EQ(b.routes[0], (std::vector<int>{1, 0}));
  // A second UAV at (12,24) first sees (12,11) at 13 - 1 = 12 and would end at 15: the UAV
  // from the south still does both in 13, and the second stays idle.
  const std::vector<Cell> both = {{12, 0}, {12, 24}};
  const TeamTour& c = planner.plan(nodes, need, both, 1);
  EXPECT_EQ(c.makespan, 13);
  EXPECT_EQ(c.routes[0], (std::vector<int>{0, 1}));
  EXPECT_TRUE(c.routes[1].empty());
  // At (12,16) it sees (12,11) at 5 - 1 = 4, ending at 7 like the first UAV's (12,5): a split.
  const std::vector<Cell> split = {{12, 0}, {12, 16}};
  const TeamTour& d = planner.plan(nodes, need, split, 1);
  EXPECT_EQ(d.makespan, 7);
  EXPECT_EQ(d.routes[0], (std::vector<int>{0}));
  EXPECT_EQ(d.routes[1], (std::vector<int>{1}));
  EXPECT_THROW(planner.plan(std::vector<Cell>(17, Cell{0, 0}), std::vector<int>(17, 1), south, 1),
               std::invalid_argument);
}

}  // namespace
}  // namespace cosearch::mission
