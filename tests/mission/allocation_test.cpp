// Counts heap allocations around search cycles: the hot path must allocate nothing.
#include <cstdint>
#include <new>

#include <gtest/gtest.h>

#include "mission/search_mission.h"
#include "tests/support/allocation_counter.h"

namespace cosearch::mission {
namespace {

// The counter itself: every form of operator new counts, so a zero below means something.
TEST(AllocationCounter, CountsPlainArrayNothrowAndAlignedNew) {
  struct alignas(64) Line {
    unsigned char bytes[64];
  };
  const std::uint64_t before = test_support::allocation_count();
  // Volatile pointers keep the compiler from eliding the new/delete pairs.
  int* volatile a = new int(1);
  delete a;
  int* volatile b = new int[3];
  delete[] b;
  int* volatile c = new (std::nothrow) int(2);
  delete c;
  Line* volatile d = new Line;
  delete d;
  EXPECT_EQ(test_support::allocation_count() - before, 4u);
}

class NoAllocation : public ::testing::TestWithParam<const char*> {};

struct Nop {
  int unused;
};
void nop(void*, const Nop&) {}

TEST_P(NoAllocation, SearchCyclesAllocateNothingAfterTheFirstFew) {
  des::Kernel kernel;
  // The kernel's radix-heap buckets grow on first use, and a bucket is first used when the
  // clock crosses a power of two: touch buckets 1..46 once (events at 2^b ns, up to ~20 h) so
  // that only the mission is measured.
  const auto nop_type = kernel.register_handler<Nop>(&nop, nullptr, "nop");
  for (int b = 0; b <= 45; ++b) kernel.schedule_at(des::Time::from_ns(1LL << b), nop_type, Nop{b});
  kernel.run();
  PerfectUploadLink link;
  auto policy = make_search_policy(GetParam());
  SearchMission m(kernel, MissionConfig{}, link, *policy);
  // Warm-up: one whole episode grows every scratch vector (and the kernel's queue buckets) to
  // its working size; starting an episode may allocate, its cycles may not.
  m.start_episode(des::SeedTree{7});
  m.run_episode();
  m.start_episode(des::SeedTree{8});
  m.run_cycle();
  const std::uint64_t before = test_support::allocation_count();
  int cycles = 0;
  while (cycles < 30 && m.run_cycle()) ++cycles;
  EXPECT_EQ(test_support::allocation_count() - before, 0u)
      << GetParam() << " over " << cycles << " cycles";
  EXPECT_GE(cycles, 20);
}

INSTANTIATE_TEST_SUITE_P(Classical, NoAllocation,
                         ::testing::Values("greedy", "lawnmower", "rollout"));

}  // namespace
}  // namespace cosearch::mission
