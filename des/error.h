#pragma once

#include <stdexcept>
#include <string>

#include "core/config_problem.h"

namespace cosearch {

/// Bad user input (scenario files, overrides, CLI values). Thrown at the boundary; `main`
/// prints it as one line, "error: FILE:LINE: KEY = "VALUE": WHAT", and exits with status 2.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::string key, std::string value, std::string what);

  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  const std::string& value() const { return value_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string file_, key_, value_, reason_;
};

}  // namespace cosearch
