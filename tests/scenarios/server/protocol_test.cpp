#include "scenarios/server/protocol.h"

#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace cosearch::scenarios::server {
namespace {

// A request payload (no frame prefix) from header text and blob bytes.
std::vector<std::uint8_t> payload(const std::string& header, const std::vector<std::uint8_t>& blobs = {}) {
  std::vector<std::uint8_t> p(4 + header.size());
  const auto n = static_cast<std::uint32_t>(header.size());
  std::memcpy(p.data(), &n, 4);
  std::memcpy(p.data() + 4, header.data(), header.size());
  p.insert(p.end(), blobs.begin(), blobs.end());
  return p;
}

std::string decode_error(const std::vector<std::uint8_t>& p) {
  Message m;
  try {
    decode_message(p, m);
  } catch (const ProtocolError& e) {
    return e.what();
  }
  return "";
}

TEST(Json, ParsesNestedValuesEscapesAndNumbers) {
  JsonDoc doc;
  doc.parse(R"( {"a": [1, -2.5e3, true, null], "s": "x\"\u00e9\ud83d\ude00", "o": {"k": false}} )");
  const JsonView root(doc, 0);
  ASSERT_TRUE(root.is_object());
  EXPECT_EQ(root.size(), 3u);
  JsonView a = root, s = root, o = root, k = root;
  ASSERT_TRUE(root.find("a", a));
  ASSERT_EQ(a.size(), 4u);
  EXPECT_EQ(a.at(0).number(), 1.0);
  EXPECT_EQ(a.at(1).number(), -2500.0);
  EXPECT_TRUE(a.at(2).boolean());
  EXPECT_EQ(a.at(3).kind(), JsonDoc::Kind::kNull);
  ASSERT_TRUE(root.find("s", s));
  // x, ", é (2 bytes), U+1F600 (4 bytes) from a surrogate pair.
  EXPECT_EQ(s.string(), "x\"\xc3\xa9\xf0\x9f\x98\x80");
  ASSERT_TRUE(root.find("o", o));
  ASSERT_TRUE(o.find("k", k));
  EXPECT_FALSE(k.boolean());
  EXPECT_FALSE(root.find("missing", k));
}

TEST(Json, RejectsMalformedText) {
  JsonDoc doc;
  for (const char* bad : {"", "{", "{\"a\":}", "{\"a\":1,}", "[1 2]", "{\"a\":1} x", "01", "1.",
                          "\"\\x\"", "\"\x01\"", "{\"a\":1,\"a\":2}", "\"\\ud800\"", "\"\xc0\xaf\"",
                          "nul", "1e999", "{a:1}"}) {
    EXPECT_THROW(doc.parse(bad), ProtocolError) << bad;
  }
}

TEST(Json, RejectsNestingDeeperThanTheLimit) {
  JsonDoc doc;
  EXPECT_NO_THROW(doc.parse(std::string(16, '[') + std::string(16, ']')));
  EXPECT_THROW(doc.parse(std::string(17, '[') + std::string(17, ']')), ProtocolError);
}

TEST(Json, WriterOutputReadsBackToTheSameValues) {
  std::string text;
  JsonWriter w(text);
  w.begin_object().key("x").value(0.1).key("n").value(std::int64_t{-3}).key("s").value("a\"b\n");
  w.key("l").begin_array().value(true).null().end_array().end_object();
  EXPECT_EQ(text, R"({"x":0.1,"n":-3,"s":"a\"b\n","l":[true,null]})");
  JsonDoc doc;
  doc.parse(text);
  JsonView x(doc, 0), s(doc, 0);
  ASSERT_TRUE(JsonView(doc, 0).find("x", x));
  EXPECT_EQ(x.number(), 0.1);  // shortest round-trip text
  ASSERT_TRUE(JsonView(doc, 0).find("s", s));
  EXPECT_EQ(s.string(), "a\"b\n");
}

TEST(Protocol, EncodedMessageDecodesToTheSameArrays) {
  MessageWriter w;
  w.begin("step");
  w.header().key("terminated").value(false);
  auto obs = w.add_f32("obs", {2, 3});
  for (std::size_t k = 0; k < obs.size(); ++k) obs[k] = 0.5f * static_cast<float>(k);
  auto mask = w.add_u8("mask", {2, 5});
  for (std::size_t k = 0; k < mask.size(); ++k) mask[k] = static_cast<std::uint8_t>(k % 2);
  auto ids = w.add_i32("ids", {3});
  ids[0] = -1, ids[1] = 7, ids[2] = 1 << 30;
  const auto frame = w.finish();

  // Frame = u32 length + payload; the blobs start 4-byte aligned within the payload.
  const std::uint32_t len = read_frame_length(frame.first<4>());
  ASSERT_EQ(len + 4, frame.size());
  std::uint32_t hlen;
  std::memcpy(&hlen, frame.data() + 4, 4);
  EXPECT_EQ((4 + hlen) % 4, 0u);

  // The writer's own reply types are not requests; decode it as a "step" request would be.
  Message m;
  decode_message(frame.subspan(4), m);
  EXPECT_EQ(m.type, MessageType::kStep);
  ASSERT_EQ(m.arrays.size(), 3u);
  const ArrayView* o = m.array("obs");
  ASSERT_NE(o, nullptr);
  EXPECT_EQ(o->dtype, DType::kF32);
  EXPECT_EQ(o->rank, 2);
  EXPECT_EQ(o->shape[0], 2u);
  EXPECT_EQ(o->shape[1], 3u);
  ASSERT_EQ(o->bytes.size(), 24u);
  float f[6];
  std::memcpy(f, o->bytes.data(), 24);
  EXPECT_EQ(f[5], 2.5f);
  const ArrayView* mk = m.array("mask");
  ASSERT_NE(mk, nullptr);
  EXPECT_EQ(mk->bytes.size(), 10u);
  EXPECT_EQ(mk->bytes[3], 1);
  const ArrayView* id = m.array("ids");
  ASSERT_NE(id, nullptr);
  std::int32_t v[3];
  std::memcpy(v, id->bytes.data(), 12);
  EXPECT_EQ(v[0], -1);
  EXPECT_EQ(v[2], 1 << 30);
  // The u8 mask (10 bytes at 24) pads to 36 so the i32 array is aligned.
  EXPECT_EQ(id->bytes.data() - o->bytes.data(), 36);
}

TEST(Protocol, WriterReusesItsBuffersAcrossMessages) {
  MessageWriter w;
  w.begin("a");
  w.add_f32("x", {100});
  const auto first = w.finish();
  const auto* data = first.data();
  w.begin("a");
  w.add_f32("x", {100});
  EXPECT_EQ(w.finish().data(), data);
}

TEST(Protocol, ErrorReplyNamesTheProblem) {
  MessageWriter w;
  const auto frame = w.error("step before reset", true);
  const std::string text(reinterpret_cast<const char*>(frame.data()) + 8, frame.size() - 8);
  EXPECT_NE(text.find(R"("type":"error","error":"step before reset","fatal":true)"),
            std::string::npos);
}

TEST(Protocol, DecoderRejectsTruncatedPayloads) {
  EXPECT_NE(decode_error({1, 0}).find("truncated"), std::string::npos);
  auto p = payload(R"({"type":"hello"})");
  p.pop_back();  // header length now exceeds the bytes
  EXPECT_NE(decode_error(p).find("truncated"), std::string::npos);
}

TEST(Protocol, DecoderRejectsBadJsonAndNonObjects) {
  EXPECT_NE(decode_error(payload(R"({"type":"hello")")).find("bad JSON"), std::string::npos);
  EXPECT_NE(decode_error(payload("[1]")).find("must be a JSON object"), std::string::npos);
  EXPECT_NE(decode_error(payload(R"({"t":1})")).find("no \"type\""), std::string::npos);
}

TEST(Protocol, DecoderRejectsUnknownMessageTypes) {
  EXPECT_NE(decode_error(payload(R"({"type":"launch"})")).find("unknown message type \"launch\""),
            std::string::npos);
}

TEST(Protocol, DecoderRejectsWrongDtypeShapeAndOffsets) {
  const std::vector<std::uint8_t> eight(8, 0);
  auto arr = [&](const std::string& entry) {
    return decode_error(payload(R"({"type":"step","arrays":[)" + entry + "]}", eight));
  };
  EXPECT_EQ(arr(R"({"name":"a","dtype":"f32","shape":[2],"offset":0})"), "");
  EXPECT_NE(arr(R"({"name":"a","dtype":"f64","shape":[1],"offset":0})").find("unknown dtype"),
            std::string::npos);
  EXPECT_NE(arr(R"({"name":"a","dtype":"f32","shape":[3],"offset":0})").find("run past"),
            std::string::npos);
  EXPECT_NE(arr(R"({"name":"a","dtype":"f32","shape":[1,1,1,1,1],"offset":0})").find("shape"),
            std::string::npos);
  EXPECT_NE(arr(R"({"name":"a","dtype":"f32","shape":[-1],"offset":0})").find("shape[0]"),
            std::string::npos);
  EXPECT_NE(arr(R"({"name":"a","dtype":"f32","shape":[1.5],"offset":0})").find("shape[0]"),
            std::string::npos);
  EXPECT_NE(arr(R"({"name":"a","dtype":"f32","shape":[1],"offset":2})").find("multiple"),
            std::string::npos);
  EXPECT_NE(arr(R"({"name":"a","dtype":"u8","shape":[1],"offset":8})").find("run past"),
            std::string::npos);
  // Sizes whose product overflows 64 bits must still be caught.
  EXPECT_NE(arr(R"({"name":"a","dtype":"f32","shape":[4294967295,4294967295,4294967295],"offset":0})")
                .find("run past"),
            std::string::npos);
  EXPECT_NE(arr(R"({"name":"a","dtype":"u8","shape":[1],"offset":0},{"name":"a","dtype":"u8","shape":[1],"offset":1})")
                .find("twice"),
            std::string::npos);
  EXPECT_NE(arr(R"({"name":"a"})").find("needs name, dtype, shape and offset"), std::string::npos);
  EXPECT_NE(decode_error(payload(R"({"type":"step"})", eight)).find("no \"arrays\""),
            std::string::npos);
}

// ---- compact steps (protocol version 2) ----------------------------------------------------

std::vector<std::uint8_t> compact_request(std::uint32_t kind,
                                          const std::vector<std::int32_t>& actions) {
  std::vector<std::uint8_t> p(8 + 4 * actions.size());
  const std::uint32_t fixed[2] = {0, kind};
  std::memcpy(p.data(), fixed, 8);
  // An empty vector's data() may be null, which memcpy must not see even for 0 bytes.
  if (!actions.empty()) std::memcpy(p.data() + 8, actions.data(), 4 * actions.size());
  return p;
}

TEST(Protocol, CompactStepRequestDecodesToItsActions) {
  Message m;
  const auto p = compact_request(kCompactStep, {3, 0, -5});  // the views point into it
  decode_message(p, m);
  EXPECT_EQ(m.type, MessageType::kStep);
  EXPECT_TRUE(m.compact);
  ASSERT_EQ(m.arrays.size(), 1u);
  const ArrayView* a = m.array("actions");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->dtype, DType::kI32);
  ASSERT_EQ(a->shape[0], 3u);
  std::int32_t v[3];
  std::memcpy(v, a->bytes.data(), 12);
  EXPECT_EQ(v[0], 3);
  EXPECT_EQ(v[2], -5);
  // The header is a stub a reader can still query.
  JsonView t = m.header();
  ASSERT_TRUE(m.header().find("type", t));
  EXPECT_EQ(t.string(), "step");
  // A JSON message decoded into the same Message is no longer compact.
  const std::string h = R"({"type":"hello"})";
  decode_message(payload(h), m);
  EXPECT_FALSE(m.compact);
  EXPECT_TRUE(m.arrays.empty());
}

TEST(Protocol, DecoderRejectsBadCompactMessages) {
  EXPECT_NE(decode_error({0, 0, 0, 0}).find("truncated compact message"), std::string::npos);
  EXPECT_NE(decode_error(compact_request(7, {1})).find("unknown compact message kind 7"),
            std::string::npos);
  auto p = compact_request(kCompactStep, {1, 2});
  p.pop_back();
  EXPECT_NE(decode_error(p).find("not a whole number of i32 actions"), std::string::npos);
  EXPECT_EQ(decode_error(compact_request(kCompactStep, {})), "");  // the session counts them
}

TEST(Protocol, CompactStepReplyRoundTripsThroughTheDecoder) {
  MessageWriter w;
  const CompactStepSizes z{.info = 2, .agents = 3, .obs_dim = 4, .actions = 5, .state_dim = 6};
  auto r = w.begin_compact(z, kCompactTruncated, 41);
  const double info[2] = {0.25, 7};
  std::memcpy(r.info.data(), info, 16);
  for (std::size_t i = 0; i < r.reward.size(); ++i) r.reward[i] = float(i) + 0.5f;
  for (std::size_t i = 0; i < r.obs.size(); ++i) r.obs[i] = float(i);
  for (std::size_t i = 0; i < r.mask.size(); ++i) r.mask[i] = std::uint8_t(i % 2);
  for (std::size_t i = 0; i < r.state.size(); ++i) r.state[i] = -float(i);
  const auto frame = w.frame();
  ASSERT_EQ(frame.size(), 4 + z.payload_bytes());
  // 40 fixed + 16 info + 12 reward + 48 obs + 15 mask padded to 16 + 24 state.
  EXPECT_EQ(z.payload_bytes(), 40u + 16 + 12 + 48 + 16 + 24);
  Message m;
  decode_reply(frame.subspan(4), m);
  EXPECT_TRUE(m.compact);
  EXPECT_EQ(m.flags, kCompactTruncated);
  EXPECT_EQ(m.step, 41u);
  ASSERT_EQ(m.info_count(), 2u);
  EXPECT_EQ(m.info(0), 0.25);
  EXPECT_EQ(m.info(1), 7.0);
  const ArrayView* obs = m.array("obs");
  ASSERT_NE(obs, nullptr);
  EXPECT_EQ(obs->rank, 2);
  EXPECT_EQ(obs->shape[0], 3u);
  EXPECT_EQ(obs->shape[1], 4u);
  float o[12];
  std::memcpy(o, obs->bytes.data(), 48);
  EXPECT_EQ(o[11], 11.0f);
  const ArrayView* mask = m.array("mask");
  ASSERT_NE(mask, nullptr);
  EXPECT_EQ(mask->bytes.size(), 15u);
  EXPECT_EQ(mask->bytes[1], 1);
  EXPECT_EQ(frame[4 + 40 + 16 + 12 + 48 + 15], 0);  // the padding is zero
  const ArrayView* state = m.array("state");
  ASSERT_NE(state, nullptr);
  float st[6];
  std::memcpy(st, state->bytes.data(), 24);
  EXPECT_EQ(st[5], -5.0f);
  ASSERT_NE(m.array("reward"), nullptr);
}

TEST(Protocol, CompactReplyWhoseSizesDoNotMatchItsLengthIsRejected) {
  MessageWriter w;
  w.begin_compact({.info = 1, .agents = 2, .obs_dim = 3, .actions = 4, .state_dim = 5}, 0, 1);
  std::vector<std::uint8_t> p(w.frame().begin() + 4, w.frame().end());
  Message m;
  EXPECT_NO_THROW(decode_reply(p, m));
  auto bad = p;
  bad.pop_back();
  EXPECT_THROW(decode_reply(bad, m), ProtocolError);
  bad = p;
  const std::uint32_t huge = 0xffffffffu;
  std::memcpy(bad.data() + 24, &huge, 4);  // agents
  std::memcpy(bad.data() + 28, &huge, 4);  // obs_dim: the product must not wrap around
  EXPECT_THROW(decode_reply(bad, m), ProtocolError);
  EXPECT_THROW(decode_reply(std::vector<std::uint8_t>(p.begin(), p.begin() + 20), m),
               ProtocolError);
}

}  // namespace
}  // namespace cosearch::scenarios::server
