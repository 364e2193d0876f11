#include "mission/sensor.h"

#include <algorithm>
#include <array>

#include <gtest/gtest.h>

namespace cosearch::mission {
namespace {

TEST(Footprint, DefaultIsTheThreeByThreeAroundTheUav) {
  // r_c / L = 300 / 200 = 1.5: dx^2 + dy^2 <= 2.25 keeps |dx|, |dy| <= 1 (corner: 2), drops
  // (2, 0) (4).
  const Footprint fp = make_footprint(300.0, 200.0);
  EXPECT_EQ(fp.offsets.size(), 9u);
  EXPECT_EQ(fp.reach, 1);
}

TEST(Footprint, IsDerivedFromRadiusAndCellSide) {
  // r/L = 2: dx^2 + dy^2 <= 4 gives the 3 x 3 block plus (+-2, 0), (0, +-2): 13 cells.
  EXPECT_EQ(make_footprint(400.0, 200.0).offsets.size(), 13u);
  EXPECT_EQ(make_footprint(400.0, 200.0).reach, 2);
  // r/L = 1: the cell and its four edge neighbours (a centre exactly on the circle counts).
  EXPECT_EQ(make_footprint(200.0, 200.0).offsets.size(), 5u);
  // r/L < 1: the UAV's own cell only.
  EXPECT_EQ(make_footprint(199.0, 200.0).offsets.size(), 1u);
}

TEST(Footprint, ClippedAtTheEdgesOfTheGrid) {
  const Grid g{25, 25};
  const Footprint fp = make_footprint(300.0, 200.0);
  std::array<int, 9> out{};
  // Corner (0,0): cells (0,0), (1,0), (0,1), (1,1) = indices 0, 1, 25, 26.
  ASSERT_EQ(observed_cells({0, 0}, fp, g, out), 4);
  EXPECT_EQ((std::array<int, 4>{out[0], out[1], out[2], out[3]}),
            (std::array<int, 4>{0, 1, 25, 26}));
  // South edge (12,0): x 11..13 on rows 0 and 1: 11, 12, 13, 36, 37, 38.
  ASSERT_EQ(observed_cells({12, 0}, fp, g, out), 6);
  EXPECT_EQ(out[0], 11);
  EXPECT_EQ(out[5], 38);
  // East edge (24,12): x 23..24 on rows 11..13.
  EXPECT_EQ(observed_cells({24, 12}, fp, g, out), 6);
  EXPECT_EQ(observed_cells({12, 12}, fp, g, out), 9);
}

TEST(Sensor, ReadingsFollowDetectionAndFalseAlarmRates) {
  const SensorConfig s{};
  des::Rng rng(42);
  int hits_target = 0, hits_empty = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    hits_target += draw_reading(true, s, rng);
    hits_empty += draw_reading(false, s, rng);
  }
  // Binomial standard error sqrt(0.09 / 1e5) = 0.00095: 5 sigma is 0.005.
  EXPECT_NEAR(hits_target / double(n), 0.9, 0.005);
  EXPECT_NEAR(hits_empty / double(n), 0.1, 0.005);
}

TEST(Sensor, NoiselessReadingsAreTheTruthAndDrawAsManyNumbers) {
  SensorConfig noiseless{};
  noiseless.noiseless = true;
  const SensorConfig noisy{};
  des::Rng a(42), b(42);
  for (int i = 0; i < 1000; ++i) {
    EXPECT_EQ(draw_reading(true, noiseless, a), 1);
    EXPECT_EQ(draw_reading(false, noiseless, a), 0);
    draw_reading(true, noisy, b);
    draw_reading(false, noisy, b);
  }
  // The draw is made either way, so the streams stand at the same place.
  EXPECT_EQ(a.next_u64(), b.next_u64());
}

}  // namespace
}  // namespace cosearch::mission
