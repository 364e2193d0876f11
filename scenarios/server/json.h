#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "analysis/json_writer.h"

/// The `cosearch serve` wire protocol (PROTOCOL.md): a strict, allocation-free-after-warm-up
/// JSON reader and writer for the small headers of the protocol's messages.
namespace cosearch::scenarios::server {

/// A request the protocol cannot accept (malformed bytes, bad JSON, a wrong field). The
/// message names the problem; the server sends it back as an error reply.
class ProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A parsed JSON document as a flat tape of nodes (pre-order). Reusable: parse() into the
/// same document again keeps its capacity, so a steady stream of requests allocates nothing.
class JsonDoc {
 public:
  enum class Kind : std::uint8_t { kNull, kBool, kNumber, kString, kArray, kObject };
  struct Node {
    Kind kind = Kind::kNull;
    bool boolean = false;
    double number = 0;
    std::uint32_t str_off = 0, str_len = 0;  ///< into the string pool (kString)
    std::uint32_t size = 0;                  ///< elements (kArray) or members (kObject)
    std::uint32_t end = 0;                   ///< one past the last node of this subtree
  };

  /// Parses `text` strictly (RFC 8259: one value, UTF-8, no trailing bytes, no duplicate
  /// object keys), at most `kMaxDepth` levels deep. Throws ProtocolError naming the problem
  /// and the byte offset.
  void parse(std::string_view text);

  static constexpr int kMaxDepth = 16;

  const Node& node(std::uint32_t i) const { return nodes_[i]; }
  std::string_view string(std::uint32_t i) const {
    return std::string_view(pool_).substr(nodes_[i].str_off, nodes_[i].str_len);
  }
  std::uint32_t node_count() const { return static_cast<std::uint32_t>(nodes_.size()); }

 private:
  friend class JsonParser;
  std::vector<Node> nodes_;
  std::string pool_;
};

/// A read-only handle on one value of a JsonDoc.
class JsonView {
 public:
  JsonView(const JsonDoc& doc, std::uint32_t index) : doc_{&doc}, index_{index} {}
  JsonDoc::Kind kind() const { return doc_->node(index_).kind; }
  bool is_object() const { return kind() == JsonDoc::Kind::kObject; }
  bool is_array() const { return kind() == JsonDoc::Kind::kArray; }
  bool is_string() const { return kind() == JsonDoc::Kind::kString; }
  bool is_number() const { return kind() == JsonDoc::Kind::kNumber; }
  bool is_bool() const { return kind() == JsonDoc::Kind::kBool; }
  double number() const { return doc_->node(index_).number; }
  bool boolean() const { return doc_->node(index_).boolean; }
  std::string_view string() const { return doc_->string(index_); }
  /// Elements of an array or members of an object.
  std::uint32_t size() const { return doc_->node(index_).size; }

  /// The member `key` of an object (false when absent or not an object).
  bool find(std::string_view key, JsonView& out) const;
  /// Element `i` of an array (i < size()).
  JsonView at(std::uint32_t i) const;
  /// Member `i` of an object: its key and value.
  std::string_view key_at(std::uint32_t i, JsonView& value) const;

  /// The value as an integer in [lo, hi]; throws ProtocolError naming `what` otherwise.
  std::int64_t integer(std::string_view what, std::int64_t lo, std::int64_t hi) const;

 private:
  const JsonDoc* doc_;
  std::uint32_t index_;
};

/// The one JSON writer of the project (analysis/json_writer.h), shared with the CLI's
/// `--json` lines.
using JsonWriter = analysis::JsonWriter;

}  // namespace cosearch::scenarios::server
