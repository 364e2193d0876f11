#include "des/time.h"

#include <gtest/gtest.h>

namespace cosearch::des {
namespace {
using namespace literals;

TEST(Time, UnitsConvertToNanoseconds) {
  EXPECT_EQ((1_ns).ns(), 1);
  EXPECT_EQ((1_us).ns(), 1000);
  EXPECT_EQ((1_ms).ns(), 1000000);
  EXPECT_EQ((1_s).ns(), 1000000000);
  EXPECT_EQ(Time::from_s(10), 10000_ms);
  EXPECT_EQ(Time::from_seconds(0.1), 100_ms);
  EXPECT_EQ(Time::from_seconds(0.13), 130_ms);  // 0.13 s is not exact in binary: rounds
}

TEST(Time, ArithmeticAndComparison) {
  const Time a = 10_s + 100_ms;  // a search cycle plus one slot
  EXPECT_EQ(a.ns(), 10'100'000'000);
  EXPECT_EQ(a - 100_ms, 10_s);
  EXPECT_EQ(100_ms * 10, 1_s);
  EXPECT_EQ(3 * 100_ms, 300_ms);
  EXPECT_EQ(10_s / 100_ms, 100);  // slots in a cycle
  EXPECT_EQ(1_s / 3, Time::from_ns(333333333));
  EXPECT_EQ(1050_ms % (100_ms), 50_ms);
  EXPECT_LT(1_ms, 1001_us);
  EXPECT_GT(2_s, 1999999999_ns);
  EXPECT_DOUBLE_EQ((1500_ms).seconds(), 1.5);
  EXPECT_DOUBLE_EQ(ratio(130_ms, 100_ms), 1.3);
  Time t = 1_s;
  t += 500_ms;
  t -= 250_ms;
  EXPECT_EQ(t, 1250_ms);
  EXPECT_EQ(-t, Time::from_ns(-1'250'000'000));
}

TEST(Time, FormatsAsTrimmedSeconds) {
  EXPECT_EQ(fmt::format("{}", 10_s), "10s");
  EXPECT_EQ(fmt::format("{}", 10_s + 100_ms), "10.1s");
  EXPECT_EQ(fmt::format("{}", 500_ns), "0.0000005s");
  EXPECT_EQ(fmt::format("{}", -(1_s + 5_ms)), "-1.005s");
}

}  // namespace
}  // namespace cosearch::des
