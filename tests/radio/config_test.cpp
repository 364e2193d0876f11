#include "radio/config.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

namespace cosearch::radio {
namespace {

bool has(const ConfigProblems& ps, const std::string& key) {
  return std::any_of(ps.begin(), ps.end(), [&](const ConfigProblem& p) { return p.key == key; });
}

TEST(RadioConfig, DefaultsAreSpecTable2) {
  const RadioConfig c;
  EXPECT_EQ(c.channels, 16);
  EXPECT_DOUBLE_EQ(c.carrier_hz, 2e9);
  EXPECT_DOUBLE_EQ(c.bandwidth_hz, 1e6);
  EXPECT_DOUBLE_EQ(c.tx_power_dbm, 23.0);
  EXPECT_DOUBLE_EQ(c.jammer.power_dbm, 60.0);
  EXPECT_DOUBLE_EQ(c.noise_psd_dbm_per_mhz, -100.0);
  EXPECT_DOUBLE_EQ(c.nlos_excess_db, 20.0);
  EXPECT_DOUBLE_EQ(c.b1, 0.13);
  EXPECT_DOUBLE_EQ(c.b2, 11.9);
  EXPECT_DOUBLE_EQ(c.tau_0, 0.9);
  EXPECT_DOUBLE_EQ(c.switch_penalty, 0.1);
  EXPECT_EQ(slot_length(c), des::Time::from_ms(100));
  EXPECT_EQ(c.upload_slots, 10);
  EXPECT_EQ(c.jammer.count, 3);
  EXPECT_EQ(jammer_dwell(c), des::Time::from_ms(100));
  EXPECT_TRUE(validate(c).empty());
}

TEST(RadioConfig, ValidateNamesKeyValueAndRange) {
  RadioConfig c;
  c.tau_0 = 1.3;
  const ConfigProblems ps = validate(c);
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_EQ(ps[0].key, "radio.tau_0");
  EXPECT_EQ(ps[0].value, "1.3");
  EXPECT_EQ(ps[0].what, "must be in (0, 1]");
}

TEST(RadioConfig, ValidateReportsEveryProblem) {
  RadioConfig c;
  c.channels = 0;
  c.bandwidth_hz = -1.0;
  c.slot_s = 0.0;
  c.upload_slots = 0;
  c.jammer.dwell_slots = 1.0;
  c.jammer.hop_offset_slots = 1.5;
  c.jammer.phase = JammerPhase::kExplicit;
  c.jammer.start_channels = {1, 2};
  c.jammer.reactive_window_slots = 0;
  const ConfigProblems ps = validate(c);
  for (const char* key :
       {"radio.channels", "radio.bandwidth_hz", "radio.slot_s", "radio.upload_slots",
        "jammer.hop_offset_slots", "jammer.start_channels", "jammer.reactive_window_slots"}) {
    EXPECT_TRUE(has(ps, key)) << key;
  }
}

TEST(RadioConfig, JammerPositionsAreDrawnAtLeast500mFromTheGcsInsideTheArea) {
  const RadioConfig c;
  des::Rng rng(7);
  for (int rep = 0; rep < 200; ++rep) {
    for (const Point& p : jammer_positions(c, rng)) {
      EXPECT_GE(std::hypot(p.x_m - 2500.0, p.y_m - 2500.0), 500.0);
      EXPECT_TRUE(p.x_m >= 0 && p.x_m <= 5000 && p.y_m >= 0 && p.y_m <= 5000);
    }
  }
}

TEST(RadioConfig, StartChannelsFollowThePhaseMode) {
  des::Rng rng(1);
  RadioConfig c;
  c.jammer.phase = JammerPhase::kSpread;
  EXPECT_EQ(jammer_start_channels(c, rng), (std::vector<int>{0, 5, 10}));
  c.jammer.phase = JammerPhase::kAligned;
  EXPECT_EQ(jammer_start_channels(c, rng), (std::vector<int>{0, 0, 0}));
  c.jammer.phase = JammerPhase::kRandom;
  for (int ch : jammer_start_channels(c, rng)) EXPECT_TRUE(ch >= 0 && ch < 16);
}

TEST(RadioConfig, EnvironmentPresetOverridesThePaperConstants) {
  RadioConfig c;
  c.environment = Environment::kUrban;
  EXPECT_DOUBLE_EQ(air_to_ground_params(c).a, 9.61);
  RadioConfig d;
  d.b1 = 0.2;
  const AirToGroundParams q = air_to_ground_params(d);
  EXPECT_DOUBLE_EQ(q.b, 0.2);
  EXPECT_DOUBLE_EQ(q.a, 11.9);
}

}  // namespace
}  // namespace cosearch::radio
