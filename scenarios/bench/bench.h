#pragma once

#include <chrono>
#include <string>
#include <vector>

namespace cosearch::scenarios {

/// Collects a benchmark's figures: prints each as one JSON object per line on stdout with
/// `--json` ({"bench", "case", "metric", "value", "unit"}), else a table for people at the end.
class BenchReport {
 public:
  BenchReport(std::string bench, bool json) : bench_{std::move(bench)}, json_{json} {}
  ~BenchReport();
  BenchReport(const BenchReport&) = delete;
  BenchReport& operator=(const BenchReport&) = delete;

  void add(const std::string& case_name, const std::string& metric, double value,
           const std::string& unit);
  /// A free-text line for people (stderr under --json, so stdout stays machine-readable).
  void note(const std::string& text);
  bool json() const { return json_; }

 private:
  struct Row {
    std::string case_name, metric, unit;
    double value;
  };
  std::string bench_;
  bool json_;
  std::vector<Row> rows_;
  std::vector<std::string> notes_;
};

/// CPU seconds used so far by the calling thread: the per-core figure, unaffected by time
/// spent waiting for a busy core (the machine is often shared).
double thread_cpu_seconds();
/// CPU seconds used so far by the whole process (all threads).
double process_cpu_seconds();
/// Wall-clock seconds since `t0`.
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Options common to every benchmark.
struct BenchOptions {
  bool json = false;
  bool quick = false;        ///< smaller sizes, for CI smoke runs
  bool ns3 = false;          ///< des: also run ns-3's schedulers when built with ns-3
  int threads = 1;
  std::vector<std::string> extra;  ///< benchmark-specific arguments
};

using BenchFn = int (*)(const BenchOptions&);
struct BenchEntry {
  const char* name;
  const char* summary;
  BenchFn run;
};
/// Every benchmark that `cosearch bench NAME` knows.
const std::vector<BenchEntry>& benchmarks();

int bench_des(const BenchOptions& options);
int bench_cosim(const BenchOptions& options);
int bench_store(const BenchOptions& options);
int bench_mission(const BenchOptions& options);
int bench_radio(const BenchOptions& options);
int bench_learner(const BenchOptions& options);
int bench_server(const BenchOptions& options);

}  // namespace cosearch::scenarios
