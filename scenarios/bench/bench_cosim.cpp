// `cosearch bench cosim`: whole co-simulation episodes per second for the paper scenario
// (sweep-predict channels, greedy search), at each trace level, including the store's commit
// into a scratch database; and the cost of trace = full relative to cycles.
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

int bench_cosim(const BenchOptions& options) {
  BenchReport report("cosim", options.json);
  const int episodes = options.quick ? 3 : 40;
  const std::string dir =
      (std::filesystem::temp_directory_path() / fmt::format("cosearch-bench-{}", ::getpid())).string();
  std::filesystem::create_directories(dir);
  double rate[3] = {0, 0, 0};
  const char* levels[3] = {"summary", "cycles", "full"};
  for (int l = 0; l < 3; ++l) {
    const Scenario sc = Scenario::defaults({{"run.trace", levels[l]}});
    analysis::Store store(fmt::format("{}/{}.db", dir, levels[l]));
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
    rate[l] = episodes / all_s;
    report.add(fmt::format("paper/{}", levels[l]), "episodes_per_s", rate[l], "1/s");
    report.add(fmt::format("paper/{}", levels[l]), "cycles_per_s", double(cycles) / all_s, "1/s");
    report.add(fmt::format("paper/{}", levels[l]), "store_share", (all_s - sim_s) / all_s, "");
  }
  report.add("full_vs_cycles", "slowdown", rate[1] / rate[2], "x");
  report.note(fmt::format("1 thread; {} episodes per level (sweep-predict + greedy, ~50 cycles, "
                          "10 slots each), commit into a fresh SQLite file included", episodes));
  std::filesystem::remove_all(dir);
  return 0;
}

}  // namespace cosearch::scenarios
