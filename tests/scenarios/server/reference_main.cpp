// server_reference: the in-process side of the Python end-to-end and load tests. Runs the
// rule's episode (trajectory.h) on a task built as `cosearch serve` builds it, writes the
// trajectory bytes to FILE and prints {"steps", "reward_sum", "metrics"} as one JSON line.
//   server_reference TASK SEED FILE [slots=N] [time_cost=X] [section.key=value ...]
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "scenarios/config/scenario.h"
#include "scenarios/tasks/tasks.h"
#include "tests/scenarios/server/trajectory.h"

using namespace cosearch::scenarios;

int main(int argc, char** argv) {
  if (argc < 4) {
    fmt::print(stderr, "usage: server_reference TASK SEED FILE [slots=N] [time_cost=X] [key=value ...]\n");
    return 2;
  }
  const std::string task_name = argv[1];
  const std::uint64_t seed = std::strtoull(argv[2], nullptr, 10);
  const std::string file = argv[3];
  int slots = 1000;
  double time_cost = 0;
  bool time_cost_given = false;
  std::vector<Override> overrides;
  for (int k = 4; k < argc; ++k) {
    const std::string a = argv[k];
    if (a.rfind("slots=", 0) == 0) {
      slots = std::atoi(a.c_str() + 6);
    } else if (a.rfind("time_cost=", 0) == 0) {
      time_cost = std::atof(a.c_str() + 10);
      time_cost_given = true;
    } else {
      overrides.push_back(parse_override(a));
    }
  }
  Scenario sc = Scenario::defaults(overrides);
  if (time_cost_given) sc.learning.search_time_cost = time_cost;
  std::unique_ptr<cosearch::learning::Task> task;
  if (task_name == "spectrum") {
    task = std::make_unique<SpectrumTask>(sc, slots);
  } else if (task_name == "search") {
    task = std::make_unique<SearchTask>(sc);
  } else {
    fmt::print(stderr, "unknown task {}\n", task_name);
    return 2;
  }
  const auto tr = server::testing::run_in_process(*task, seed);
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (!f || std::fwrite(tr.bytes.data(), 1, tr.bytes.size(), f) != tr.bytes.size()) return 1;
  std::fclose(f);
  fmt::print("{{\"steps\":{},\"reward_sum\":{},\"metrics\":{{", tr.steps, tr.reward_sum);
  for (std::size_t i = 0; i < tr.metrics.size(); ++i) {
    fmt::print("{}\"{}\":{}", i ? "," : "", tr.metrics[i].name, tr.metrics[i].value);
  }
  fmt::print("}}}}\n");
  return 0;
}
