// `cosearch bench store`: bulk-insert speed of the SQLite results store at trace = full. One
// run of N slot rows (3 UAVs x 10 slots per cycle, the paper's shape) and one of N event rows
// are buffered in a RunWriter and committed in its single transaction; the figure is rows
// written per second of commit (buffering excluded), on a fresh file in the temp directory
// (or in the directory given as `cosearch bench store DIR`).
#include <chrono>
#include <filesystem>
#include <unistd.h>

#include <fmt/format.h>

#include "analysis/run_writer.h"
#include "analysis/store.h"
#include "scenarios/bench/bench.h"

namespace cosearch::scenarios {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

analysis::RunInfo bench_info() {
  return analysis::RunInfo{.kind = "bench",
                           .spectrum_policy = "bench",
                           .search_policy = "bench",
                           .trace_level = analysis::TraceLevel::kFull,
                           .uavs = 3,
                           .channels = 16,
                           .slots_per_cycle = 10};
}

void fill_slots(analysis::RunWriter& w, std::int64_t n) {
  w.reserve(static_cast<std::size_t>(n), 0);
  for (std::int64_t i = 0; i < n; ++i) {
    const std::int64_t uav = i % 3, slot = (i / 3) % 10, cycle = 1 + (i / 30) % 500;
    const std::int64_t episode = i / 15000;
    w.add_slot({.episode = episode,
                .cycle = cycle,
                .slot = slot,
                .uav = uav,
                .channel = (i * 7) % 16,
                .time_s = static_cast<double>(cycle) * 10.0 + static_cast<double>(slot) * 0.1,
                .sinr_db = 20.0 + static_cast<double>(i % 97) * 0.01,
                .rate_bps = 6.5e6 + static_cast<double>(i % 1013),
                .jammed = i % 11 == 0,
                .collided = i % 13 == 0,
                .switched = i % 5 == 0});
  }
}

void fill_events(analysis::RunWriter& w, std::int64_t n) {
  w.reserve(0, static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) {
    w.add_event({.episode = i / 200000,
                 .seq = static_cast<std::uint64_t>(i % 200000),
                 .time_ns = (i % 200000) * 25'000'000,
                 .type = i % 7,
                 .priority = 8});
  }
  for (int t = 0; t < 7; ++t) w.add_event_type(t, fmt::format("type{}", t));
}

// Commits one run filled by `fill` into a fresh file; returns rows per second of commit.
template <class Fill>
double commit_rate(const std::filesystem::path& file, std::int64_t rows, Fill fill) {
  std::filesystem::remove(file);
  double rate = 0;
  {
    analysis::Store store(file.string());
    analysis::RunWriter w(bench_info());
    fill(w, rows);
    const auto t0 = std::chrono::steady_clock::now();
    w.commit(store);
    rate = static_cast<double>(rows) / seconds_since(t0);
  }
  for (const char* suffix : {"", "-wal", "-shm"}) {
    std::filesystem::remove(file.string() + suffix);
  }
  return rate;
}

}  // namespace

int bench_store(const BenchOptions& options) {
  BenchReport report("store", options.json);
  const std::filesystem::path dir = options.extra.empty() ? std::filesystem::temp_directory_path()
                                                          : std::filesystem::path(options.extra[0]);
  const std::filesystem::path file = dir / fmt::format("cosearch-bench-store-{}.db", getpid());
  const std::int64_t rows = options.quick ? 100'000 : 1'000'000;
  const int reps = options.quick ? 1 : 3;
  double best_slots = 0, best_events = 0;
  for (int rep = 0; rep < reps; ++rep) {
    best_slots = std::max(best_slots, commit_rate(file, rows, fill_slots));
    best_events = std::max(best_events, commit_rate(file, rows, fill_events));
  }
  report.add(fmt::format("slots/{}", rows), "rows_per_s", best_slots, "1/s");
  report.add(fmt::format("events/{}", rows), "rows_per_s", best_events, "1/s");
  report.note(
      fmt::format("1 thread; one run per commit (one transaction), trace = full, "
                  "WAL + synchronous = NORMAL, file in {}; best of {}",
                  dir.string(), reps));
  return 0;
}

}  // namespace cosearch::scenarios
