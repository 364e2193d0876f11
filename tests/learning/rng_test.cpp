// Golden values for the learner's engine: the first outputs of every distribution for seed 42,
// pinned (hex floats, exact), so that a compiler, libm or standard-library change that would
// shift training fails here first. They equal des::Rng's (tests/des/random_test.cpp): the two
// engines are the same algorithm.
#include "learning/rng.h"

#include <gtest/gtest.h>

namespace cosearch::learning {
namespace {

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
}

TEST(RngGolden, StreamSeedsArePinned) {
  // The learner's named streams and the episode rule (core/random.h), printed once by this
  // code: a change of the hash, the mix or the names' spelling fails here.
  EXPECT_EQ(stream_seed(7, "ppo.init"), 0x6f674f3d3d481992ULL);
  EXPECT_EQ(stream_seed(42, "qmix.act"), 0x754adc19b54581eeULL);
  EXPECT_EQ(core::episode_seed(7, 3), 0x792e6d07a1972c99ULL);
  // The episode rule is the stream "episode/k" (des::SeedTree's child("episode", k)).
  EXPECT_EQ(core::episode_seed(7, 3), core::stream_seed(7, "episode/3"));
}

}  // namespace
}  // namespace cosearch::learning
