#pragma once

#include <stdexcept>
#include <string>

namespace cosearch::learning {

/// Bad input to the learner (a checkpoint of another version or shape, an invalid config):
/// the message names the file or key and what was expected.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error{what} {}
};

}  // namespace cosearch::learning
