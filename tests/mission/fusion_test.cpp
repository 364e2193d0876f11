#include "mission/fusion.h"

#include <array>

#include <gtest/gtest.h>

namespace cosearch::mission {
namespace {

const TpmModel kModel = make_tpm_model(SensorConfig{}, TpmConfig{});
const double kStep = 2.1972245773362196;  // ln 9

struct Fixture {
  Grid g{5, 5};
  Tpm gtpm{g, std::vector<double>(25, 0.0)};
  std::vector<PendingUpdates> pending;
  FusionWork work = make_fusion_work(g);
  Fixture() {
    for (int i = 0; i < 3; ++i) pending.push_back(make_pending_updates(g));
    // UAV 0 saw a detection at cell 0; UAV 1 misses at cells 0 and 1; UAV 2 a miss at 1.
    add_increment(pending[0], 0, -kStep);
    add_increment(pending[1], 0, +kStep);
    add_increment(pending[1], 1, +kStep);
    add_increment(pending[2], 1, +kStep);
  }
};

TEST(Fusion, OneFailedUploadIsLeftOut) {
  Fixture f;
  const std::array<std::uint8_t, 3> mu = {1, 0, 1};
  fuse_updates(f.gtpm, f.pending, mu, kModel, /*retain_unsent=*/false, f.work);
  // Cell 0: 0 + (-ln 9) from UAV 0 only; cell 1: 0 + ln 9 from UAV 2 only.
  EXPECT_NEAR(f.gtpm.q[0], -kStep, 1e-15);
  EXPECT_NEAR(f.gtpm.q[1], +kStep, 1e-15);
  EXPECT_EQ(f.work.cells.size(), 2u);
  // The paper's model: UAV 1's increments are lost.
  for (const auto& p : f.pending) EXPECT_TRUE(p.touched.empty());
}

TEST(Fusion, AllUploadsAddInLogOdds) {
  Fixture f;
  const std::array<std::uint8_t, 3> mu = {1, 1, 1};
  fuse_updates(f.gtpm, f.pending, mu, kModel, false, f.work);
  // Cell 0: -ln 9 + ln 9 = 0; cell 1: 2 ln 9 = 4.394 (resolved absent).
  EXPECT_NEAR(f.gtpm.q[0], 0.0, 1e-15);
  EXPECT_NEAR(f.gtpm.q[1], 2 * kStep, 1e-15);
  EXPECT_TRUE(resolved_absent(f.gtpm.q[1], kModel));
}

TEST(Fusion, RetainUnsentUpdatesLosesNothing) {
  Fixture f;
  const std::array<std::uint8_t, 3> fail_one = {1, 0, 1};
  fuse_updates(f.gtpm, f.pending, fail_one, kModel, /*retain_unsent=*/true, f.work);
  ASSERT_EQ(f.pending[1].touched.size(), 2u);  // kept on UAV 1
  const std::array<std::uint8_t, 3> all = {1, 1, 1};
  fuse_updates(f.gtpm, f.pending, all, kModel, true, f.work);
  // Everything delivered once: the same map as one fusion with mu = 1 for all.
  EXPECT_NEAR(f.gtpm.q[0], 0.0, 1e-15);
  EXPECT_NEAR(f.gtpm.q[1], 2 * kStep, 1e-15);
  for (const auto& p : f.pending) EXPECT_TRUE(p.touched.empty());
}

TEST(Fusion, ResolvedCellsStayFrozenAndTheClampHolds) {
  Fixture f;
  f.gtpm.q[1] = kModel.q_absent;  // a filler cell, exactly at eta_0
  f.gtpm.q[0] = 19.0;
  add_increment(f.pending[0], 0, 3 * kStep);
  const std::array<std::uint8_t, 3> all = {1, 1, 1};
  TpmModel unfrozen = kModel;
  unfrozen.freeze_resolved = false;
  Fixture g = f;
  fuse_updates(f.gtpm, f.pending, all, kModel, false, f.work);
  EXPECT_EQ(f.gtpm.q[1], kModel.q_absent);
  EXPECT_EQ(f.gtpm.q[0], 19.0);
  fuse_updates(g.gtpm, g.pending, all, unfrozen, false, g.work);
  EXPECT_NEAR(g.gtpm.q[1], kModel.q_absent + 2 * kStep, 1e-12);
  EXPECT_EQ(g.gtpm.q[0], 20.0);  // 19 + 3 ln 9 clamped to 20
}

TEST(Sense, FrozenCellsTakeNoIncrementButTheStreamAdvancesAlike) {
  const Grid g{5, 5};
  const TargetLayout truth = make_layout(g, std::vector<Cell>{{2, 2}});
  const Footprint fp = make_footprint(300.0, 200.0);
  Tpm a{g, std::vector<double>(25, 0.0)};
  Tpm b = a;
  b.q[static_cast<std::size_t>(g.index({1, 1}))] = 5.0;  // resolved absent: frozen
  PendingUpdates pa = make_pending_updates(g), pb = make_pending_updates(g);
  des::Rng ra(9), rb(9);
  std::array<int, 9> ca{}, cb{};
  UavState uav;
  uav.cell = {2, 2};
  EXPECT_EQ(sense(uav, truth, fp, SensorConfig{}, kModel, a, pa, ra, ca), 9);
  EXPECT_EQ(sense(uav, truth, fp, SensorConfig{}, kModel, b, pb, rb, cb), 8);
  EXPECT_EQ(ra.next_u64(), rb.next_u64());
  // Each increment is +-ln 9 and matches the LTPM change.
  for (int cell : pa.touched) {
    EXPECT_NEAR(std::fabs(pa.dq[static_cast<std::size_t>(cell)]), kStep, 1e-15);
    EXPECT_EQ(a.q[static_cast<std::size_t>(cell)], pa.dq[static_cast<std::size_t>(cell)]);
  }
}

TEST(Broadcast, CopiesTheListedCellsIntoEveryLtpm) {
  const Grid g{5, 5};
  Tpm gtpm{g, std::vector<double>(25, 1.0)};
  std::vector<Tpm> l(2, Tpm{g, std::vector<double>(25, 0.0)});
  const std::array<int, 2> cells = {3, 7};
  broadcast(gtpm, l, cells);
  EXPECT_EQ(l[1].q[3], 1.0);
  EXPECT_EQ(l[0].q[7], 1.0);
  EXPECT_EQ(l[0].q[4], 0.0);
}

}  // namespace
}  // namespace cosearch::mission
