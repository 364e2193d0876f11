#include "des/random.h"

#include <cmath>
#include <set>

#include <gtest/gtest.h>

namespace cosearch::des {
namespace {

TEST(SplitMix64, MatchesReferenceOutput) {
  // Reference: Vigna's splitmix64.c seeded with 0 returns 0xE220A8397B1DCDAF first.
  EXPECT_EQ(splitmix64(0), 0xE220A8397B1DCDAFULL);
}

TEST(Fnv1a64, MatchesReferenceOutput) {
  EXPECT_EQ(fnv1a64(""), 0xCBF29CE484222325ULL);
  EXPECT_EQ(fnv1a64("a"), 0xAF63DC4C8601EC8CULL);
}

TEST(SeedTree, SameSeedAndNameGiveSameNumbers) {
  SeedTree a{42}, b{42};
  Rng x = a.stream("radio.fading"), y = b.stream("radio.fading");
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(x.next_u64(), y.next_u64());
  Rng p = a.stream("mission.sensor", 1), q = b.stream("mission.sensor", 1);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(p.uniform(), q.uniform());
}

TEST(SeedTree, OtherNamesOrSeedsGiveOtherNumbers) {
  SeedTree a{42};
  std::set<std::uint64_t> firsts;
  for (const char* name : {"radio.fading", "radio.jammer/0", "radio.jammer/1", "mission.sensor/uav=0"}) {
    firsts.insert(a.stream(name).next_u64());
  }
  firsts.insert(SeedTree{43}.stream("radio.fading").next_u64());
  firsts.insert(a.stream("radio.jammer", 0).next_u64());  // "radio.jammer/0" again
  EXPECT_EQ(firsts.size(), 5u);
  EXPECT_EQ(a.stream("radio.jammer", 0).next_u64(), a.stream("radio.jammer/0").next_u64());
  EXPECT_NE(a.child("episode", 0).derive("x"), a.child("episode", 1).derive("x"));
}

TEST(Rng, UniformIsInUnitIntervalWithMeanHalf) {
  Rng r{7};
  double sum = 0;
  for (int i = 0; i < 100000; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  // Standard error of the mean: sqrt(1/12 / 1e5) = 0.00091; allow 5 sigma.
  EXPECT_NEAR(sum / 100000, 0.5, 0.0046);
}

TEST(Rng, UniformIntIsUnbiasedOverSmallRange) {
  Rng r{9};
  int counts[3] = {0, 0, 0};
  for (int i = 0; i < 30000; ++i) ++counts[r.uniform_int(3)];
  // Each count ~ Binomial(30000, 1/3): sd = 81.6; allow 5 sd.
  for (int c : counts) EXPECT_NEAR(c, 10000, 410);
}

TEST(Rng, ExponentialHasRequestedMean) {
  Rng r{11};
  double sum = 0, sq = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.exponential(2.0);
    ASSERT_GE(x, 0.0);
    sum += x;
    sq += x * x;
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 2.0, 5 * 2.0 / std::sqrt(n));              // sd of mean = 2/sqrt(n)
  EXPECT_NEAR(sq / n - mean * mean, 4.0, 0.1);                   // variance mean^2
}

TEST(Rng, ExponentialTailProbabilitiesMatchTheDensity) {
  // P(X > x) = exp(-x): 0.3679 at 1, 0.04979 at 3, 6.74e-3 at 5, 4.54e-5 at 10 (the tail
  // beyond the ziggurat's r = 7.70 is drawn separately). n = 1e6; sd of each fraction is
  // sqrt(p(1-p)/n); allow 5 sd.
  Rng r{19};
  const int n = 1000000;
  int above1 = 0, above3 = 0, above5 = 0, above10 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = r.standard_exponential();
    above1 += x > 1;
    above3 += x > 3;
    above5 += x > 5;
    above10 += x > 10;
  }
  auto check = [&](int count, double p) {
    EXPECT_NEAR(count / double(n), p, 5 * std::sqrt(p * (1 - p) / n)) << "p = " << p;
  };
  check(above1, std::exp(-1.0));
  check(above3, std::exp(-3.0));
  check(above5, std::exp(-5.0));
  check(above10, std::exp(-10.0));
}

TEST(Rng, NormalHasZeroMeanUnitVariance) {
  Rng r{13};
  double sum = 0, sq = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    sum += x;
    sq += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(sq / n, 1.0, 0.02);
}

TEST(Rng, BernoulliFrequencyMatchesP) {
  Rng r{17};
  int hits = 0;
  for (int i = 0; i < 100000; ++i) hits += r.bernoulli(0.9) ? 1 : 0;
  EXPECT_NEAR(hits, 90000, 5 * 94.9);  // sd = sqrt(n p (1-p)) = 94.9
  EXPECT_FALSE(r.bernoulli(0.0));
  EXPECT_TRUE(r.bernoulli(1.0));
}

TEST(Rng, StateRoundTripContinuesTheStream) {
  Rng a{21};
  (void)a.normal();  // leaves a cached normal
  const Rng::State st = a.state();
  Rng b{0};
  b.set_state(st);
  for (int i = 0; i < 10; ++i) ASSERT_EQ(a.normal(), b.normal());
  for (int i = 0; i < 10; ++i) ASSERT_EQ(a.next_u64(), b.next_u64());
}

// Golden values: the first outputs of every distribution for seed 42, printed by this
// implementation (hex floats, exact) and pinned, so that a compiler, libm or standard-library
// change that shifts any trace fails here first. The same values come out of the portable
// (COSEARCH_NATIVE=OFF) and -march=native builds. learning::Rng must give the same numbers
// (tests/learning/rng_test.cpp).
TEST(RngGolden, FirstOutputsOfEveryDistributionArePinned) {
  Rng r(42);
  EXPECT_EQ(r.next_u64(), 0xbe15272cdf80b6c2ULL);
  EXPECT_EQ(r.next_u64(), 0xaf6e2ee49ff5d0e3ULL);
  EXPECT_EQ(r.next_u64(), 0xca56edd0338a318fULL);
  EXPECT_EQ(r.uniform(), 0x1.2517c76456b86p-2);
  EXPECT_EQ(r.uniform(), 0x1.bb7f75933296p-5);
  EXPECT_EQ(r.uniform(), 0x1.a1390160e9ap-3);
  for (std::uint64_t want : {8, 0, 9, 9, 5, 0}) EXPECT_EQ(r.uniform_int(10), want);
  EXPECT_EQ(r.normal(), 0x1.111f9d8aee6c6p+0);
  EXPECT_EQ(r.normal(), -0x1.f124466048239p-2);
  EXPECT_EQ(r.normal(), -0x1.4563a725f135dp-3);
  EXPECT_EQ(r.normal(), -0x1.9d8fe7651c95bp+0);

  Rng d(42);
  EXPECT_EQ(d.standard_exponential(), 0x1.03b60a728e4b2p+1);
  EXPECT_EQ(d.standard_exponential(), 0x1.47933036c9289p+1);
  EXPECT_EQ(d.standard_exponential(), 0x1.7991d01d14e09p+0);
  EXPECT_EQ(d.standard_exponential(), 0x1.54511f3d2bf8ap+0);
  EXPECT_EQ(d.exponential(2.5), 0x1.4a02f40bef6dcp-4);
  EXPECT_EQ(d.exponential(2.5), 0x1.53a7a3f5e2569p+0);
  EXPECT_EQ(d.normal(3, 2), 0x1.b750939012c2ep+2);
  EXPECT_EQ(d.normal(3, 2), 0x1.072f1646ef66p+2);
  for (bool want : {false, false, false, true, false, false, false, false}) {
    EXPECT_EQ(d.bernoulli(0.3), want);
  }
  EXPECT_EQ(d.uniform(-1, 3), 0x1.a43ac71ba376cp+0);
  EXPECT_EQ(d.uniform(-1, 3), 0x1.09acee006c66ep+1);
}

TEST(SeedTreeGolden, DerivedSeedsArePinned) {
  const SeedTree t(7);
  EXPECT_EQ(t.derive("radio.fading"), 0x2dc1cb0b717ad783ULL);
  EXPECT_EQ(t.stream("radio.jammer", 2).next_u64(), 0xf9829c2dd47a6f9eULL);
  EXPECT_EQ(t.child("episode", 3).derive("x"), 0x69a60b3081de5474ULL);
}

}  // namespace
}  // namespace cosearch::des
