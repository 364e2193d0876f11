#include "mission/tpm.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace cosearch::mission {
namespace {

const TpmModel kModel = make_tpm_model(SensorConfig{}, TpmConfig{});

TEST(LogOdds, StepIs2_197AndThresholdIs2_944AtTheDefaults) {
  // ln(0.1 / 0.9) = -ln 9 = -2.197225; ln(0.9 / 0.1) = +2.197225.
  EXPECT_NEAR(kModel.hit_step, -2.197225, 1e-6);
  EXPECT_NEAR(kModel.miss_step, 2.197225, 1e-6);
  // ln(1/0.05 - 1) = ln 19 = 2.944439; ln(1/0.95 - 1) = -ln 19.
  EXPECT_NEAR(kModel.q_absent, 2.944439, 1e-6);
  EXPECT_NEAR(kModel.q_present, -2.944439, 1e-6);
}

TEST(LogOdds, FromHalfTwoMissesResolveACellAndOneDoesNot) {
  double q = log_odds_from_probability(0.5);
  EXPECT_DOUBLE_EQ(q, 0.0);
  q = log_odds_update(q, 0, kModel);  // 2.197 < 2.944
  EXPECT_FALSE(is_resolved(q, kModel));
  // Probability form: 0.1 * 0.5 / (0.1 * 0.5 + 0.9 * 0.5) = 0.1.
  EXPECT_NEAR(probability_from_log_odds(q), 0.1, 1e-15);
  q = log_odds_update(q, 0, kModel);  // 4.394 >= 2.944
  EXPECT_TRUE(resolved_absent(q, kModel));
  // 0.1 * 0.1 / (0.1 * 0.1 + 0.9 * 0.9) = 0.01 / 0.82 = 0.0121951.
  EXPECT_NEAR(probability_from_log_odds(q), 0.01 / 0.82, 1e-15);
  // Two detections resolve it present; one detection then one miss brings it back to 0.5.
  EXPECT_TRUE(
      resolved_present(log_odds_update(log_odds_update(0.0, 1, kModel), 1, kModel), kModel));
  EXPECT_NEAR(log_odds_update(log_odds_update(0.0, 1, kModel), 0, kModel), 0.0, 1e-15);
}

TEST(LogOdds, TargetCentreNeedsThreeDetectionsWhileOneMissClearsIt) {
  // Prior at a target centre (sigma = 1): 1 / (2 pi) = 0.159155, Q = ln(5.28319) = 1.66453.
  const double q0 = log_odds_from_probability(1.0 / (2.0 * std::numbers::pi));
  EXPECT_NEAR(q0, 1.664530, 1e-6);
  EXPECT_TRUE(resolved_absent(log_odds_update(q0, 0, kModel), kModel));  // 3.862
  double q = q0;
  q = log_odds_update(q, 1, kModel);  // -0.533
  q = log_odds_update(q, 1, kModel);  // -2.730 > -2.944
  EXPECT_FALSE(is_resolved(q, kModel));
  q = log_odds_update(q, 1, kModel);  // -4.927
  EXPECT_TRUE(resolved_present(q, kModel));
}

TEST(LogOdds, FillerCellsAtEta0CountAsResolvedDespiteRounding) {
  // Q of 0.05 computed directly must pass the test against ln 19 within 1e-9.
  EXPECT_TRUE(resolved_absent(log_odds_from_probability(0.05), kModel));
  EXPECT_FALSE(resolved_absent(log_odds_from_probability(0.0501), kModel));
}

TEST(LogOdds, AgreesWithTheProbabilityFormUntilTheCellResolves) {
  // Random priors in (0.05, 0.95) and random reading sequences, stopping at resolution: the
  // probability form and 1/(1+e^Q) agree to 1e-12 (away from 0 and 1 neither loses digits).
  des::Rng rng(7);
  const SensorConfig s{};
  double worst = 0.0;
  for (int seq = 0; seq < 20000; ++seq) {
    double p = rng.uniform(0.06, 0.94);
    double q = log_odds_from_probability(p);
    for (int k = 0; k < 50 && !is_resolved(q, kModel); ++k) {
      const std::uint8_t a = rng.bernoulli(0.5) ? 1 : 0;
      p = bayes_update_probability(p, a, s.p_d, s.p_f);
      q = log_odds_update(q, a, kModel);
      worst = std::max(worst, std::fabs(p - probability_from_log_odds(q)));
    }
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(worst, 0.0);  // the two forms are genuinely computed differently
}

TEST(LogOdds, ClampBoundsTheMap) {
  EXPECT_DOUBLE_EQ(log_odds_update(19.0, 0, kModel), 20.0);
  EXPECT_DOUBLE_EQ(log_odds_update(-19.0, 1, kModel), -20.0);
}

TEST(Uncertainty, IsOneAtHalfAndOneNineteenthAtTheThreshold) {
  EXPECT_DOUBLE_EQ(uncertainty(0.0, kModel), 1.0);
  // exp(-ln 19) = 1/19 = 0.0526316.
  EXPECT_NEAR(uncertainty(kModel.q_absent, kModel), 1.0 / 19.0, 1e-12);
  EXPECT_NEAR(uncertainty(kModel.q_present, kModel), 1.0 / 19.0, 1e-12);
}

// Unresolved cells of the initial map of a layout.
int unresolved(const TargetLayout& layout, const TpmConfig& cfg) {
  des::Rng unused(0);
  const auto centres = prior_centres(layout, cfg, unused);
  const Tpm map = initial_tpm(layout.grid, centres, cfg);
  return map.grid.cells() - resolved_cells(map, kModel);
}

TEST(InitialTpm, PaperMapLeaves135Of625CellsUnresolvedExceptPinwheels) {
  // 15 targets >= 3 apart, sigma = 1: each 3 x 3 block is above eta_0 (the corner value
  // e^-1 / 2pi = 0.0585 > 0.05) and every other cell below it, so 15 x 9 = 135 unresolved,
  // coverage 490 / 625 = 78.4%; a pinwheel adds its centre cell (MODEL §3).
  const Grid g{25, 25};
  const TpmConfig cfg{};
  int pinwheel_layouts = 0;
  for (std::uint64_t seed = 0; seed < 2000; ++seed) {
    des::Rng rng = des::SeedTree{seed}.stream("mission.targets");
    const TargetLayout layout = draw_layout(g, cfg, rng);
    ASSERT_EQ(layout.targets.size(), 15u);
    for (std::size_t i = 0; i < layout.targets.size(); ++i) {
      const Cell c = layout.targets[i];
      ASSERT_TRUE(c.x >= 1 && c.x <= 23 && c.y >= 1 && c.y <= 23) << "border target";
      for (std::size_t j = 0; j < i; ++j) ASSERT_GE(chebyshev(c, layout.targets[j]), 3);
    }
    const int wheels = count_pinwheels(layout);
    pinwheel_layouts += wheels > 0 ? 1 : 0;
    ASSERT_EQ(unresolved(layout, cfg), 135 + wheels) << "seed " << seed;
  }
  // About 1 in 1000 layouts: a handful at most in 2000.
  EXPECT_LE(pinwheel_layouts, 10);
  des::Rng rng = des::SeedTree{1}.stream("mission.targets");
  const TargetLayout layout = draw_layout(g, cfg, rng);
  des::Rng unused(0);
  const Tpm map = initial_tpm(g, prior_centres(layout, cfg, unused), cfg);
  if (count_pinwheels(layout) == 0) {
    EXPECT_NEAR(coverage(map, kModel), 0.784, 1e-12);
  }
}

TEST(InitialTpm, HandBuiltPinwheelGives136) {
  // Four targets at (2,1), (-1,2), (-2,-1), (1,-2) of cell (6,6), each at distance^2 5:
  // 1 - (1 - e^-2.5 / 2pi)^4 = 1 - (1 - 0.013064)^4 = 0.0512 > 0.05, so (6,6) is uncertain.
  // Eleven more targets 4 apart far away: 15 x 9 + 1 = 136.
  const std::vector<Cell> targets = {{8, 7},   {5, 8},   {4, 5},   {7, 4},   {14, 2},
                                     {18, 2},  {22, 2},  {14, 6},  {18, 6},  {22, 6},
                                     {14, 10}, {18, 10}, {22, 10}, {14, 14}, {18, 14}};
  const TargetLayout layout = make_layout(Grid{25, 25}, targets);
  EXPECT_EQ(count_pinwheels(layout), 1);
  EXPECT_EQ(unresolved(layout, TpmConfig{}), 136);
  des::Rng unused(0);
  const Tpm map = initial_tpm(layout.grid, prior_centres(layout, TpmConfig{}, unused), TpmConfig{});
  EXPECT_NEAR(probability_from_log_odds(map.q[static_cast<std::size_t>(6 * 25 + 6)]), 0.0512, 5e-4);
}

TEST(InitialTpm, PriorErrorMovesTheCentres) {
  const TargetLayout layout = make_layout(Grid{25, 25}, std::vector<Cell>{{12, 12}});
  des::Rng rng(3);
  const auto exact = prior_centres(layout, TpmConfig{}, rng);
  EXPECT_EQ(exact[0][0], 12.0);
  TpmConfig noisy_cfg;
  noisy_cfg.prior_error_sigma = 1.0;
  const auto noisy = prior_centres(layout, noisy_cfg, rng);
  EXPECT_NE(noisy[0][0], 12.0);
  EXPECT_NE(noisy[0][1], 12.0);
}

TEST(TargetTally, CountsFoundWronglyClearedAndFalseAlarms) {
  const Grid g{5, 5};
  const TargetLayout layout = make_layout(g, std::vector<Cell>{{1, 1}, {3, 3}});
  Tpm map{g, std::vector<double>(25, 0.0)};
  map.q[static_cast<std::size_t>(g.index({1, 1}))] = -5.0;  // found
  map.q[static_cast<std::size_t>(g.index({3, 3}))] = 5.0;   // wrongly cleared
  map.q[0] = -3.0;                                          // false alarm
  const TargetTally t = tally_targets(map, layout, kModel);
  EXPECT_EQ(t.found, 1);
  EXPECT_EQ(t.wrongly_cleared, 1);
  EXPECT_EQ(t.false_alarms, 1);
}

}  // namespace
}  // namespace cosearch::mission
