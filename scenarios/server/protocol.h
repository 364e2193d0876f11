#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "scenarios/server/json.h"

/// The framing and message layout of `cosearch serve` (PROTOCOL.md):
///   frame   = u32 payload_len (little-endian) + payload
///   payload = u32 header_len + header (UTF-8 JSON object) + blobs
/// The header's "arrays" list names each blob: {"name", "dtype" ("f32"|"u8"|"i32"),
/// "shape": [...], "offset": byte offset into the blobs}. Arrays are packed little-endian.
namespace cosearch::scenarios::server {

inline constexpr int kProtocolVersion = 1;
/// Bytes of the frame's length prefix.
inline constexpr std::size_t kFrameHeaderBytes = 4;
/// The default bound on a frame's payload (1 MiB).
inline constexpr std::size_t kDefaultMaxMessage = std::size_t{1} << 20;
/// At most this many arrays in one message, of at most kMaxRank dimensions.
inline constexpr std::size_t kMaxArrays = 16;
inline constexpr int kMaxRank = 4;

enum class DType : std::uint8_t { kF32, kU8, kI32 };
std::string_view dtype_name(DType d);
std::size_t dtype_bytes(DType d);

enum class MessageType : std::uint8_t { kHello, kReset, kStep, kClose };
std::string_view message_type_name(MessageType t);

/// One array of a decoded message: a view into the payload (valid while the payload lives).
struct ArrayView {
  std::string_view name;
  DType dtype = DType::kF32;
  int rank = 0;
  std::array<std::uint32_t, kMaxRank> shape{};
  std::span<const std::uint8_t> bytes;
  std::size_t elements() const;
};

/// A decoded request. Reusable: decode() into the same message keeps its capacity.
struct Message {
  MessageType type = MessageType::kHello;
  JsonDoc doc;
  std::vector<ArrayView> arrays;
  /// The header object.
  JsonView header() const { return JsonView(doc, 0); }
  /// The array named `name`, or nullptr.
  const ArrayView* array(std::string_view name) const;
};

/// Reads a frame's payload length from its 4-byte prefix.
std::uint32_t read_frame_length(std::span<const std::uint8_t, kFrameHeaderBytes> prefix);

/// Decodes one payload (without the frame prefix) into `out`. Throws ProtocolError naming the
/// problem: a truncated payload, a header that is not a JSON object, a missing or unknown
/// "type", an array entry with a bad name, dtype, shape or offset, or blob bytes out of bounds.
void decode_message(std::span<const std::uint8_t> payload, Message& out);
/// The same for a reply (clients and tests): any "type" string is accepted, `out.type` is
/// left unset; read the type from the header.
void decode_reply(std::span<const std::uint8_t> payload, Message& out);

/// Builds one reply frame in reusable buffers:
///   w.begin("step"); w.header().key("terminated").value(false);
///   auto obs = w.add_f32("obs", {4, 6}); ... fill obs ...; auto frame = w.finish();
/// A span from add_*() is valid until the next add_*() or finish().
class MessageWriter {
 public:
  MessageWriter();
  /// Starts a message of type `type` (a reply type such as "step" or "error").
  void begin(std::string_view type);
  /// Writer for further header members (between begin() and finish()).
  JsonWriter& header() { return json_; }
  std::span<float> add_f32(std::string_view name, std::initializer_list<std::uint32_t> shape);
  std::span<std::uint8_t> add_u8(std::string_view name, std::initializer_list<std::uint32_t> shape);
  std::span<std::int32_t> add_i32(std::string_view name,
                                  std::initializer_list<std::uint32_t> shape);
  /// Closes the header and returns the whole frame (length prefix included).
  std::span<const std::uint8_t> finish();

  /// The frame that the last finish() or error() built.
  std::span<const std::uint8_t> frame() const { return frame_; }

  /// A complete error reply, `{"type":"error","error":what,"fatal":fatal}`.
  std::span<const std::uint8_t> error(std::string_view what, bool fatal);

 private:
  std::span<std::uint8_t> add(std::string_view name, DType dtype,
                              std::initializer_list<std::uint32_t> shape);
  struct Entry {
    std::string name;
    DType dtype;
    int rank;
    std::array<std::uint32_t, kMaxRank> shape;
    std::size_t offset;
  };
  std::string header_;
  JsonWriter json_;
  std::vector<Entry> entries_;
  std::size_t entry_count_ = 0;
  std::vector<std::uint8_t> blobs_;
  std::vector<std::uint8_t> frame_;
};

}  // namespace cosearch::scenarios::server
