#include "scenarios/server/protocol.h"

#include <bit>
#include <cstring>

#include <fmt/format.h>

namespace cosearch::scenarios::server {

// The wire is little-endian and arrays are copied as bytes; a big-endian port would byte-swap.
static_assert(std::endian::native == std::endian::little, "the protocol assumes a little-endian host");

namespace {

std::uint32_t load_u32(const std::uint8_t* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
void store_u32(std::uint8_t* p, std::uint32_t v) { std::memcpy(p, &v, 4); }

bool parse_dtype(std::string_view s, DType& out) {
  if (s == "f32") {
    out = DType::kF32;
  } else if (s == "u8") {
    out = DType::kU8;
  } else if (s == "i32") {
    out = DType::kI32;
  } else {
    return false;
  }
  return true;
}

constexpr std::array<std::string_view, 4> kTypeNames = {"hello", "reset", "step", "close"};

}  // namespace

std::string_view dtype_name(DType d) {
  switch (d) {
    case DType::kF32: return "f32";
    case DType::kU8: return "u8";
    case DType::kI32: return "i32";
  }
  return "?";
}

std::size_t dtype_bytes(DType d) { return d == DType::kU8 ? 1 : 4; }

std::string_view message_type_name(MessageType t) { return kTypeNames[static_cast<std::size_t>(t)]; }

std::size_t ArrayView::elements() const {
  std::size_t n = 1;
  for (int k = 0; k < rank; ++k) n *= shape[static_cast<std::size_t>(k)];
  return n;
}

double Message::info(std::size_t i) const {
  double v;
  std::memcpy(&v, info_bytes.data() + 8 * i, 8);
  return v;
}

std::size_t CompactStepSizes::payload_bytes() const {
  const std::size_t n = agents;
  return kCompactReplyFixedBytes + 8 * std::size_t{info} + 4 * n + 4 * n * obs_dim +
         ((n * actions + 3) & ~std::size_t{3}) + 4 * std::size_t{state_dim};
}

const ArrayView* Message::array(std::string_view name) const {
  for (const ArrayView& a : arrays) {
    if (a.name == name) return &a;
  }
  return nullptr;
}

std::uint32_t read_frame_length(std::span<const std::uint8_t, kFrameHeaderBytes> prefix) {
  return load_u32(prefix.data());
}

namespace {

constexpr std::string_view kCompactStub = R"({"type":"step"})";

ArrayView view(std::string_view name, DType dtype, std::span<const std::uint8_t> bytes,
               std::initializer_list<std::uint32_t> shape) {
  ArrayView a;
  a.name = name;
  a.dtype = dtype;
  a.rank = static_cast<int>(shape.size());
  std::size_t k = 0;
  for (const std::uint32_t s : shape) a.shape[k++] = s;
  a.bytes = bytes;
  return a;
}

/// A payload with header length 0 (protocol version 2): u32 kind, then the kind's body.
void decode_compact(std::span<const std::uint8_t> payload, Message& out, bool request) {
  if (payload.size() < 8) {
    throw ProtocolError(fmt::format("truncated compact message: {} bytes, it starts with a zero "
                                    "header length and a 4-byte kind", payload.size()));
  }
  const std::uint32_t kind = load_u32(payload.data() + 4);
  if (kind != kCompactStep) {
    throw ProtocolError(fmt::format("unknown compact message kind {} (expected {}: step)", kind,
                                    kCompactStep));
  }
  out.doc.parse(kCompactStub);
  out.type = MessageType::kStep;
  out.compact = true;
  if (request) {
    const std::size_t body = payload.size() - kCompactRequestFixedBytes;
    if (body % 4 != 0) {
      throw ProtocolError(fmt::format("compact step: {} bytes of actions is not a whole number of "
                                      "i32 actions", body));
    }
    out.arrays.push_back(view("actions", DType::kI32, payload.subspan(kCompactRequestFixedBytes),
                              {static_cast<std::uint32_t>(body / 4)}));
    return;
  }
  if (payload.size() < kCompactReplyFixedBytes) {
    throw ProtocolError(fmt::format("truncated compact step reply: {} bytes, its fixed part has {}",
                                    payload.size(), kCompactReplyFixedBytes));
  }
  CompactStepSizes z;
  out.flags = load_u32(payload.data() + 8);
  z.info = load_u32(payload.data() + 12);
  std::memcpy(&out.step, payload.data() + 16, 8);
  z.agents = load_u32(payload.data() + 24);
  z.obs_dim = load_u32(payload.data() + 28);
  z.actions = load_u32(payload.data() + 32);
  z.state_dim = load_u32(payload.data() + 36);
  // Every size is at most the payload's (< 2^32 bytes), so each product below fits 64 bits once
  // its factors are checked against the payload.
  const std::size_t size = payload.size();
  const auto fits = [size](std::size_t a, std::size_t b) { return b == 0 || a <= size / b; };
  if (z.info > size || z.agents > size || z.obs_dim > size || z.actions > size ||
      z.state_dim > size || !fits(z.agents, z.obs_dim) || !fits(z.agents, z.actions) ||
      z.payload_bytes() != size) {
    throw ProtocolError(fmt::format("compact step reply: sizes (info {}, agents {}, obs {}, "
                                    "actions {}, state {}) do not match its {} bytes", z.info,
                                    z.agents, z.obs_dim, z.actions, z.state_dim, size));
  }
  const std::size_t n = z.agents;
  std::size_t off = kCompactReplyFixedBytes;
  out.info_bytes = payload.subspan(off, 8 * std::size_t{z.info});
  off += out.info_bytes.size();
  out.arrays.push_back(view("reward", DType::kF32, payload.subspan(off, 4 * n), {z.agents}));
  off += 4 * n;
  out.arrays.push_back(view("obs", DType::kF32, payload.subspan(off, 4 * n * z.obs_dim),
                            {z.agents, z.obs_dim}));
  off += 4 * n * z.obs_dim;
  out.arrays.push_back(view("mask", DType::kU8, payload.subspan(off, n * z.actions),
                            {z.agents, z.actions}));
  off += (n * z.actions + 3) & ~std::size_t{3};
  out.arrays.push_back(view("state", DType::kF32, payload.subspan(off, 4 * std::size_t{z.state_dim}),
                            {z.state_dim}));
}

void decode(std::span<const std::uint8_t> payload, Message& out, bool request) {
  out.arrays.clear();
  out.compact = false;
  out.flags = 0;
  out.step = 0;
  out.info_bytes = {};
  if (payload.size() < 4) {
    throw ProtocolError(fmt::format("truncated message: {} bytes, a payload starts with a 4-byte "
                                    "header length", payload.size()));
  }
  const std::uint32_t header_len = load_u32(payload.data());
  if (header_len == 0) {
    decode_compact(payload, out, request);
    return;
  }
  if (header_len > payload.size() - 4) {
    throw ProtocolError(fmt::format("truncated message: header length {} exceeds the {} bytes "
                                    "after the prefix", header_len, payload.size() - 4));
  }
  const std::string_view text(reinterpret_cast<const char*>(payload.data() + 4), header_len);
  const std::span<const std::uint8_t> blobs = payload.subspan(4 + std::size_t{header_len});
  out.doc.parse(text);
  const JsonView h = out.header();
  if (!h.is_object()) throw ProtocolError("the header must be a JSON object");
  JsonView type(out.doc, 0);
  if (!h.find("type", type) || !type.is_string()) {
    throw ProtocolError("the header has no \"type\" string");
  }
  bool known = !request;
  for (std::size_t k = 0; request && k < kTypeNames.size(); ++k) {
    if (type.string() == kTypeNames[k]) {
      out.type = static_cast<MessageType>(k);
      known = true;
    }
  }
  if (!known) {
    throw ProtocolError(fmt::format("unknown message type \"{}\" (expected hello, reset, step "
                                    "or close)", type.string()));
  }
  JsonView arrays(out.doc, 0);
  if (!h.find("arrays", arrays)) {
    if (!blobs.empty()) throw ProtocolError("blob bytes after the header but no \"arrays\" list");
    return;
  }
  if (!arrays.is_array()) throw ProtocolError("\"arrays\" must be a list");
  if (arrays.size() > kMaxArrays) {
    throw ProtocolError(fmt::format("too many arrays: {} (at most {})", arrays.size(), kMaxArrays));
  }
  for (std::uint32_t i = 0; i < arrays.size(); ++i) {
    const JsonView e = arrays.at(i);
    JsonView name = e, dtype = e, shape = e, offset = e;
    if (!e.is_object() || !e.find("name", name) || !name.is_string() || !e.find("dtype", dtype) ||
        !dtype.is_string() || !e.find("shape", shape) || !e.find("offset", offset)) {
      throw ProtocolError(fmt::format("arrays[{}] needs name, dtype, shape and offset", i));
    }
    ArrayView a;
    a.name = name.string();
    if (a.name.empty()) throw ProtocolError(fmt::format("arrays[{}] has an empty name", i));
    if (out.array(a.name)) throw ProtocolError(fmt::format("array \"{}\" appears twice", a.name));
    if (!parse_dtype(dtype.string(), a.dtype)) {
      throw ProtocolError(fmt::format("array \"{}\": unknown dtype \"{}\" (expected f32, u8 or "
                                      "i32)", a.name, dtype.string()));
    }
    if (!shape.is_array() || shape.size() > kMaxRank) {
      throw ProtocolError(fmt::format("array \"{}\": shape must be a list of at most {} sizes",
                                      a.name, kMaxRank));
    }
    a.rank = static_cast<int>(shape.size());
    // Every size is bounded by the payload (<= 4 GiB), so the product of four cannot overflow
    // 128 bits, and each step checks against the blob size so 64 bits suffice.
    std::uint64_t elems = 1;
    for (std::uint32_t d = 0; d < shape.size(); ++d) {
      const auto n = static_cast<std::uint32_t>(
          shape.at(d).integer(fmt::format("array \"{}\" shape[{}]", a.name, d), 0, 0xffffffffLL));
      a.shape[d] = n;
      elems *= n;
      if (elems > blobs.size()) elems = blobs.size() + 1;  // already too big: keep it so
    }
    const std::uint64_t bytes = elems * dtype_bytes(a.dtype);
    const auto off = static_cast<std::uint64_t>(
        offset.integer(fmt::format("array \"{}\" offset", a.name), 0, 0xffffffffLL));
    if (off % dtype_bytes(a.dtype) != 0) {
      throw ProtocolError(fmt::format("array \"{}\": offset {} is not a multiple of its element "
                                      "size", a.name, off));
    }
    if (off > blobs.size() || bytes > blobs.size() - off) {
      throw ProtocolError(fmt::format("array \"{}\": {} bytes at offset {} run past the {} blob "
                                      "bytes", a.name, bytes, off, blobs.size()));
    }
    a.bytes = blobs.subspan(off, bytes);
    out.arrays.push_back(a);
  }
}

}  // namespace

void decode_message(std::span<const std::uint8_t> payload, Message& out) {
  decode(payload, out, /*request=*/true);
}

void decode_reply(std::span<const std::uint8_t> payload, Message& out) {
  decode(payload, out, /*request=*/false);
}

// ---- MessageWriter --------------------------------------------------------------------------

MessageWriter::MessageWriter() : json_{header_} {
  header_.reserve(1024);
  entries_.resize(kMaxArrays);
  for (Entry& e : entries_) e.name.reserve(16);
}

void MessageWriter::begin(std::string_view type) {
  header_.clear();
  json_ = JsonWriter(header_);
  entry_count_ = 0;
  blobs_.clear();
  json_.begin_object().key("type").value(type);
}

std::span<std::uint8_t> MessageWriter::add(std::string_view name, DType dtype,
                                           std::initializer_list<std::uint32_t> shape) {
  if (entry_count_ >= kMaxArrays || shape.size() > kMaxRank) {
    throw std::logic_error("MessageWriter: too many arrays or dimensions");
  }
  Entry& e = entries_[entry_count_++];
  e.name.assign(name);
  e.dtype = dtype;
  e.rank = static_cast<int>(shape.size());
  std::size_t n = 1, k = 0;
  for (const std::uint32_t s : shape) {
    e.shape[k++] = s;
    n *= s;
  }
  // Every array starts on a 4-byte boundary so that clients can view it in place.
  const std::size_t off = (blobs_.size() + 3) & ~std::size_t{3};
  e.offset = off;
  blobs_.resize(off + n * dtype_bytes(dtype));
  return std::span<std::uint8_t>(blobs_).subspan(off);
}

std::span<float> MessageWriter::add_f32(std::string_view name,
                                        std::initializer_list<std::uint32_t> shape) {
  const auto b = add(name, DType::kF32, shape);
  return {reinterpret_cast<float*>(b.data()), b.size() / 4};
}

std::span<std::uint8_t> MessageWriter::add_u8(std::string_view name,
                                              std::initializer_list<std::uint32_t> shape) {
  return add(name, DType::kU8, shape);
}

std::span<std::int32_t> MessageWriter::add_i32(std::string_view name,
                                               std::initializer_list<std::uint32_t> shape) {
  const auto b = add(name, DType::kI32, shape);
  return {reinterpret_cast<std::int32_t*>(b.data()), b.size() / 4};
}

std::span<const std::uint8_t> MessageWriter::finish() {
  if (entry_count_ > 0) {
    json_.key("arrays").begin_array();
    for (std::size_t i = 0; i < entry_count_; ++i) {
      const Entry& e = entries_[i];
      json_.begin_object().key("name").value(std::string_view(e.name));
      json_.key("dtype").value(dtype_name(e.dtype)).key("shape").begin_array();
      for (int k = 0; k < e.rank; ++k) {
        json_.value(static_cast<std::int64_t>(e.shape[static_cast<std::size_t>(k)]));
      }
      json_.end_array().key("offset").value(static_cast<std::uint64_t>(e.offset)).end_object();
    }
    json_.end_array();
  }
  json_.end_object();
  // Pad the header with spaces (JSON whitespace) so the blobs start 4-byte aligned in the
  // payload: 4 + header_len is then a multiple of 4.
  while (header_.size() % 4 != 0) header_.push_back(' ');
  const std::size_t payload = 4 + header_.size() + blobs_.size();
  frame_.resize(kFrameHeaderBytes + payload);
  store_u32(frame_.data(), static_cast<std::uint32_t>(payload));
  store_u32(frame_.data() + 4, static_cast<std::uint32_t>(header_.size()));
  std::memcpy(frame_.data() + 8, header_.data(), header_.size());
  if (!blobs_.empty()) std::memcpy(frame_.data() + 8 + header_.size(), blobs_.data(), blobs_.size());
  return frame_;
}

MessageWriter::CompactStepReply MessageWriter::begin_compact(const CompactStepSizes& z,
                                                            std::uint32_t flags,
                                                            std::uint64_t step) {
  const std::size_t payload = z.payload_bytes();
  frame_.resize(kFrameHeaderBytes + payload);
  std::uint8_t* p = frame_.data() + kFrameHeaderBytes;
  store_u32(frame_.data(), static_cast<std::uint32_t>(payload));
  store_u32(p, 0);
  store_u32(p + 4, kCompactStep);
  store_u32(p + 8, flags);
  store_u32(p + 12, z.info);
  std::memcpy(p + 16, &step, 8);
  store_u32(p + 24, z.agents);
  store_u32(p + 28, z.obs_dim);
  store_u32(p + 32, z.actions);
  store_u32(p + 36, z.state_dim);
  const std::size_t n = z.agents;
  // The payload starts 4 bytes into the frame and every f32 part at a multiple of 4 in it.
  auto floats = [&](std::size_t off, std::size_t count) {
    return std::span<float>(reinterpret_cast<float*>(p + off), count);
  };
  CompactStepReply r;
  std::size_t off = kCompactReplyFixedBytes;
  r.info = std::span<std::uint8_t>(p + off, 8 * std::size_t{z.info});
  off += r.info.size();
  r.reward = floats(off, n);
  off += 4 * n;
  r.obs = floats(off, n * z.obs_dim);
  off += 4 * n * z.obs_dim;
  r.mask = std::span<std::uint8_t>(p + off, n * z.actions);
  const std::size_t padded = (n * z.actions + 3) & ~std::size_t{3};
  std::memset(p + off + r.mask.size(), 0, padded - r.mask.size());
  off += padded;
  r.state = floats(off, z.state_dim);
  return r;
}

std::span<const std::uint8_t> MessageWriter::error(std::string_view what, bool fatal) {
  begin("error");
  json_.key("error").value(what).key("fatal").value(fatal);
  return finish();
}

}  // namespace cosearch::scenarios::server
