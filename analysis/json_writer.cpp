#include "analysis/json_writer.h"

#include <cmath>
#include <iterator>

#include <fmt/format.h>

namespace cosearch::analysis {

void JsonWriter::separate() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (depth_ > 0) {
    if (!first_[depth_]) out_->push_back(',');
    first_[depth_] = false;
  }
}

JsonWriter& JsonWriter::begin_object() {
  separate();
  out_->push_back('{');
  first_[++depth_] = true;
  return *this;
}
JsonWriter& JsonWriter::end_object() {
  out_->push_back('}');
  --depth_;
  return *this;
}
JsonWriter& JsonWriter::begin_array() {
  separate();
  out_->push_back('[');
  first_[++depth_] = true;
  return *this;
}
JsonWriter& JsonWriter::end_array() {
  out_->push_back(']');
  --depth_;
  return *this;
}
JsonWriter& JsonWriter::key(std::string_view k) {
  separate();
  write_string(k);
  out_->push_back(':');
  after_key_ = true;
  return *this;
}
JsonWriter& JsonWriter::value(std::string_view s) {
  separate();
  write_string(s);
  return *this;
}
JsonWriter& JsonWriter::value(double x) {
  separate();
  if (!std::isfinite(x)) {
    out_->append("null");  // JSON has no NaN or infinity
  } else {
    fmt::format_to(std::back_inserter(*out_), "{}", x);
  }
  return *this;
}
JsonWriter& JsonWriter::value(std::int64_t x) {
  separate();
  fmt::format_to(std::back_inserter(*out_), "{}", x);
  return *this;
}
JsonWriter& JsonWriter::value(std::uint64_t x) {
  separate();
  fmt::format_to(std::back_inserter(*out_), "{}", x);
  return *this;
}
JsonWriter& JsonWriter::value(bool b) {
  separate();
  out_->append(b ? "true" : "false");
  return *this;
}
JsonWriter& JsonWriter::null() {
  separate();
  out_->append("null");
  return *this;
}

void JsonWriter::write_string(std::string_view s) {
  out_->push_back('"');
  // Copy runs of plain characters at once (std::string's members are out-of-line calls).
  std::size_t run = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const char c = s[k];
    const auto u = static_cast<unsigned char>(c);
    if (c != '"' && c != '\\' && u >= 0x20) continue;
    out_->append(s.substr(run, k - run));
    run = k + 1;
    if (c == '"' || c == '\\') {
      out_->push_back('\\');
      out_->push_back(c);
    } else if (c == '\n') {
      out_->append("\\n");
    } else if (c == '\t') {
      out_->append("\\t");
    } else if (c == '\r') {
      out_->append("\\r");
    } else {
      fmt::format_to(std::back_inserter(*out_), "\\u{:04x}", u);
    }
  }
  out_->append(s.substr(run));
  out_->push_back('"');
}

}  // namespace cosearch::analysis
