#pragma once

#include <string>
#include <vector>

namespace cosearch::learning {

/// One problem found by a validate(config) call: the key, its value and the allowed range
/// ("ppo.clip = -1: must be in (0, 1)"). learning's own copy of des::ConfigProblem.
struct ConfigProblem {
  std::string key;
  std::string value;
  std::string what;
};

using ConfigProblems = std::vector<ConfigProblem>;

}  // namespace cosearch::learning
