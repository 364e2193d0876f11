#pragma once
// The INI syntax shared by scenario files and study files (MODEL §1.5): `[section]` headers,
// `key = value` lines, and comments from a `#` or `;` that starts the line or follows a space,
// a tab or the `=`, so that no value begins with a comment character.
#include <cstddef>
#include <string>
#include <string_view>

#include <fmt/format.h>

#include "des/error.h"

namespace cosearch::scenarios::ini {

/// `s` without leading and trailing spaces, tabs and carriage returns.
inline std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

/// True when text[i] starts a comment under the rule above.
inline bool starts_comment(std::string_view text, std::size_t i) {
  const char c = text[i];
  if (c != '#' && c != ';') return false;
  return i == 0 || text[i - 1] == ' ' || text[i - 1] == '\t' || text[i - 1] == '=';
}

/// One line that holds something once its comment is cut: a header or a key and its value.
struct Line {
  int number = 0;            ///< 1-based line number
  std::string where;         ///< "NAME:NUMBER", for errors
  bool is_section = false;   ///< a `[section]` header: `section` holds its name
  std::string_view section;  ///< trimmed
  std::string_view key;      ///< trimmed
  std::string_view value;    ///< trimmed
};

/// Calls f(const Line&) for each line of `text` (named `name` in errors) that is neither blank
/// nor a comment. Throws InputError at a malformed header or a line without `=`.
template <class F>
void for_each_line(std::string_view text, const std::string& name, F&& f) {
  int number = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const auto nl = text.find('\n', pos);
    std::string_view line = text.substr(pos, nl == std::string_view::npos ? text.npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++number;
    for (std::size_t i = 0; i < line.size(); ++i) {
      if (starts_comment(line, i)) {
        line = line.substr(0, i);
        break;
      }
    }
    line = trim(line);
    if (line.empty()) continue;
    Line l;
    l.number = number;
    l.where = fmt::format("{}:{}", name, number);
    if (line.front() == '[') {
      if (line.back() != ']' || line.size() < 3) {
        throw InputError(l.where, "", "", fmt::format("malformed section header '{}'", line));
      }
      l.is_section = true;
      l.section = trim(line.substr(1, line.size() - 2));
    } else {
      const auto eq = line.find('=');
      if (eq == std::string_view::npos) {
        throw InputError(l.where, "", "", fmt::format("expected 'key = value', got '{}'", line));
      }
      l.key = trim(line.substr(0, eq));
      l.value = trim(line.substr(eq + 1));
    }
    f(l);
  }
}

}  // namespace cosearch::scenarios::ini
