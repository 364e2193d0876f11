// Counts heap allocations around search cycles: the hot path must allocate nothing.
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "mission/search_mission.h"

// GCC 12 flags malloc/free inside replaced global operators as mismatched (a false positive:
// both operators below are replaced together).
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::size_t g_allocations = 0;
}  // namespace

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
// Every other form goes through the same malloc/free pair, so that no allocation made by
// the standard library (std::stable_sort's buffer takes the nothrow form) reaches the
// sanitizer's allocator and is then freed by ours.
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return ::operator new(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n) { return ::operator new(n); }
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return ::operator new(n, t); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace cosearch::mission {
namespace {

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
  const std::size_t before = g_allocations;
  int cycles = 0;
  while (cycles < 30 && m.run_cycle()) ++cycles;
  EXPECT_EQ(g_allocations - before, 0u) << GetParam() << " over " << cycles << " cycles";
  EXPECT_GE(cycles, 20);
}

INSTANTIATE_TEST_SUITE_P(Classical, NoAllocation, ::testing::Values("greedy", "lawnmower"));

}  // namespace
}  // namespace cosearch::mission
