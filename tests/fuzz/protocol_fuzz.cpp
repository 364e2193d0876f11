// libFuzzer target for the `cosearch serve` message decoder and request dispatcher. Input: a
// byte stream of frames (u32 little-endian length + payload; the last one may be cut short),
// fed to a fresh Session on a small configuration (20-slot spectrum, 20-cycle search) as the
// server would. Bad input must become an error reply; every reply must itself decode; nothing
// may crash, hang or trip a sanitizer. Resets with scenario overrides are skipped: the
// scenario fuzzer covers those values, and some (a huge grid) are merely slow, not wrong.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "scenarios/server/session.h"

using namespace cosearch::scenarios::server;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const ServeConfig config = [] {
    ServeConfig c;
    c.overrides = {{"run.max_cycles", "20"}};
    c.spectrum_slots = 20;
    c.max_message = 1 << 16;
    return c;
  }();
  Session session(config);
  MessageWriter out;
  Message probe, reply;
  std::span<const std::uint8_t> in(data, size);
  for (int k = 0; k < 64 && in.size() >= 4; ++k) {
    std::uint32_t len;
    std::memcpy(&len, in.data(), 4);
    in = in.subspan(4);
    const std::size_t n = len < in.size() ? len : in.size();
    const auto payload = in.first(n);
    in = in.subspan(n);
    try {
      decode_message(payload, probe);
      JsonView v = probe.header();
      if (probe.type == MessageType::kReset &&
          (probe.header().find("overrides", v) ||
           (probe.header().find("slots", v) && (!v.is_number() || v.number() > 64)))) {
        continue;
      }
    } catch (const ProtocolError&) {
      // Handled by the session below like any other bad request.
    }
    const bool keep = session.handle(payload, out);
    decode_reply(out.frame().subspan(4), reply);  // throws (and the fuzzer reports) if invalid
    if (!keep) break;
  }
  return 0;
}
