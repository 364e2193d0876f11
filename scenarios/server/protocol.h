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
/// Version 2 adds compact steps: a payload whose header length is 0 has no JSON header but a
/// u32 kind and a fixed binary body (PROTOCOL.md, "Compact steps").
namespace cosearch::scenarios::server {

/// The newest protocol version this server speaks; it speaks every one from kMinProtocolVersion.
inline constexpr int kProtocolVersion = 2;
inline constexpr int kMinProtocolVersion = 1;
/// The first version with compact step requests and replies.
inline constexpr int kCompactVersion = 2;
/// The kind of a compact message (the u32 after the zero header length).
inline constexpr std::uint32_t kCompactStep = 1;
/// A compact step request: u32 0, u32 kind, then one i32 action per agent.
inline constexpr std::size_t kCompactRequestFixedBytes = 8;
/// A compact step reply's fixed part: u32 0, u32 kind, u32 flags, u32 info count, u64 step,
/// u32 num_agents, obs_dim, num_actions, state_dim; then f64 info, reward, obs, mask, state.
inline constexpr std::size_t kCompactReplyFixedBytes = 40;
inline constexpr std::uint32_t kCompactTerminated = 1, kCompactTruncated = 2;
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

/// The sizes of a compact step reply (its layout follows from them).
struct CompactStepSizes {
  std::uint32_t info = 0, agents = 0, obs_dim = 0, actions = 0, state_dim = 0;
  /// The payload's size in bytes (kCompactReplyFixedBytes + info, reward, obs, mask padded to
  /// 4 bytes, state).
  std::size_t payload_bytes() const;
};

/// A decoded request. Reusable: decode() into the same message keeps its capacity.
/// A compact message (protocol version 2) decodes to type kStep with `compact` set; its header
/// is the stub {"type":"step"}. A compact request has one array, "actions" (i32 [n]); a compact
/// reply has reward, obs, mask and state, and its flags, step and info below.
struct Message {
  MessageType type = MessageType::kHello;
  JsonDoc doc;
  std::vector<ArrayView> arrays;
  bool compact = false;
  std::uint32_t flags = 0;                  ///< compact reply: kCompactTerminated | kCompactTruncated
  std::uint64_t step = 0;                   ///< compact reply: the episode's step count
  std::span<const std::uint8_t> info_bytes; ///< compact reply: f64 info values
  std::size_t info_count() const { return info_bytes.size() / 8; }
  double info(std::size_t i) const;
  /// The header object.
  JsonView header() const { return JsonView(doc, 0); }
  /// The array named `name`, or nullptr.
  const ArrayView* array(std::string_view name) const;
};

/// Reads a frame's payload length from its 4-byte prefix.
std::uint32_t read_frame_length(std::span<const std::uint8_t, kFrameHeaderBytes> prefix);

/// Decodes one payload (without the frame prefix) into `out`. Throws ProtocolError naming the
/// problem: a truncated payload, a header that is not a JSON object, a missing or unknown
/// "type", an array entry with a bad name, dtype, shape or offset, or blob bytes out of bounds;
/// for a compact message (header length 0), a truncated one, an unknown kind or a body that is
/// not whole i32 actions. (Whether the session accepts a compact step is the Session's call.)
void decode_message(std::span<const std::uint8_t> payload, Message& out);
/// The same for a reply (clients and tests): any "type" string is accepted, `out.type` is
/// left unset; read the type from the header. A compact step reply's sizes must match its length.
void decode_reply(std::span<const std::uint8_t> payload, Message& out);

/// Builds one reply frame in reusable buffers:
/// (a compact reply instead: begin_compact(sizes) and fill the returned layout)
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

  /// Where a compact step reply's parts lie in the frame that begin_compact() sized.
  struct CompactStepReply {
    std::span<std::uint8_t> info;  ///< f64 values, possibly unaligned: write with memcpy
    std::span<float> reward, obs;
    std::span<std::uint8_t> mask;
    std::span<float> state;
  };
  /// Builds a compact step reply frame: writes its fixed part and the padding, and returns
  /// the parts for the caller to fill; frame() is then the reply.
  CompactStepReply begin_compact(const CompactStepSizes& sizes, std::uint32_t flags,
                                 std::uint64_t step);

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
