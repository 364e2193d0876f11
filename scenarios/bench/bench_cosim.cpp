// `cosearch bench cosim`: whole co-simulation episodes per second for the paper scenario
// (sweep-predict channels, greedy search), at each trace level, including the store's commit
// into a scratch database, with the jammers hopping as kernel events through the whole cycle
// (`jammer.fast_forward = false`) and fast-forwarded between upload windows (the default),
// interleaved level by level so both figures share the machine's load; and the cost of
// trace = full relative to cycles.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include <fmt/format.h>

#include "analysis/run_writer.h"
#include "analysis/store.h"
#include "scenarios/bench/bench.h"
#include "scenarios/config/scenario.h"
#include "scenarios/world/world.h"

namespace cosearch::scenarios {
namespace {

struct Measured {
  double episodes_per_s = 0, cycles_per_s = 0, store_share = 0, events_per_cycle = 0;
  double sim_s_per_episode = 0;  // the episodes without the commit into SQLite
};

Measured run_level(const std::string& dir, const char* level, bool fast_forward, int episodes) {
  const Scenario sc = Scenario::defaults(
      {{"run.trace", level}, {"jammer.fast_forward", fast_forward ? "true" : "false"}});
  analysis::Store store(fmt::format("{}/{}-{}.db", dir, level, fast_forward ? "ff" : "hop"));
  World world(sc, "sweep-predict", "greedy");
  analysis::RunWriter writer(make_run_info(sc, "bench", "sweep-predict", "greedy"));
  std::uint64_t cycles = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int e = 0; e < episodes; ++e) {
    EpisodeStats st;
    world.run_episode(e, &writer, st);
    cycles += st.search.cycles;
  }
  const auto t1 = std::chrono::steady_clock::now();
  writer.commit(store);
  const auto t2 = std::chrono::steady_clock::now();
  const double sim_s = std::chrono::duration<double>(t1 - t0).count();
  const double all_s = std::chrono::duration<double>(t2 - t0).count();
  Measured m;
  m.episodes_per_s = episodes / all_s;
  m.cycles_per_s = double(cycles) / all_s;
  m.store_share = (all_s - sim_s) / all_s;
  m.sim_s_per_episode = sim_s / episodes;
  m.events_per_cycle = cycles ? double(world.kernel().events_processed()) / double(cycles) : 0;
  return m;
}

}  // namespace

int bench_cosim(const BenchOptions& options) {
  BenchReport report("cosim", options.json);
  const int episodes = options.quick ? 3 : 40;
  const int reps = options.quick ? 1 : 7;
  const std::string dir =
      (std::filesystem::temp_directory_path() / fmt::format("cosearch-bench-{}", ::getpid()))
          .string();
  std::filesystem::create_directories(dir);
  double rate[2][3] = {{0, 0, 0}, {0, 0, 0}};
  double sim[2][3] = {{0, 0, 0}, {0, 0, 0}};
  const char* levels[3] = {"summary", "cycles", "full"};
  const char* modes[2] = {"hop", "ff"};
  // Each level and mode runs `reps` times, the modes interleaved, and the fastest repetition
  // counts: on a loaded machine the best of several is the closest to the code's own cost.
  Measured best[2][3];
  for (int r = 0; r < reps; ++r) {
    for (int l = 0; l < 3; ++l) {
      for (int f = 0; f < 2; ++f) {
        const Measured m = run_level(dir, levels[l], f == 1, episodes);
        if (m.episodes_per_s > best[f][l].episodes_per_s) best[f][l] = m;
      }
    }
  }
  for (int l = 0; l < 3; ++l) {
    for (int f = 0; f < 2; ++f) {
      const Measured& m = best[f][l];
      rate[f][l] = m.episodes_per_s;
      sim[f][l] = m.sim_s_per_episode;
      const std::string name = fmt::format("paper/{}/{}", levels[l], modes[f]);
      report.add(name, "episodes_per_s", m.episodes_per_s, "1/s");
      report.add(name, "cycles_per_s", m.cycles_per_s, "1/s");
      report.add(name, "store_share", m.store_share, "");
      report.add(name, "events_per_cycle", m.events_per_cycle, "");
    }
    report.add(fmt::format("paper/{}", levels[l]), "ff_speedup", rate[1][l] / rate[0][l], "x");
    // What the speed-up would be if the commit cost nothing. Where the stored rows do not
    // depend on the hops (summary, cycles: both modes commit the same rows), no store can give
    // more: (S_hop + W) / (S_ff + W) <= S_hop / S_ff for any commit time W >= 0.
    report.add(fmt::format("paper/{}", levels[l]), "ff_speedup_free_commit", sim[0][l] / sim[1][l],
               "x");
  }
  for (int f = 0; f < 2; ++f) {
    report.add(fmt::format("full_vs_cycles/{}", modes[f]), "slowdown", rate[f][1] / rate[f][2],
               "x");
  }
  report.note(
      fmt::format("1 thread; {} episodes per level and mode, the fastest of {} interleaved "
                  "repetitions (sweep-predict + greedy, ~50 cycles, 10 slots each), commit into "
                  "a fresh SQLite file included; hop = jammer.fast_forward = false (every hop "
                  "an event), ff = true",
                  episodes, reps));
  std::filesystem::remove_all(dir);
  return 0;
}

}  // namespace cosearch::scenarios
