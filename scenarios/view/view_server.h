#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace cosearch::scenarios::view {

class LiveFeed;

/// How the view server listens and what it refuses (the habits of `cosearch serve`).
struct ViewOptions {
  std::string bind = "127.0.0.1";  ///< an IPv4/IPv6 address, or "localhost"
  std::uint16_t port = 8080;       ///< 0 picks a free port (see ViewServer::port())
  bool allow_remote = false;       ///< needed to bind a non-loopback address
  double idle_timeout_s = 60;      ///< an HTTP connection silent this long is closed, > 0
  std::size_t max_request_bytes = 8192;  ///< request line + headers; larger: 431, close
  std::size_t max_ws_message = 256;      ///< largest WebSocket message from a page; larger: close
  std::size_t max_connections = 128;     ///< more at once are closed on accept
};

/// HTTP + WebSocket on Boost.Beast, read-only: GET / serves the page (compiled in), /ws
/// carries the run list, episode headers and frames (docs/VIEW.md). A replay server reads a
/// results database through its views; a live server follows a LiveFeed. One thread (the one
/// calling run()) serves every connection; each connection's failure ends that connection.
class ViewServer {
 public:
  /// A replay of `db_path` (opened read-only), or, with `live`, the run it watches (db_path
  /// may then be empty). Throws InputError for a bad address or options, std::system_error
  /// when the port cannot be bound, and the store's errors for a bad database.
  ViewServer(const ViewOptions& options, const std::string& db_path, LiveFeed* live);
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  std::uint16_t port() const;
  std::string address() const;
  /// "http://ADDRESS:PORT/".
  std::string url() const;

  /// Serves until stop() (or SIGINT/SIGTERM when `handle_signals`). Blocks.
  void run(bool handle_signals);
  /// Serves on a thread of its own until stop() (for `cosearch run --view`).
  void start_background();
  /// Stops accepting, drops the connections and ends run() or the background thread
  /// (thread-safe).
  void stop();
  /// Tells the live sessions that the feed has news (thread-safe; what LiveFeed's notify
  /// calls).
  void wake_live();

  std::size_t open_connections() const;
  std::uint64_t accepted_connections() const;
  /// WebSocket sessions opened so far.
  std::uint64_t websocket_sessions() const;

  struct Impl;  ///< opaque: the io context, the acceptor, the sessions

 private:
  std::unique_ptr<Impl> impl_;
};

/// The page: scenarios/view/page/index.html, embedded at build time.
std::string_view page_html();

}  // namespace cosearch::scenarios::view
