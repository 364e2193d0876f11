#include "scenarios/bench/bench.h"

#include <time.h>

#include <cstdio>

#include <fmt/format.h>

namespace cosearch::scenarios {

namespace {
double clock_seconds(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

double thread_cpu_seconds() { return clock_seconds(CLOCK_THREAD_CPUTIME_ID); }
double process_cpu_seconds() { return clock_seconds(CLOCK_PROCESS_CPUTIME_ID); }

const std::vector<BenchEntry>& benchmarks() {
  static const std::vector<BenchEntry> entries = {
      {"cosim", "whole co-simulation episodes/s per trace level (paper, sweep-predict + greedy)", &bench_cosim},
      {"des", "hold model: kernel vs std::priority_queue (and ns-3 with --ns3) at 1e3/1e5/1e6 pending", &bench_des},
      {"store", "results store: slot and event rows/s written at trace = full", &bench_store},
      {"mission", "search cycles/s (greedy, 3 UAVs, 25x25); `mission policies`: cycles vs bounds",
       &bench_mission},
      {"radio", "spectrum slots/s (paper scenario, sense-avoid, RSSI) and kernel share", &bench_radio},
      {"learner", "PPO step latency and update throughput, paper network shapes, 1 and 2 threads",
       &bench_learner},
      {"server", "spectrum/search steps/s in-process, via the session dispatcher and over loopback TCP",
       &bench_server},
  };
  return entries;
}

void BenchReport::add(const std::string& case_name, const std::string& metric, double value,
                      const std::string& unit) {
  if (json_) {
    fmt::print("{{\"bench\": \"{}\", \"case\": \"{}\", \"metric\": \"{}\", \"value\": {}, "
               "\"unit\": \"{}\"}}\n",
               bench_, case_name, metric, value, unit);
    std::fflush(stdout);
  }
  rows_.push_back(Row{case_name, metric, unit, value});
}

void BenchReport::note(const std::string& text) {
  if (json_) {
    fmt::print(stderr, "{}\n", text);
  } else {
    notes_.push_back(text);
  }
}

BenchReport::~BenchReport() {
  if (json_ || rows_.empty()) return;
  std::size_t wc = 4, wm = 6;
  for (const Row& r : rows_) {
    wc = std::max(wc, r.case_name.size());
    wm = std::max(wm, r.metric.size());
  }
  fmt::print("bench {}\n", bench_);
  fmt::print("  {:<{}}  {:<{}}  {:>14}  {}\n", "case", wc, "metric", wm, "value", "unit");
  for (const Row& r : rows_) {
    const std::string v = std::abs(r.value) >= 1000 ? fmt::format("{:.4g}", r.value)
                                                    : fmt::format("{:.4g}", r.value);
    fmt::print("  {:<{}}  {:<{}}  {:>14}  {}\n", r.case_name, wc, r.metric, wm, v, r.unit);
  }
  for (const std::string& n : notes_) fmt::print("  {}\n", n);
}

}  // namespace cosearch::scenarios
