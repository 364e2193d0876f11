#include "radio/units.h"

#include <gtest/gtest.h>

namespace cosearch::radio {
namespace {

TEST(Units, ThirtyDbmIsOneWatt) {
  EXPECT_DOUBLE_EQ(dbm_to_w(30.0), 1.0);
  EXPECT_DOUBLE_EQ(w_to_dbm(1.0), 30.0);
}

TEST(Units, MinusHundredDbmIsTenToTheMinusThirteenWatts) {
  EXPECT_NEAR(dbm_to_w(-100.0), 1e-13, 1e-25);
  EXPECT_NEAR(w_to_dbm(1e-13), -100.0, 1e-12);
}

TEST(Units, TwentyThreeDbmIsAbout200Milliwatts) {
  // 10^((23 - 30)/10) = 10^-0.7 = 0.19953 W.
  EXPECT_NEAR(dbm_to_w(23.0), 0.199526, 1e-6);
}

TEST(Units, DbAndLinearRoundTrip) {
  EXPECT_DOUBLE_EQ(db_to_linear(10.0), 10.0);
  EXPECT_NEAR(db_to_linear(3.0), 1.995262, 1e-6);
  EXPECT_NEAR(linear_to_db(db_to_linear(-64.5)), -64.5, 1e-12);
  EXPECT_NEAR(loss_db_to_gain(20.0), 0.01, 1e-15);
}

}  // namespace
}  // namespace cosearch::radio
