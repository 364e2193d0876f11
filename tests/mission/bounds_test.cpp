#include "mission/bounds.h"

#include <gtest/gtest.h>

#include "mission/search_mission.h"

namespace cosearch::mission {
namespace {

const TpmModel kModel = make_tpm_model(SensorConfig{}, TpmConfig{});

TEST(LooksNeeded, TargetCentreThreeDetectionsNeighbourOneMiss) {
  // Centre 1/(2 pi): Q = 1.665 -> -0.533 -> -2.730 -> -4.927: three detections.
  EXPECT_EQ(looks_needed(log_odds_from_probability(0.159155), true, kModel), 3);
  // Edge neighbour e^-0.5 / 2pi = 0.0965: Q = 2.236 + 2.197 = 4.434 >= 2.944: one miss.
  EXPECT_EQ(looks_needed(log_odds_from_probability(0.0965), false, kModel), 1);
  EXPECT_EQ(looks_needed(0.0, false, kModel), 2);
  EXPECT_EQ(looks_needed(kModel.q_absent, false, kModel), 0);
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
      completion_bounds(map, layout, starts, make_footprint(300, 200), kModel);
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
  EXPECT_EQ(*completion_bounds(map, layout, one, fp, kModel).tour, 13);
  const std::vector<Cell> far = {{0, 24}};  // first look at (12,11): 12 - 1 = 11; then 6 - 2 = 4
  // (0,24) -> (12,11): Chebyshev 13, first look 12, watch 12..14; -> (12,5): first look
  // 14 + 4 = 18, watch 18..20: 21 cycles.
  EXPECT_EQ(*completion_bounds(map, layout, far, fp, kModel).tour, 21);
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

}  // namespace
}  // namespace cosearch::mission
