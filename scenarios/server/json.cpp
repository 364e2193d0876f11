#include "scenarios/server/json.h"

#include <charconv>
#include <cmath>
#include <iterator>

#include <fmt/format.h>

namespace cosearch::scenarios::server {

class JsonParser {
 public:
  JsonParser(JsonDoc& doc, std::string_view text) : doc_{doc}, s_{text} {}

  void run() {
    doc_.nodes_.clear();
    doc_.pool_.clear();
    skip_ws();
    value(0);
    skip_ws();
    if (pos_ != s_.size()) fail("trailing bytes after the JSON value");
  }

 private:
  [[noreturn]] void fail(std::string_view what) const {
    throw ProtocolError(fmt::format("bad JSON header at byte {}: {}", pos_, what));
  }
  void skip_ws() {
    while (pos_ < s_.size() &&
           (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n' || s_[pos_] == '\r')) {
      ++pos_;
    }
  }
  bool literal(std::string_view word) {
    if (s_.substr(pos_, word.size()) != word) return false;
    pos_ += word.size();
    return true;
  }
  std::uint32_t push(JsonDoc::Kind kind) {
    if (doc_.nodes_.size() >= 0xffffffffu) fail("too many values");
    JsonDoc::Node n;
    n.kind = kind;
    doc_.nodes_.push_back(n);
    return static_cast<std::uint32_t>(doc_.nodes_.size() - 1);
  }
  void finish(std::uint32_t i) { doc_.nodes_[i].end = static_cast<std::uint32_t>(doc_.nodes_.size()); }

  void value(int depth) {
    if (pos_ >= s_.size()) fail("unexpected end of input");
    const char c = s_[pos_];
    if (c == '{') {
      object(depth + 1);
    } else if (c == '[') {
      array(depth + 1);
    } else if (c == '"') {
      const std::uint32_t i = push(JsonDoc::Kind::kString);
      string_into(i);
      finish(i);
    } else if (c == 't' || c == 'f' || c == 'n') {
      const std::uint32_t i = push(JsonDoc::Kind::kNull);
      if (literal("true")) {
        doc_.nodes_[i].kind = JsonDoc::Kind::kBool;
        doc_.nodes_[i].boolean = true;
      } else if (literal("false")) {
        doc_.nodes_[i].kind = JsonDoc::Kind::kBool;
      } else if (!literal("null")) {
        fail("unknown literal");
      }
      finish(i);
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      number();
    } else {
      fail(fmt::format("unexpected character 0x{:02x}", static_cast<unsigned char>(c)));
    }
  }

  void object(int depth) {
    if (depth > JsonDoc::kMaxDepth) fail("nested too deeply");
    const std::uint32_t i = push(JsonDoc::Kind::kObject);
    ++pos_;
    skip_ws();
    std::uint32_t members = 0;
    if (pos_ < s_.size() && s_[pos_] == '}') {
      ++pos_;
    } else {
      for (;;) {
        skip_ws();
        if (pos_ >= s_.size() || s_[pos_] != '"') fail("expected a string key");
        const std::uint32_t k = push(JsonDoc::Kind::kString);
        string_into(k);
        finish(k);
        // Duplicate keys are ambiguous: reject them (objects in the protocol are small).
        for (std::uint32_t j = i + 1; j < k;) {
          if (doc_.string(j) == doc_.string(k)) fail(fmt::format("duplicate key \"{}\"", doc_.string(k)));
          const std::uint32_t v = doc_.nodes_[j].end;
          j = doc_.nodes_[v].end;
        }
        skip_ws();
        if (pos_ >= s_.size() || s_[pos_] != ':') fail("expected ':'");
        ++pos_;
        skip_ws();
        value(depth);
        ++members;
        skip_ws();
        if (pos_ < s_.size() && s_[pos_] == ',') {
          ++pos_;
          continue;
        }
        if (pos_ < s_.size() && s_[pos_] == '}') {
          ++pos_;
          break;
        }
        fail("expected ',' or '}'");
      }
    }
    doc_.nodes_[i].size = members;
    finish(i);
  }

  void array(int depth) {
    if (depth > JsonDoc::kMaxDepth) fail("nested too deeply");
    const std::uint32_t i = push(JsonDoc::Kind::kArray);
    ++pos_;
    skip_ws();
    std::uint32_t items = 0;
    if (pos_ < s_.size() && s_[pos_] == ']') {
      ++pos_;
    } else {
      for (;;) {
        skip_ws();
        value(depth);
        ++items;
        skip_ws();
        if (pos_ < s_.size() && s_[pos_] == ',') {
          ++pos_;
          continue;
        }
        if (pos_ < s_.size() && s_[pos_] == ']') {
          ++pos_;
          break;
        }
        fail("expected ',' or ']'");
      }
    }
    doc_.nodes_[i].size = items;
    finish(i);
  }

  void number() {
    const std::size_t start = pos_;
    if (s_[pos_] == '-') ++pos_;
    auto digits = [&] {
      const std::size_t d = pos_;
      while (pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '9') ++pos_;
      return pos_ - d;
    };
    if (pos_ < s_.size() && s_[pos_] == '0') {
      ++pos_;
    } else if (digits() == 0) {
      fail("bad number");
    }
    if (pos_ < s_.size() && s_[pos_] == '.') {
      ++pos_;
      if (digits() == 0) fail("bad number");
    }
    if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E')) {
      ++pos_;
      if (pos_ < s_.size() && (s_[pos_] == '+' || s_[pos_] == '-')) ++pos_;
      if (digits() == 0) fail("bad number");
    }
    double x = 0;
    const auto r = std::from_chars(s_.data() + start, s_.data() + pos_, x);
    if (r.ec != std::errc{} || !std::isfinite(x)) fail("number out of range");
    const std::uint32_t i = push(JsonDoc::Kind::kNumber);
    doc_.nodes_[i].number = x;
    finish(i);
  }

  static void append_utf8(std::string& out, std::uint32_t cp) {
    if (cp < 0x80) {
      out.push_back(static_cast<char>(cp));
    } else if (cp < 0x800) {
      out.push_back(static_cast<char>(0xc0 | (cp >> 6)));
      out.push_back(static_cast<char>(0x80 | (cp & 0x3f)));
    } else if (cp < 0x10000) {
      out.push_back(static_cast<char>(0xe0 | (cp >> 12)));
      out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3f)));
      out.push_back(static_cast<char>(0x80 | (cp & 0x3f)));
    } else {
      out.push_back(static_cast<char>(0xf0 | (cp >> 18)));
      out.push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3f)));
      out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3f)));
      out.push_back(static_cast<char>(0x80 | (cp & 0x3f)));
    }
  }

  std::uint32_t hex4() {
    if (pos_ + 4 > s_.size()) fail("truncated \\u escape");
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) {
      const char c = s_[pos_++];
      v <<= 4;
      if (c >= '0' && c <= '9') {
        v |= static_cast<std::uint32_t>(c - '0');
      } else if (c >= 'a' && c <= 'f') {
        v |= static_cast<std::uint32_t>(c - 'a' + 10);
      } else if (c >= 'A' && c <= 'F') {
        v |= static_cast<std::uint32_t>(c - 'A' + 10);
      } else {
        fail("bad \\u escape");
      }
    }
    return v;
  }

  // One UTF-8 sequence starting at pos_ (validated: no overlongs, no surrogates, <= U+10FFFF).
  void utf8_sequence(std::string& out) {
    const auto b0 = static_cast<unsigned char>(s_[pos_]);
    int len = 0;
    std::uint32_t cp = 0, min = 0;
    if (b0 >= 0xc2 && b0 <= 0xdf) {
      len = 2, cp = b0 & 0x1fu, min = 0x80;
    } else if (b0 >= 0xe0 && b0 <= 0xef) {
      len = 3, cp = b0 & 0x0fu, min = 0x800;
    } else if (b0 >= 0xf0 && b0 <= 0xf4) {
      len = 4, cp = b0 & 0x07u, min = 0x10000;
    } else {
      fail("invalid UTF-8");
    }
    if (pos_ + static_cast<std::size_t>(len) > s_.size()) fail("truncated UTF-8");
    for (int k = 1; k < len; ++k) {
      const auto b = static_cast<unsigned char>(s_[pos_ + static_cast<std::size_t>(k)]);
      if ((b & 0xc0u) != 0x80u) fail("invalid UTF-8");
      cp = (cp << 6) | (b & 0x3fu);
    }
    if (cp < min || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) fail("invalid UTF-8");
    out.append(s_.substr(pos_, static_cast<std::size_t>(len)));
    pos_ += static_cast<std::size_t>(len);
  }

  void string_into(std::uint32_t i) {
    std::string& pool = doc_.pool_;
    const std::size_t off = pool.size();
    ++pos_;  // opening quote
    for (;;) {
      if (pos_ >= s_.size()) fail("unterminated string");
      const char c = s_[pos_];
      if (c == '"') {
        ++pos_;
        break;
      }
      if (static_cast<unsigned char>(c) < 0x20) fail("control character in a string");
      if (static_cast<unsigned char>(c) >= 0x80) {
        utf8_sequence(pool);
        continue;
      }
      if (c != '\\') {
        std::size_t end = pos_ + 1;
        while (end < s_.size()) {
          const auto u = static_cast<unsigned char>(s_[end]);
          if (u == '"' || u == '\\' || u < 0x20 || u >= 0x80) break;
          ++end;
        }
        pool.append(s_.substr(pos_, end - pos_));
        pos_ = end;
        continue;
      }
      if (++pos_ >= s_.size()) fail("unterminated string");
      const char e = s_[pos_++];
      switch (e) {
        case '"': pool.push_back('"'); break;
        case '\\': pool.push_back('\\'); break;
        case '/': pool.push_back('/'); break;
        case 'b': pool.push_back('\b'); break;
        case 'f': pool.push_back('\f'); break;
        case 'n': pool.push_back('\n'); break;
        case 'r': pool.push_back('\r'); break;
        case 't': pool.push_back('\t'); break;
        case 'u': {
          std::uint32_t cp = hex4();
          if (cp >= 0xd800 && cp <= 0xdbff) {
            if (s_.substr(pos_, 2) != "\\u") fail("unpaired surrogate");
            pos_ += 2;
            const std::uint32_t lo = hex4();
            if (lo < 0xdc00 || lo > 0xdfff) fail("unpaired surrogate");
            cp = 0x10000 + ((cp - 0xd800) << 10) + (lo - 0xdc00);
          } else if (cp >= 0xdc00 && cp <= 0xdfff) {
            fail("unpaired surrogate");
          }
          append_utf8(pool, cp);
          break;
        }
        default: fail("bad escape");
      }
    }
    doc_.nodes_[i].str_off = static_cast<std::uint32_t>(off);
    doc_.nodes_[i].str_len = static_cast<std::uint32_t>(pool.size() - off);
  }

  JsonDoc& doc_;
  std::string_view s_;
  std::size_t pos_ = 0;
};

void JsonDoc::parse(std::string_view text) {
  if (text.size() >= 0x7fffffffu) throw ProtocolError("bad JSON header: too long");
  JsonParser(*this, text).run();
}

bool JsonView::find(std::string_view key, JsonView& out) const {
  if (!is_object()) return false;
  const std::uint32_t end = doc_->node(index_).end;
  for (std::uint32_t k = index_ + 1; k < end;) {
    const std::uint32_t v = doc_->node(k).end;
    if (doc_->string(k) == key) {
      out = JsonView(*doc_, v);
      return true;
    }
    k = doc_->node(v).end;
  }
  return false;
}

JsonView JsonView::at(std::uint32_t i) const {
  std::uint32_t k = index_ + 1;
  for (std::uint32_t j = 0; j < i; ++j) k = doc_->node(k).end;
  return JsonView(*doc_, k);
}

std::string_view JsonView::key_at(std::uint32_t i, JsonView& value) const {
  std::uint32_t k = index_ + 1;
  for (std::uint32_t j = 0; j < i; ++j) k = doc_->node(doc_->node(k).end).end;
  value = JsonView(*doc_, doc_->node(k).end);
  return doc_->string(k);
}

std::int64_t JsonView::integer(std::string_view what, std::int64_t lo, std::int64_t hi) const {
  if (!is_number()) throw ProtocolError(fmt::format("{} must be an integer", what));
  const double x = number();
  // Doubles hold every integer up to 2^53 exactly; beyond that a JSON number is ambiguous.
  if (x != std::floor(x) || std::fabs(x) > 9007199254740992.0 || x < double(lo) || x > double(hi)) {
    throw ProtocolError(fmt::format("{} must be an integer in [{}, {}], got {}", what, lo, hi, x));
  }
  return static_cast<std::int64_t>(x);
}

}  // namespace cosearch::scenarios::server
