#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace cosearch::analysis {

/// Appends compact JSON (RFC 8259) to a string: every JSON text the project prints goes through
/// it (the server's replies, and every `--json` line of the CLI). Keys and values are written
/// in call order; commas are placed automatically. Numbers use the shortest text that reads
/// back to the same double; NaN and infinities, which JSON cannot represent, are written as
/// null.
class JsonWriter {
 public:
  /// Deepest nesting of arrays and objects (the protocol's reader accepts as much).
  static constexpr int kMaxDepth = 16;
  explicit JsonWriter(std::string& out) : out_{&out} {}
  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  JsonWriter& key(std::string_view k);
  JsonWriter& value(std::string_view s);
  JsonWriter& value(const char* s) { return value(std::string_view(s)); }
  JsonWriter& value(double x);
  JsonWriter& value(std::int64_t x);
  JsonWriter& value(int x) { return value(static_cast<std::int64_t>(x)); }
  JsonWriter& value(std::uint64_t x);
  JsonWriter& value(bool b);
  JsonWriter& null();

 private:
  void separate();
  void write_string(std::string_view s);
  std::string* out_;
  int depth_ = 0;
  bool first_[kMaxDepth + 1] = {true};
  bool after_key_ = false;
};

}  // namespace cosearch::analysis
