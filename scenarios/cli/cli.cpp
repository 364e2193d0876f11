#include "scenarios/cli/cli.h"

#include <iostream>

#include <boost/program_options.hpp>
#include <fmt/format.h>

#include "des/error.h"
#include "scenarios/bench/bench.h"
#include "scenarios/config/scenario.h"

namespace po = boost::program_options;

namespace cosearch::scenarios {

const std::vector<Command>& commands() {
  static const std::vector<Command> table = {
      {"run", "run episodes of a scenario into a results database", &cmd_run},
      {"sweep", "run a grid of scenario values x seeds in parallel", &cmd_sweep},
      {"train", "train MAPPO/IPPO/QMIX/IQL on the spectrum or search task", &cmd_train},
      {"study", "run a study file: trainings and evaluations, resumable (docs/STUDY.md)",
       &cmd_study},
      {"merge", "merge results databases (shards of a study or sweep) into one", &cmd_merge},
      {"export", "write a checkpoint's policy file (its actors and provenance) to ship",
       &cmd_export},
      {"keys", "list every scenario key with its default", &cmd_keys},
      {"bench", "run a benchmark: cosearch bench NAME [--json]", &cmd_bench},
      {"query", "print a view of a results database: cosearch query DB NAME [--csv|--json]",
       &cmd_query},
      {"report", "draw the paper's figures from a results database: cosearch report DB --out DIR",
       &cmd_report},
      {"serve", "serve the learning tasks to external agents over TCP (PROTOCOL.md)", &cmd_serve},
      {"view", "replay stored runs in the browser: cosearch view DB [--port P] (docs/VIEW.md)",
       &cmd_view},
  };
  return table;
}

int cmd_keys(const std::vector<std::string>& args) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    fmt::print("cosearch keys: every scenario key, its kind, its model default and what it means\n");
    return 0;
  }
  if (!args.empty()) throw InputError("", args[0], "", "cosearch keys takes no arguments");
  const Scenario defaults = Scenario::defaults();
  for (const KeyInfo& k : scenario_keys()) {
    std::string value;
    try {
      value = defaults.get(k.key);
    } catch (const InputError&) {
      value = "(shorthand)";
    }
    fmt::print("{:<30} {:<8} {:<16} {}\n", k.key, k.kind, value.empty() ? "\"\"" : value, k.help);
  }
  return 0;
}

int cmd_bench(const std::vector<std::string>& args) {
  std::string name;
  BenchOptions opt;
  po::options_description desc("cosearch bench NAME [options]");
  desc.add_options()("help,h", "show this help")("json", po::bool_switch(&opt.json),
                                                  "one JSON object per figure on stdout")(
      "quick", po::bool_switch(&opt.quick), "smaller sizes (a smoke run)")(
      "ns3", po::bool_switch(&opt.ns3), "des: also run ns-3's schedulers (if built with ns-3)")(
      "threads", po::value(&opt.threads)->default_value(1), "threads for benchmarks that use them");
  po::options_description hidden;
  hidden.add_options()("name", po::value(&name))("extra", po::value(&opt.extra));
  po::options_description all;
  all.add(desc).add(hidden);
  po::positional_options_description pos;
  pos.add("name", 1).add("extra", -1);
  po::variables_map vm;
  po::store(po::command_line_parser(args).options(all).positional(pos).run(), vm);
  po::notify(vm);
  if (vm.count("help") || name.empty()) {
    std::cout << desc << "\nbenchmarks:\n";
    for (const BenchEntry& b : benchmarks()) fmt::print("  {:<10} {}\n", b.name, b.summary);
    return name.empty() && !vm.count("help") ? 2 : 0;
  }
  for (const BenchEntry& b : benchmarks()) {
    if (name == b.name) return b.run(opt);
  }
  throw InputError("", "bench", name, "unknown benchmark (see cosearch bench --help)");
}

}  // namespace cosearch::scenarios
