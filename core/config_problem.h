#pragma once

#include <string>
#include <vector>

namespace cosearch {

/// One problem found by a module's validate(cfg): the scenario key ("radio.p_u_dbm"), its
/// value as text, and what is allowed ("must be in (0, 1]"). The scenario layer adds the
/// file and line and turns the first problem into an InputError. Shared by des and learning
/// (which may not include des).
struct ConfigProblem {
  std::string key;
  std::string value;
  std::string what;
};

using ConfigProblems = std::vector<ConfigProblem>;

}  // namespace cosearch
