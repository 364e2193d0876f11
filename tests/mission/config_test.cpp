#include "mission/config.h"

#include <gtest/gtest.h>

namespace cosearch::mission {
namespace {

bool has(const ConfigProblems& ps, const std::string& key, const std::string& what_part = "") {
  for (const auto& p : ps) {
    if (p.key == key && p.what.find(what_part) != std::string::npos) return true;
  }
  return false;
}

TEST(MissionConfig, DefaultsAreValid) {
  EXPECT_TRUE(validate(MissionConfig{}).empty());
  // 10 slots of 100 ms from 0.5 s end at 1.5 s, before the fuse at 2 s.
  EXPECT_TRUE(validate(MissionConfig{}, /*upload_window_s=*/1.0).empty());
}

TEST(MissionConfig, BadDetectionProbabilityNamesKeyAndValue) {
  MissionConfig cfg;
  cfg.sensor.p_d = 1.3;
  const auto ps = validate(cfg);
  ASSERT_FALSE(ps.empty());
  EXPECT_EQ(ps[0].key, "sensor.p_d");
  EXPECT_EQ(ps[0].value, "1.3");
  EXPECT_EQ(ps[0].what, "must be in (0, 1)");
  EXPECT_THROW(check(cfg), InputError);
}

TEST(MissionConfig, ReportsEveryProblem) {
  MissionConfig cfg;
  cfg.uav.count = 700;
  cfg.sensor.p_d = 0.05;
  cfg.tpm.targets = 100;
  const auto ps = validate(cfg);
  EXPECT_TRUE(has(ps, "uav.count", "more UAVs than the 625 cells"));
  EXPECT_TRUE(has(ps, "sensor.p_d", "must exceed sensor.p_f"));
  // Interior 23 x 23 at separation 3: ceil(23/3)^2 = 64 targets at most.
  EXPECT_TRUE(has(ps, "tpm.targets", "at most 64"));
  EXPECT_EQ(ps.size(), 3u);
}

TEST(MissionConfig, UploadWindowMustEndByTheFuse) {
  // 0.5 s + 2 s = 2.5 s > fuse at 2 s.
  EXPECT_TRUE(has(validate(MissionConfig{}, 2.0), "timing.fuse_offset_s"));
  MissionConfig cfg;
  cfg.timing.broadcast_offset_s = 1.0;
  EXPECT_TRUE(has(validate(cfg), "timing.broadcast_offset_s", "after timing.fuse_offset_s"));
  cfg = MissionConfig{};
  cfg.timing.decide_offset_s = 10.0;
  EXPECT_TRUE(has(validate(cfg), "timing.decide_offset_s", "before timing.cycle_s"));
}

TEST(MissionConfig, GridAndThresholdChecks) {
  MissionConfig cfg;
  cfg.area.width_m = 5100.0;
  EXPECT_TRUE(has(validate(cfg), "area.width_m", "whole multiple"));
  cfg = MissionConfig{};
  cfg.tpm.eta_0 = 0.6;
  EXPECT_TRUE(has(validate(cfg), "tpm.eta_0"));
  cfg = MissionConfig{};
  cfg.tpm.q_clamp = 2.0;  // below ln(19) = 2.944
  EXPECT_TRUE(has(validate(cfg), "tpm.q_clamp"));
  cfg = MissionConfig{};
  cfg.uav.count = 2;
  cfg.uav.start_cells = {{0, 0}, {30, 0}};
  EXPECT_TRUE(has(validate(cfg), "uav.start_cells", "outside"));
  cfg = MissionConfig{};
  cfg.uav.speed_mps = 10.0;  // 10 m/s x 10 s = 100 m < 200 m
  EXPECT_TRUE(has(validate(cfg), "uav.speed_mps"));
}

}  // namespace
}  // namespace cosearch::mission

namespace cosearch::mission {
namespace {

TEST(MissionConfig, RolloutSettingsNameTheirKeys) {
  MissionConfig cfg;
  cfg.rollout.samples = 0;
  cfg.rollout.margin = -0.5;
  const auto ps = validate(cfg);
  EXPECT_TRUE(has(ps, "run.rollout_samples", "[1, 100000]"));
  EXPECT_TRUE(has(ps, "run.rollout_margin", ">= 0"));
  EXPECT_EQ(ps.size(), 2u);
}

}  // namespace
}  // namespace cosearch::mission
