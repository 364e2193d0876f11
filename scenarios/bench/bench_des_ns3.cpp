// `cosearch bench des --ns3`: the hold model of bench_des.cpp on ns-3's own simulator, in the
// same process, with ns-3 used the ordinary way: Simulator::Schedule of a static function,
// which allocates one reference-counted EventImpl per event and goes through the scheduler's
// virtual Insert/RemoveNext. Only this file includes ns-3 (compiled when COSEARCH_HAVE_NS3).
#include "scenarios/bench/bench_des_ns3.h"

#include <chrono>
#include <stdexcept>

#include <fmt/format.h>
#include <ns3/log.h>
#include <ns3/nstime.h>
#include <ns3/object-factory.h>
#include <ns3/simulator.h>

#include "des/random.h"
#include "scenarios/bench/bench.h"

namespace cosearch::scenarios {
namespace {

// ns-3's simulator is a process-wide static and its events are plain functions, so the
// model's state is a file-level pointer, set for the duration of one run only.
struct Ns3Hold {
  des::Rng rng;
  std::uint64_t target = 0;    // events to execute
  std::uint64_t executed = 0;  // events executed so far
};
Ns3Hold* g_hold = nullptr;

// Same draw and rounding as the kernel's HoldHandler: double ns truncated to integer ns.
ns3::Time draw_delay(des::Rng& rng) {
  const auto dt_ns = static_cast<std::int64_t>(rng.exponential(kHoldMeanDelayNs));
  return ns3::NanoSeconds(static_cast<std::uint64_t>(dt_ns));
}

// The kernel's handler: one draw, one new event carrying the next token. Stop() ends Run()
// right after this event, so exactly `target` events run, each having scheduled one.
void hold_event(std::uint64_t token) {
  Ns3Hold& h = *g_hold;
  ns3::Simulator::Schedule(draw_delay(h.rng), &hold_event, token + 1);
  if (++h.executed == h.target) ns3::Simulator::Stop();
}

const char* type_id(Ns3Scheduler scheduler) {
  switch (scheduler) {
    case Ns3Scheduler::kHeap:
      return "ns3::HeapScheduler";
    case Ns3Scheduler::kPriorityQueue:
      return "ns3::PriorityQueueScheduler";
    case Ns3Scheduler::kMap:
      return "ns3::MapScheduler";
  }
  return "";
}

// Once per process, before the first simulator exists: integer-nanosecond time steps (ns-3's
// default, but a changed default would silently rescale every delay), and no logging (a
// debug build of libns3 would honour NS_LOG from the environment).
void configure_ns3_once() {
  static const bool done = [] {
    if (ns3::Time::GetResolution() != ns3::Time::NS) ns3::Time::SetResolution(ns3::Time::NS);
    ns3::LogComponentDisableAll(ns3::LOG_LEVEL_ALL);
    return true;
  }();
  (void)done;
}

}  // namespace

HoldRate run_ns3_hold(Ns3Scheduler scheduler, std::size_t population, std::uint64_t events) {
  if (events == 0) throw std::invalid_argument("run_ns3_hold: events must be at least 1");
  configure_ns3_once();
  // After Destroy() ns-3 builds its next simulator with the default (Map) scheduler, so the
  // choice is made again for every run, before anything is scheduled.
  ns3::ObjectFactory factory;
  factory.SetTypeId(type_id(scheduler));
  ns3::Simulator::SetScheduler(factory);

  Ns3Hold hold{.rng = des::SeedTree{1}.stream(kHoldStream), .target = events};
  g_hold = &hold;
  for (std::size_t i = 0; i < population; ++i) {
    ns3::Simulator::Schedule(draw_delay(hold.rng), &hold_event, std::uint64_t{i});
  }
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = thread_cpu_seconds();
  ns3::Simulator::Run();
  const double s = seconds_since(t0), cpu = thread_cpu_seconds() - c0;
  const bool ran_all = hold.executed == events && ns3::Simulator::Now().GetNanoSeconds() > 0;
  ns3::Simulator::Destroy();  // frees the `population` events still pending (untimed)
  g_hold = nullptr;
  if (!ran_all) {
    throw std::runtime_error(fmt::format("ns-3 {}: executed {} of {} events", type_id(scheduler),
                                         hold.executed, events));
  }
  return {static_cast<double>(events) / s, static_cast<double>(events) / cpu};
}

}  // namespace cosearch::scenarios
