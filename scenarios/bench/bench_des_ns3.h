#pragma once
// The hold model shared by `cosearch bench des` (bench_des.cpp) and its ns-3 side
// (bench_des_ns3.cpp, compiled only when CMake found ns-3: COSEARCH_HAVE_NS3).

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace cosearch::scenarios {

/// Mean of the exponential hold time, in nanoseconds (1 ms).
inline constexpr double kHoldMeanDelayNs = 1e6;
/// Every run draws its delays from des::SeedTree{1}.stream(kHoldStream).
inline constexpr std::string_view kHoldStream = "bench.hold";

/// Executed events per second of one run.
struct HoldRate {
  double wall = 0;  ///< per wall-clock second
  double cpu = 0;   ///< per CPU second of the calling thread
};

/// ns-3's event queues (src/core/model/*-scheduler.cc).
enum class Ns3Scheduler { kHeap, kPriorityQueue, kMap };

/// "heap", "priority_queue", "map": the suffix of the bench case names (`ns3_heap/1000`).
constexpr std::string_view ns3_scheduler_name(Ns3Scheduler scheduler) {
  switch (scheduler) {
    case Ns3Scheduler::kHeap:
      return "heap";
    case Ns3Scheduler::kPriorityQueue:
      return "priority_queue";
    case Ns3Scheduler::kMap:
      return "map";
  }
  return "";
}

/// Runs the hold model on ns-3's simulator with `scheduler`: `population` events pending,
/// then exactly `events` executed (timed), each scheduling one more at now + Exp(1 ms) in
/// integer nanoseconds. Sets the scheduler before and calls Simulator::Destroy after, so
/// runs are independent. Defined only in builds with ns-3 (COSEARCH_HAVE_NS3).
HoldRate run_ns3_hold(Ns3Scheduler scheduler, std::size_t population, std::uint64_t events);

}  // namespace cosearch::scenarios
