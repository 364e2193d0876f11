#pragma once

#include <string>
#include <vector>

namespace cosearch::scenarios {

/// One `cosearch` subcommand. `run` gets the arguments after the subcommand's name and
/// returns the exit status: 0 success, 1 failure of the job, 2 bad input.
struct Command {
  const char* name;
  const char* summary;
  int (*run)(const std::vector<std::string>& args);
};

/// Every subcommand, in the order `cosearch --help` lists them.
const std::vector<Command>& commands();

int cmd_bench(const std::vector<std::string>& args);
int cmd_query(const std::vector<std::string>& args);
int cmd_run(const std::vector<std::string>& args);
int cmd_sweep(const std::vector<std::string>& args);
int cmd_train(const std::vector<std::string>& args);
int cmd_keys(const std::vector<std::string>& args);
int cmd_report(const std::vector<std::string>& args);
int cmd_serve(const std::vector<std::string>& args);

}  // namespace cosearch::scenarios
