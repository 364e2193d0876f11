// `cosearch bench des`: the classic hold model. Every executed event schedules one new event
// at now + Exp(mean) drawn from the project's own random stream, so the population stays at
// its initial size. The same work runs on des::Kernel and on a plain std::priority_queue of
// (time, sequence) pairs, in the same process, so the two numbers are comparable. With
// --ns3 it also runs on ns-3's Heap, PriorityQueue and Map schedulers (bench_des_ns3.cpp).
#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <queue>
#include <vector>

#include <fmt/format.h>

#include "des/kernel.h"
#include "des/random.h"
#include "scenarios/bench/bench.h"
#include "scenarios/bench/bench_des_ns3.h"

namespace cosearch::scenarios {
namespace {

struct HoldEvent {
  std::uint64_t token;
};

struct HoldHandler {
  des::Kernel* kernel;
  des::EventType<HoldEvent> type;
  des::Rng rng;
  void operator()(const HoldEvent& e) {
    const auto dt = static_cast<std::int64_t>(rng.exponential(kHoldMeanDelayNs));
    kernel->schedule_in(des::Time::from_ns(dt), type, HoldEvent{e.token + 1});
  }
};

HoldRate best(const HoldRate& a, const HoldRate& b) {
  return {std::max(a.wall, b.wall), std::max(a.cpu, b.cpu)};
}

#ifdef COSEARCH_HAVE_NS3
constexpr bool kHaveNs3 = true;
#else
constexpr bool kHaveNs3 = false;
#endif
constexpr std::array kNs3Schedulers = {Ns3Scheduler::kHeap, Ns3Scheduler::kPriorityQueue,
                                       Ns3Scheduler::kMap};

HoldRate run_kernel(std::size_t population, std::uint64_t events) {
  des::Kernel kernel(population + 16);
  HoldHandler h{&kernel, {}, des::SeedTree{1}.stream(kHoldStream)};
  h.type = kernel.register_handler<HoldEvent>(h, "hold");
  for (std::size_t i = 0; i < population; ++i) {
    const auto dt = static_cast<std::int64_t>(h.rng.exponential(kHoldMeanDelayNs));
    kernel.schedule_at(des::Time::from_ns(dt), h.type, HoldEvent{i});
  }
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = thread_cpu_seconds();
  for (std::uint64_t i = 0; i < events; ++i) kernel.step();
  const double s = seconds_since(t0), cpu = thread_cpu_seconds() - c0;
  return {static_cast<double>(events) / s, static_cast<double>(events) / cpu};
}

HoldRate run_std_pq(std::size_t population, std::uint64_t events) {
  using Entry = std::pair<std::int64_t, std::uint64_t>;  // (time ns, sequence)
  std::vector<Entry> storage;
  storage.reserve(population + 16);
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> pq(std::greater<>{},
                                                                     std::move(storage));
  des::Rng rng = des::SeedTree{1}.stream(kHoldStream);
  std::uint64_t seq = 0;
  for (std::size_t i = 0; i < population; ++i) {
    pq.emplace(static_cast<std::int64_t>(rng.exponential(kHoldMeanDelayNs)), seq++);
  }
  std::int64_t now = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = thread_cpu_seconds();
  for (std::uint64_t i = 0; i < events; ++i) {
    now = pq.top().first;
    pq.pop();
    pq.emplace(now + static_cast<std::int64_t>(rng.exponential(kHoldMeanDelayNs)), seq++);
  }
  const double s = seconds_since(t0), cpu = thread_cpu_seconds() - c0;
  if (now < 0) fmt::print(stderr, "impossible\n");  // keeps `now` observable
  return {static_cast<double>(events) / s, static_cast<double>(events) / cpu};
}

}  // namespace

int bench_des(const BenchOptions& options) {
  if (options.ns3 && !kHaveNs3) {
    std::fputs("error: cosearch bench des --ns3: this binary was built without ns-3.\n"
               "  install it:  sudo apt-get install libns3-dev\n"
               "  rebuild:     cmake -S . -B build -DCOSEARCH_NS3=ON && cmake --build build\n"
               "  (or `make bench-ns3`, which does both and runs this benchmark)\n",
               stderr);
    return 2;
  }
  BenchReport report("des", options.json);
  std::vector<std::size_t> populations = {1000, 100000, 1000000};
  if (!options.extra.empty()) {  // `cosearch bench des 1000 100000`: chosen populations only
    populations.clear();
    for (const std::string& a : options.extra) populations.push_back(std::stoul(a));
  }
  const int repetitions = options.quick ? 1 : 3;
  for (std::size_t n : populations) {
    const std::uint64_t events = options.quick ? 200000 : std::max<std::uint64_t>(5000000, 5 * n);
    // Interleave and keep the best of three, so a busy neighbour core hurts neither side more.
    HoldRate k, q;
    std::array<HoldRate, kNs3Schedulers.size()> ns3{};
    for (int rep = 0; rep < repetitions; ++rep) {
      k = best(k, run_kernel(n, events));
      q = best(q, run_std_pq(n, events));
#ifdef COSEARCH_HAVE_NS3
      for (std::size_t i = 0; options.ns3 && i < ns3.size(); ++i) {
        ns3[i] = best(ns3[i], run_ns3_hold(kNs3Schedulers[i], n, events));
      }
#endif
    }
    report.add(fmt::format("kernel/{}", n), "events_per_s", k.wall, "1/s");
    report.add(fmt::format("std_pq/{}", n), "events_per_s", q.wall, "1/s");
    report.add(fmt::format("kernel/{}", n), "events_per_cpu_s", k.cpu, "1/CPU-s");
    report.add(fmt::format("std_pq/{}", n), "events_per_cpu_s", q.cpu, "1/CPU-s");
    report.add(fmt::format("ratio/{}", n), "kernel_over_std_pq", k.cpu / q.cpu, "x");
    if (!options.ns3) continue;
    for (std::size_t i = 0; i < ns3.size(); ++i) {
      const auto name = ns3_scheduler_name(kNs3Schedulers[i]);
      report.add(fmt::format("ns3_{}/{}", name, n), "events_per_s", ns3[i].wall, "1/s");
      report.add(fmt::format("ns3_{}/{}", name, n), "events_per_cpu_s", ns3[i].cpu, "1/CPU-s");
    }
    for (std::size_t i = 0; i < ns3.size(); ++i) {
      report.add(fmt::format("ratio_ns3/{}", n),
                 fmt::format("kernel_over_ns3_{}", ns3_scheduler_name(kNs3Schedulers[i])),
                 k.cpu / ns3[i].cpu, "x");
    }
  }
  report.note(fmt::format("1 thread; hold model with Exp(1 ms) delays; best of {} interleaved "
                          "run(s); ratio from CPU time (unaffected by a busy machine's waits)",
                          repetitions));
  if (options.ns3) {
    report.note("ns-3: Simulator::Schedule of a static function, scheduler set before each run "
                "(ns3::HeapScheduler, ns3::PriorityQueueScheduler, ns3::MapScheduler), "
                "Destroy after; same draws, ns time steps, same event count");
  }
  return 0;
}

}  // namespace cosearch::scenarios
