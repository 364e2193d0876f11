#pragma once
// The listening rules that `cosearch serve` and `cosearch view` share: loopback unless the user
// asks for more, since neither protocol has authentication, and a bounded idle timeout.
#include <string>

#include <boost/asio/ip/address.hpp>
#include <fmt/format.h>

#include "des/error.h"

namespace cosearch::scenarios {

/// The address for `--bind` ("localhost" is 127.0.0.1). Throws InputError when `bind` is not
/// an IP address, or is not a loopback one and `allow_remote` is false; `what` names the
/// unauthenticated thing in that message ("the protocol", "the view").
inline boost::asio::ip::address listen_address(const std::string& bind, bool allow_remote,
                                               const char* what) {
  boost::system::error_code ec;
  const std::string host = bind == "localhost" ? "127.0.0.1" : bind;
  const boost::asio::ip::address addr = boost::asio::ip::make_address(host, ec);
  if (ec) throw InputError("", "--bind", bind, "not an IP address");
  if (!addr.is_loopback() && !allow_remote) {
    throw InputError("", "--bind", bind,
                     fmt::format("not a loopback address: {} has no authentication; pass "
                                 "--allow-remote to serve other hosts",
                                 what));
  }
  return addr;
}

/// Throws InputError unless `seconds` (`--idle-timeout`) is in (0, 1e6].
inline void check_idle_timeout(double seconds) {
  if (!(seconds > 0) || seconds > 1e6) {
    throw InputError("", "--idle-timeout", fmt::format("{}", seconds),
                     "must be in (0, 1e6] seconds");
  }
}

}  // namespace cosearch::scenarios
