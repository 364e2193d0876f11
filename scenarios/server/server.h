#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "scenarios/server/session.h"

namespace cosearch::scenarios::server {

/// How `cosearch serve` listens.
struct ServerOptions {
  std::string bind = "127.0.0.1";  ///< an IPv4/IPv6 address, or "localhost"
  std::uint16_t port = 5555;       ///< 0 picks a free port (see Server::port())
  int threads = 2;                 ///< threads running the sessions, >= 1
  double idle_timeout_s = 300;     ///< a connection silent this long is closed, > 0
  bool allow_remote = false;       ///< needed to bind a non-loopback address
};

/// The TCP server: an acceptor and one Session per connection, each connection's work on its
/// own strand over a pool of `threads` threads (Boost.Asio, C++20 coroutines). Every
/// connection's failure ends that connection only.
class Server {
 public:
  /// Binds and listens. Throws InputError for a bad address, a non-loopback address without
  /// allow_remote, or bad options; std::system_error when the port cannot be bound.
  Server(const ServerOptions& options, ServeConfig config);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// The bound port (the chosen one when options.port was 0) and address.
  std::uint16_t port() const;
  std::string address() const;

  /// Serves until stop() (or SIGINT/SIGTERM when `handle_signals`). Blocks; runs the pool.
  void run(bool handle_signals);
  /// Stops accepting and ends run() (thread-safe; open connections are dropped).
  void stop();

  /// Connections open now, and accepted in total.
  std::size_t open_connections() const;
  std::uint64_t accepted_connections() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cosearch::scenarios::server
