// `cosearch bench mission`: search cycles per second of the mission layer alone: 3 UAVs on the
// 25 x 25 paper map, greedy policy, perfect spectrum collaboration, every stage an event on the
// des kernel, episodes back to back (each with a new layout, so resets are in the figure).
// `cosearch bench mission policies [seeds=N]`: mean cycles to completion of greedy, lawnmower
// and spiral over N seeds (default 20) beside the lower bounds of the same layouts.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "des/error.h"
#include "des/kernel.h"
#include "des/random.h"
#include "mission/bounds.h"
#include "mission/policy.h"
#include "mission/search_mission.h"
#include "scenarios/bench/bench.h"

namespace cosearch::scenarios {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Throughput {
  double cycles_per_s = 0.0;
  double cycles_per_cpu_s = 0.0;
  double events_per_s = 0.0;
  double episodes = 0.0;
};

Throughput run_throughput(std::uint64_t target_cycles) {
  des::Kernel kernel;
  mission::PerfectUploadLink link;
  auto policy = mission::make_search_policy("greedy");
  mission::SearchMission m(kernel, mission::MissionConfig{}, link, *policy);
  const des::SeedTree seeds(1);
  std::uint64_t cycles = 0, episodes = 0;
  const std::uint64_t events0 = kernel.events_processed();
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = thread_cpu_seconds();
  while (cycles < target_cycles) {
    m.start_episode(seeds.child("episode", episodes++));
    cycles += m.run_episode().cycles;
  }
  const double s = seconds_since(t0);
  const double cpu = thread_cpu_seconds() - c0;
  return {static_cast<double>(cycles) / s, static_cast<double>(cycles) / cpu,
          static_cast<double>(kernel.events_processed() - events0) / s,
          static_cast<double>(episodes)};
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

int run_policies(BenchReport& report, int seeds_n) {
  const des::SeedTree seeds(1);
  const mission::MissionConfig cfg{};
  // Lower bounds of the layouts the policies will see (same episode seeds).
  {
    des::Kernel kernel;
    mission::PerfectUploadLink link;
    auto policy = mission::make_search_policy("greedy");
    mission::SearchMission m(kernel, cfg, link, *policy);
    std::vector<double> look, confirm, reach, tour, best;
    for (int k = 0; k < seeds_n; ++k) {
      m.start_episode(seeds.child("episode", static_cast<std::uint64_t>(k)));
      const auto b = mission::completion_bounds(m.initial_map(), m.layout(), m.start_cells(),
                                                m.footprint(), m.model());
      look.push_back(b.look_count);
      confirm.push_back(b.confirmation);
      reach.push_back(b.reach);
      tour.push_back(b.tour.value_or(0));
      best.push_back(b.best());
    }
    report.add("bound/look_count", "mean_cycles", mean(look), "cycles");
    report.add("bound/confirmation", "mean_cycles", mean(confirm), "cycles");
    report.add("bound/reach", "mean_cycles", mean(reach), "cycles");
    report.add("bound/tour", "mean_cycles", mean(tour), "cycles");
    report.add("bound/tour", "median_cycles", median(tour), "cycles");
    report.add("bound/tour", "min_cycles", *std::min_element(tour.begin(), tour.end()), "cycles");
    report.add("bound/tour", "max_cycles", *std::max_element(tour.begin(), tour.end()), "cycles");
    report.add("bound/best", "mean_cycles", mean(best), "cycles");
  }
  for (std::string_view name : mission::search_policy_names()) {
    des::Kernel kernel;
    mission::PerfectUploadLink link;
    auto policy = mission::make_search_policy(name);
    mission::SearchMission m(kernel, cfg, link, *policy);
    std::vector<double> cycles, found, cleared;
    int truncated = 0;
    for (int k = 0; k < seeds_n; ++k) {
      m.start_episode(seeds.child("episode", static_cast<std::uint64_t>(k)));
      const mission::EpisodeSummary s = m.run_episode();
      cycles.push_back(static_cast<double>(s.cycles));
      found.push_back(s.targets_found);
      cleared.push_back(s.targets_wrongly_cleared);
      truncated += s.truncated ? 1 : 0;
    }
    const std::string c(name);
    report.add(c, "mean_cycles", mean(cycles), "cycles");
    report.add(c, "median_cycles", median(cycles), "cycles");
    report.add(c, "min_cycles", *std::min_element(cycles.begin(), cycles.end()), "cycles");
    report.add(c, "max_cycles", *std::max_element(cycles.begin(), cycles.end()), "cycles");
    report.add(c, "truncated", truncated, "episodes");
    report.add(c, "mean_targets_found", mean(found), "of 15");
    report.add(c, "mean_wrongly_cleared", mean(cleared), "of 15");
  }
  report.note(fmt::format(
      "{} seeds (episode seeds SeedTree(1).child(\"episode\", k)), paper scenario, perfect "
      "collaboration, cycle limit {}; cycles of a truncated episode count as the limit",
      seeds_n, cfg.max_cycles));
  report.note(
      "bounds assume ideal readings and ignore the turn limit; bound/tour = exact min-makespan "
      "team tour over the targets (one UAV per target); the tour policy follows that model's "
      "tour over the map's blob centres, re-planned as they change (MODEL 5.5)");
  return 0;
}

}  // namespace

int bench_mission(const BenchOptions& options) {
  BenchReport report("mission", options.json);
  bool policies = false;
  int seeds_n = 20;
  for (const std::string& a : options.extra) {
    if (a == "policies") {
      policies = true;
    } else if (a.rfind("seeds=", 0) == 0) {
      seeds_n = std::max(1, std::stoi(a.substr(6)));
    } else {
      throw InputError("", "bench mission", a, "expected `policies` or `seeds=N`");
    }
  }
  if (policies) return run_policies(report, seeds_n);
  const std::uint64_t cycles = options.quick ? 20000 : 300000;
  Throughput best;
  for (int rep = 0; rep < (options.quick ? 1 : 3); ++rep) {
    const Throughput t = run_throughput(cycles);
    if (t.cycles_per_s > best.cycles_per_s) best = t;
  }
  report.add("greedy/perfect/3uav/25x25", "cycles_per_s", best.cycles_per_s, "1/s");
  report.add("greedy/perfect/3uav/25x25", "cycles_per_cpu_s", best.cycles_per_cpu_s, "1/CPU-s");
  report.add("greedy/perfect/3uav/25x25", "events_per_s", best.events_per_s, "1/s");
  report.add("greedy/perfect/3uav/25x25", "episodes", best.episodes, "");
  report.note("1 thread; episodes back to back, resets included; best of 3");
  return 0;
}

}  // namespace cosearch::scenarios
