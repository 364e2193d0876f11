#pragma once

#include <stdexcept>
#include <string>

#include <vector>

namespace cosearch {

/// One problem found by a module's validate(cfg): the scenario key ("radio.p_u_dbm"), its
/// value as text, and what is allowed ("must be in (0, 1]"). The scenario layer adds the
/// file and line and turns the first problem into an InputError.
struct ConfigProblem {
  std::string key;
  std::string value;
  std::string what;
};
using ConfigProblems = std::vector<ConfigProblem>;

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
