#include "radio/channel_model.h"

#include <gtest/gtest.h>

#include "radio/units.h"

namespace cosearch::radio {
namespace {

// MODEL §4 check values: H = 100 m, P_u = 23 dBm, noise -100 dBm over B = 1 MHz, f_c = 2 GHz,
// the paper's constants a = 11.9, b = 0.13, NLoS excess 20 dB.
constexpr double kH = 100.0;
constexpr double kFc = 2e9;
constexpr double kB = 1e6;
constexpr double kPu = 23.0;
constexpr double kNoise = -100.0;
const AirToGroundParams kPaper{};

double snr_db(double loss_db) { return kPu - loss_db - kNoise; }
double rate(double loss_db) { return shannon_rate_bps(db_to_linear(snr_db(loss_db)), kB); }

TEST(Fspl, Is20LgDPlus38_46dBAt2GHz) {
  // 20 lg(2e9) + 20 lg(4 pi / 3e8) = 186.02 - 147.56 = 38.46 dB.
  EXPECT_NEAR(fspl_db(1.0, kFc), 38.46, 0.005);
  EXPECT_NEAR(fspl_db(1000.0, kFc), 98.46, 0.005);
}

TEST(PathLoss, MeanLossStraightAboveIs78_47dB) {
  const double g = air_to_ground_loss_db(0.0, kH, kFc, kPaper);
  EXPECT_NEAR(elevation_deg(0.0, kH), 90.0, 1e-12);
  EXPECT_NEAR(g, 78.47, 0.01);
  // MODEL §4 quotes the SNR to one decimal (44.53 dB) and the rate to four digits.
  EXPECT_NEAR(snr_db(g), 44.5, 0.05);
  EXPECT_NEAR(rate(g), 14.79e6, 14.79e6 * 1e-3);
}

TEST(PathLoss, MeanLossAtOneKmIs117_78dB) {
  const double theta = elevation_deg(1000.0, kH);
  EXPECT_NEAR(theta, 5.711, 0.001);
  EXPECT_NEAR(los_probability(theta, kPaper), 0.0362, 0.00005);
  const double g = air_to_ground_loss_db(1000.0, kH, kFc, kPaper);
  EXPECT_NEAR(g, 117.78, 0.01);
  EXPECT_NEAR(snr_db(g), 5.22, 0.01);
  // 2.113 Mbit/s: MODEL §4 quotes three digits.
  EXPECT_NEAR(rate(g), 2.11e6, 0.005e6);
}

TEST(PathLoss, MeanLossAt2_5KmIs125_96dB) {
  const double theta = elevation_deg(2500.0, kH);
  EXPECT_NEAR(theta, 2.291, 0.001);
  EXPECT_NEAR(los_probability(theta, kPaper), 0.0235, 0.00005);
  EXPECT_NEAR(fspl_db(std::hypot(2500.0, kH), kFc), 106.43, 0.01);
  const double g = air_to_ground_loss_db(2500.0, kH, kFc, kPaper);
  EXPECT_NEAR(g, 125.96, 0.01);
  EXPECT_NEAR(kPu - g, -102.96, 0.01);  // received power, dBm
  EXPECT_NEAR(snr_db(g), -2.96, 0.01);
  EXPECT_NEAR(rate(g), 0.591e6, 0.591e6 * 1e-3);
}

TEST(PathLoss, LinearAverageIsBelowTheDbAverage) {
  // Averaging gains weights the LoS term (20 dB stronger) far more: at 1 km
  // -10 lg(0.0362 + 0.9638 * 0.01) - FSPL = 13.39 dB of excess instead of 19.28 dB.
  const double fspl = fspl_db(std::hypot(1000.0, kH), kFc);
  const double lin = air_to_ground_loss_db(1000.0, kH, kFc, kPaper, LossAverage::kLinear);
  const double p = los_probability(elevation_deg(1000.0, kH), kPaper);
  EXPECT_NEAR(lin - fspl, -linear_to_db(p + (1 - p) * 0.01), 1e-9);
  EXPECT_NEAR(lin - fspl, 13.39, 0.01);
  EXPECT_LT(lin, air_to_ground_loss_db(1000.0, kH, kFc, kPaper));
}

TEST(JammerLink, JammingPowerIsMinus38_5DbmFromOneKmAndMinus48DbmFromThree) {
  // P_J = 60 dBm through FSPL with fading f = 1.
  EXPECT_NEAR(60.0 - ground_link_loss_db(1000.0, kFc), -38.46, 0.01);
  EXPECT_NEAR(60.0 - ground_link_loss_db(3000.0, kFc), -48.0, 0.01);
}

TEST(JammerLink, JammedChannelSinrIsMinus64_5dBAt2_5Km) {
  const double s = dbm_to_w(kPu - air_to_ground_loss_db(2500.0, kH, kFc, kPaper));
  const double jam = dbm_to_w(60.0 - ground_link_loss_db(1000.0, kFc));
  const double sinr = s / (jam + dbm_to_w(kNoise));
  EXPECT_NEAR(linear_to_db(sinr), -64.5, 0.01);
  // Straight above the GCS the UAV is still far below 0 dB: 23 - 78.47 + 38.46 = -17.0 dB
  // against a jammer 1 km away, -7.47 dB against one 3 km away (fading = 1). (From the far
  // corner, 3.54 km, it would be -6.0 dB: MODEL §4's "below -7 dB" holds up to 3 km.)
  const double s0 = dbm_to_w(kPu - air_to_ground_loss_db(0.0, kH, kFc, kPaper));
  EXPECT_NEAR(linear_to_db(s0 / (jam + dbm_to_w(kNoise))), -17.0, 0.02);
  const double jam3 = dbm_to_w(60.0 - ground_link_loss_db(3000.0, kFc));
  EXPECT_LT(linear_to_db(s0 / (jam3 + dbm_to_w(kNoise))), -7.0);
}

TEST(Collision, TwoUavsAt2_5KmOnOneChannelEachKeep0_418Mbps) {
  const double s = dbm_to_w(kPu - air_to_ground_loss_db(2500.0, kH, kFc, kPaper));
  const double sinr = s / (s + dbm_to_w(kNoise));
  EXPECT_NEAR(shannon_rate_bps(sinr, kB), 0.418e6, 0.418e6 * 1e-3);
}

TEST(AirToAir, IsFreeSpaceOverTheDistance) {
  EXPECT_DOUBLE_EQ(air_to_air_loss_db(1000.0, kFc), fspl_db(1000.0, kFc));
}

TEST(Environment, PresetsFollowAlHourani2014) {
  const AirToGroundParams u = environment_params(Environment::kUrban, kPaper);
  EXPECT_DOUBLE_EQ(u.a, 9.61);
  EXPECT_DOUBLE_EQ(u.b, 0.16);
  EXPECT_DOUBLE_EQ(u.los_excess_db, 1.0);
  EXPECT_DOUBLE_EQ(u.nlos_excess_db, 20.0);
  EXPECT_DOUBLE_EQ(environment_params(Environment::kHighRise, kPaper).a, 27.23);
  EXPECT_DOUBLE_EQ(environment_params(Environment::kSuburban, kPaper).nlos_excess_db, 21.0);
  EXPECT_DOUBLE_EQ(environment_params(Environment::kDenseUrban, kPaper).b, 0.11);
  EXPECT_DOUBLE_EQ(environment_params(Environment::kPaper, kPaper).a, 11.9);
  // A suburban sky is mostly LoS at 45 degrees: 1/(1 + 4.88 exp(-0.43 (45 - 4.88))) ~ 1.
  EXPECT_GT(los_probability(45.0, environment_params(Environment::kSuburban, kPaper)), 0.999);
}

TEST(Environment, NamesRoundTrip) {
  EXPECT_EQ(parse_environment("dense_urban"), Environment::kDenseUrban);
  EXPECT_EQ(parse_environment("nowhere"), std::nullopt);
  EXPECT_EQ(parse_loss_average("linear"), LossAverage::kLinear);
  EXPECT_EQ(to_string(Environment::kHighRise), "high_rise");
}

TEST(Noise, MinusHundredDbmPerMhzOverOneMhzIsMinusHundredDbm) {
  EXPECT_NEAR(w_to_dbm(noise_power_w(-100.0, 1e6)), -100.0, 1e-9);
  EXPECT_NEAR(w_to_dbm(noise_power_w(-100.0, 2e6)), -96.99, 0.01);
}

}  // namespace
}  // namespace cosearch::radio
