#include "scenarios/view/view_server.h"

#include <atomic>
#include <chrono>
#include <csignal>
#include <deque>
#include <list>
#include <map>
#include <sstream>
#include <thread>
#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it

#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/redirect_error.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <fmt/format.h>

#include "analysis/store.h"
#include "des/error.h"
#include "scenarios/config/listen.h"
#include "scenarios/view/episode.h"
#include "scenarios/view/live_feed.h"

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using asio::ip::tcp;

namespace cosearch::scenarios::view {
namespace {

using Clock = std::chrono::steady_clock;

/// Frames per `frames` request at most (a reply stays under ~100 KB).
constexpr std::int64_t kMaxFramesPerRequest = 64;
/// Messages queued for one page before it counts as not reading and is closed.
constexpr std::size_t kMaxQueued = 64;
/// Episodes kept loaded for replay (least recently used dropped first).
constexpr std::size_t kEpisodeCache = 8;

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

/// A page's request: "runs", "open RUN EPISODE", "frames FROM COUNT", "follow". Anything
/// else (extra words, non-digits, numbers out of range) is malformed.
struct Request {
  enum class Kind { kRuns, kOpen, kFrames, kFollow } kind;
  std::int64_t a = 0, b = 0;
};

std::optional<std::int64_t> parse_int(std::string_view s) {
  if (s.empty() || s.size() > 12) return std::nullopt;
  std::size_t i = 0;
  bool neg = false;
  if (s[0] == '-') {
    neg = true;
    i = 1;
    if (s.size() == 1) return std::nullopt;
  }
  std::int64_t v = 0;
  for (; i < s.size(); ++i) {
    if (s[i] < '0' || s[i] > '9') return std::nullopt;
    v = v * 10 + (s[i] - '0');
  }
  return neg ? -v : v;
}

std::optional<Request> parse_request(std::string_view text) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < text.size()) {
    if (text[i] == ' ') {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < text.size() && text[j] != ' ') ++j;
    words.push_back(text.substr(i, j - i));
    i = j;
    if (words.size() > 3) return std::nullopt;
  }
  if (words.empty()) return std::nullopt;
  if (words[0] == "runs" && words.size() == 1) return Request{Request::Kind::kRuns};
  if (words[0] == "follow" && words.size() == 1) return Request{Request::Kind::kFollow};
  if (words.size() != 3) return std::nullopt;
  const auto a = parse_int(words[1]), b = parse_int(words[2]);
  if (!a || !b) return std::nullopt;
  if (words[0] == "open") return Request{Request::Kind::kOpen, *a, *b};
  if (words[0] == "frames" && *b >= 1 && *b <= kMaxFramesPerRequest && *a >= 0) {
    return Request{Request::Kind::kFrames, *a, *b};
  }
  return std::nullopt;
}

std::string error_json(std::string_view what) {
  std::string out = "{\"type\":\"error\",\"error\":\"";
  for (const char c : what) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out + "\"}";
}

}  // namespace

/// One page over WebSocket: a reader coroutine (requests in) and a writer (replies and live
/// frames out), both on the server's single thread, so they share state without locks.
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(websocket::stream<beast::tcp_stream> ws, ViewServer::Impl& server);
  ~WsSession();

  void start();
  void wake() { wake_.cancel(); }
  void close_now() {
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().close(ec);
    wake_.cancel();
  }

 private:
  asio::awaitable<void> reader();
  asio::awaitable<void> writer();
  void handle(std::string_view text);
  void push(std::string message);
  void live_news();

  websocket::stream<beast::tcp_stream> ws_;
  asio::steady_timer wake_;
  ViewServer::Impl& server_;
  std::deque<std::string> out_;
  bool done_ = false;
  bool fatal_ = false;  ///< close with a policy error after the queue drains
  std::shared_ptr<const EpisodeData> episode_;
  // Following a live run:
  bool follow_ = false;
  std::int64_t live_episode_ = -1;
  std::size_t live_sent_ = 0;
  bool live_header_sent_ = false, live_end_sent_ = false, live_finish_sent_ = false;
  std::uint64_t live_version_ = ~std::uint64_t{0};
};

struct ViewServer::Impl {
  ViewOptions options;
  std::unique_ptr<analysis::Store> store;
  LiveFeed* live = nullptr;
  // Declared before the context: the sessions it destroys last still count themselves out.
  std::atomic<std::size_t> open{0};
  std::atomic<std::uint64_t> accepted{0}, ws_sessions{0};
  std::atomic<bool> stopping{false};
  asio::io_context ctx{1};
  asio::executor_work_guard<asio::io_context::executor_type> work{asio::make_work_guard(ctx)};
  tcp::acceptor acceptor{ctx};
  std::list<std::weak_ptr<WsSession>> sessions;  // the io thread's only
  std::list<std::pair<std::pair<std::int64_t, std::int64_t>, std::shared_ptr<const EpisodeData>>>
      cache;
  std::thread thread;

  /// A stored episode, from the cache or the database; throws InputError when absent.
  std::shared_ptr<const EpisodeData> episode(std::int64_t run, std::int64_t ep) {
    for (auto it = cache.begin(); it != cache.end(); ++it) {
      if (it->first == std::pair{run, ep}) {
        cache.splice(cache.begin(), cache, it);
        return cache.front().second;
      }
    }
    auto data = std::make_shared<const EpisodeData>(load_episode(*store, run, ep));
    cache.emplace_front(std::pair{run, ep}, data);
    if (cache.size() > kEpisodeCache) cache.pop_back();
    return data;
  }

  std::int64_t latest_run() {
    const auto t = store->query("SELECT max(run_id) FROM run_list WHERE status = 'done'");
    if (t.rows.empty()) return -1;
    if (const auto* i = std::get_if<std::int64_t>(&t.rows[0][0])) return *i;
    return -1;
  }

  asio::awaitable<void> accept_loop();
  asio::awaitable<void> http_session(tcp::socket socket);
  void wake_all() {
    for (auto it = sessions.begin(); it != sessions.end();) {
      if (auto s = it->lock()) {
        s->wake();
        ++it;
      } else {
        it = sessions.erase(it);
      }
    }
  }
};

WsSession::WsSession(websocket::stream<beast::tcp_stream> ws, ViewServer::Impl& server)
    : ws_{std::move(ws)}, wake_{ws_.get_executor()}, server_{server} {
  ++server_.open;
}
WsSession::~WsSession() { --server_.open; }

void WsSession::start() {
  ++server_.ws_sessions;
  server_.sessions.push_back(weak_from_this());
  auto self = shared_from_this();
  asio::co_spawn(ws_.get_executor(), [self] { return self->reader(); }, asio::detached);
  asio::co_spawn(ws_.get_executor(), [self] { return self->writer(); }, asio::detached);
}

void WsSession::push(std::string message) {
  if (out_.size() >= kMaxQueued) {
    // The page asks faster than it reads: it is misbehaving; drop it.
    done_ = true;
    close_now();
    return;
  }
  out_.push_back(std::move(message));
  wake();
}

void WsSession::handle(std::string_view text) {
  const std::optional<Request> req = parse_request(text);
  if (!req) {
    push(error_json("malformed request (expected: runs | open RUN EPISODE | frames FROM COUNT "
                    "| follow): closing"));
    fatal_ = true;
    return;
  }
  try {
    switch (req->kind) {
      case Request::Kind::kRuns:
        if (server_.store) {
          push(runs_json(*server_.store));
        } else {
          auto l = server_.live->lock();
          push(fmt::format("{{\"type\":\"runs\",\"live\":true,\"episodes\":{},\"runs\":[]}}",
                           server_.live->episodes().size()));
        }
        break;
      case Request::Kind::kOpen: {
        follow_ = false;
        if (server_.store) {
          const std::int64_t run = req->a < 0 ? server_.latest_run() : req->a;
          episode_ = server_.episode(run, req->b);
        } else {
          auto l = server_.live->lock();
          const auto& eps = server_.live->episodes();
          if (req->b < 0 || req->b >= static_cast<std::int64_t>(eps.size())) {
            push(error_json(fmt::format("the live run has no episode {} yet", req->b)));
            break;
          }
          episode_ = std::make_shared<const EpisodeData>(*eps[static_cast<std::size_t>(req->b)]);
        }
        push(header_json(*episode_, /*live=*/false));
        break;
      }
      case Request::Kind::kFrames:
        if (!episode_) {
          push(error_json("frames before open"));
          break;
        }
        push(frames_json(*episode_, req->a, req->b));
        break;
      case Request::Kind::kFollow:
        if (!server_.live) {
          push(error_json("not a live run: use open RUN EPISODE"));
          break;
        }
        follow_ = true;
        live_episode_ = -1;
        live_version_ = ~std::uint64_t{0};
        live_finish_sent_ = false;
        wake();
        break;
    }
  } catch (const InputError& e) {
    push(error_json(e.what()));
  } catch (const analysis::StoreError& e) {
    push(error_json(e.what()));
  }
}

// What a following page has not seen yet: a header for a new episode, then its new frames
// (in chunks), then "end" when the episode is over and "finished" when the run is.
void WsSession::live_news() {
  LiveFeed& feed = *server_.live;
  auto l = feed.lock();
  if (feed.version() == live_version_) return;
  live_version_ = feed.version();
  const auto& eps = feed.episodes();
  if (eps.empty()) return;
  const EpisodeData& ep = *eps.back();
  if (ep.episode != live_episode_) {
    live_episode_ = ep.episode;
    live_sent_ = 0;
    live_header_sent_ = live_end_sent_ = false;
  }
  if (!live_header_sent_) {
    if (ep.initial_p.empty() && ep.cycles.empty() && !ep.complete) return;
    EpisodeData head = ep;  // the header carries no cycles: frames follow
    head.cycles.clear();
    out_.push_back(header_json(head, /*live=*/true));
    live_header_sent_ = true;
  }
  while (live_sent_ < ep.cycles.size() && out_.size() < kMaxQueued / 2) {
    const auto from = static_cast<std::int64_t>(live_sent_) + 1;
    out_.push_back(frames_json(ep, from, kMaxFramesPerRequest));
    live_sent_ = std::min(ep.cycles.size(), live_sent_ + kMaxFramesPerRequest);
  }
  if (live_sent_ < ep.cycles.size()) {
    live_version_ = ~std::uint64_t{0};  // more to send once the queue drains
    return;
  }
  if (ep.complete && !live_end_sent_) {
    std::string targets;
    for (std::size_t k = 0; k < ep.targets.size(); ++k) {
      targets += fmt::format("{}[{},{},{}]", k ? "," : "", ep.targets[k].x, ep.targets[k].y,
                             ep.targets[k].found);
    }
    out_.push_back(fmt::format("{{\"type\":\"end\",\"episode\":{},\"cycles\":{},\"targets\":[{}]}}",
                               ep.episode, ep.cycles.size(), targets));
    live_end_sent_ = true;
  }
  if (feed.finished() && !live_finish_sent_) {
    out_.push_back(fmt::format("{{\"type\":\"finished\",\"run\":{},\"episodes\":{}}}",
                               ep.meta.run_id, eps.size()));
    live_finish_sent_ = true;
  }
}

asio::awaitable<void> WsSession::reader() {
  beast::flat_buffer buffer;
  try {
    while (!done_) {
      buffer.clear();
      co_await ws_.async_read(buffer, asio::use_awaitable);
      if (!ws_.got_text()) {
        push(error_json("binary message: this protocol is text; closing"));
        fatal_ = true;
      } else {
        const auto data = buffer.cdata();
        handle(std::string_view(static_cast<const char*>(data.data()), data.size()));
      }
      if (fatal_) break;
    }
  } catch (const std::exception&) {
    // Closed, reset, timed out or sent a frame over the limit: this session ends.
    done_ = true;
  }
  wake();
}

asio::awaitable<void> WsSession::writer() {
  auto self = shared_from_this();
  try {
    for (;;) {
      if (follow_ && !done_ && out_.size() < kMaxQueued / 2) live_news();
      if (!out_.empty()) {
        const std::string msg = std::move(out_.front());
        out_.pop_front();
        ws_.text(true);
        co_await ws_.async_write(asio::buffer(msg), asio::use_awaitable);
        continue;
      }
      if (fatal_) {
        co_await ws_.async_close(websocket::close_code::policy_error, asio::use_awaitable);
        break;
      }
      if (done_ || server_.stopping.load()) break;
      wake_.expires_at(Clock::time_point::max());
      boost::system::error_code ec;
      co_await wake_.async_wait(asio::redirect_error(asio::use_awaitable, ec));
    }
  } catch (const std::exception&) {
  }
  done_ = true;
  close_now();
}

asio::awaitable<void> ViewServer::Impl::accept_loop() {
  asio::steady_timer backoff(ctx);
  for (;;) {
    tcp::socket socket(ctx);
    boost::system::error_code ec;
    co_await acceptor.async_accept(socket, asio::redirect_error(asio::use_awaitable, ec));
    if (ec) {
      if (stopping.load() || !acceptor.is_open()) co_return;
      fmt::print(stderr, "cosearch view: accept: {}\n", ec.message());
      backoff.expires_after(std::chrono::milliseconds(100));
      co_await backoff.async_wait(asio::redirect_error(asio::use_awaitable, ec));
      continue;
    }
    ++accepted;
    if (open.load() >= options.max_connections) {
      socket.close(ec);  // over the limit: refuse rather than queue
      continue;
    }
    asio::co_spawn(ctx, http_session(std::move(socket)), asio::detached);
  }
}

namespace {

template <class Stream>
asio::awaitable<void> reply(Stream& stream, http::status status, std::string_view type,
                            std::string body, bool keep_alive, bool head) {
  http::response<http::string_body> res{status, 11};
  res.set(http::field::server, "cosearch-view");
  res.set(http::field::content_type, std::string(type));
  res.set(http::field::cache_control, "no-store");
  // The page loads nothing from elsewhere; say so to the browser as well.
  res.set("Content-Security-Policy",
          "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
          "img-src data:; connect-src 'self'");
  res.set("X-Content-Type-Options", "nosniff");
  res.keep_alive(keep_alive);
  const std::size_t n = body.size();
  if (!head) res.body() = std::move(body);
  res.content_length(n);
  boost::system::error_code ec;
  co_await http::async_write(stream, res, asio::redirect_error(asio::use_awaitable, ec));
}

}  // namespace

asio::awaitable<void> ViewServer::Impl::http_session(tcp::socket socket) {
  struct Count {
    std::atomic<std::size_t>& n;
    explicit Count(std::atomic<std::size_t>& c) : n{c} { ++n; }
    ~Count() { --n; }
  } count{open};
  beast::tcp_stream stream(std::move(socket));
  beast::flat_buffer buffer(options.max_request_bytes);
  const auto idle = seconds(options.idle_timeout_s);
  for (;;) {
    http::request_parser<http::empty_body> parser;
    parser.header_limit(static_cast<std::uint32_t>(options.max_request_bytes));
    parser.body_limit(0);  // the page only GETs: a request with a body is refused
    stream.expires_after(idle);
    boost::system::error_code ec;
    co_await http::async_read(stream, buffer, parser, asio::redirect_error(asio::use_awaitable, ec));
    if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
        ec == asio::error::eof || ec == asio::error::connection_reset || stopping.load()) {
      break;
    }
    if (ec) {
      // Malformed, oversized or with a body: one reply naming the problem, then close.
      http::status st = http::status::bad_request;
      if (ec == http::error::header_limit || ec == http::error::buffer_overflow) {
        st = http::status::request_header_fields_too_large;
      } else if (ec == http::error::body_limit) {
        st = http::status::payload_too_large;
      }
      co_await reply(stream, st, "text/plain", fmt::format("{}\n", ec.message()), false, false);
      break;
    }
    http::request<http::empty_body> req = parser.release();
    const std::string_view target(req.target().data(), req.target().size());
    const std::string_view path = target.substr(0, target.find('?'));
    if (websocket::is_upgrade(req)) {
      if (path != "/ws") {
        co_await reply(stream, http::status::not_found, "text/plain", "not found\n", false, false);
        break;
      }
      stream.expires_never();
      websocket::stream<beast::tcp_stream> ws(std::move(stream));
      websocket::stream_base::timeout t{};
      t.handshake_timeout = std::chrono::seconds(10);
      t.idle_timeout = idle;
      t.keep_alive_pings = true;  // an open page answers pings; a vanished one times out
      ws.set_option(t);
      ws.read_message_max(options.max_ws_message);
      ws.set_option(websocket::stream_base::decorator(
          [](websocket::response_type& r) { r.set(http::field::server, "cosearch-view"); }));
      co_await ws.async_accept(req, asio::redirect_error(asio::use_awaitable, ec));
      if (ec) break;
      std::make_shared<WsSession>(std::move(ws), *this)->start();
      co_return;  // the session counts itself among the open connections
    }
    const bool head = req.method() == http::verb::head;
    if (req.method() != http::verb::get && !head) {
      co_await reply(stream, http::status::method_not_allowed, "text/plain",
                     "read-only: GET or HEAD only\n", false, false);
      break;
    }
    const bool keep = req.keep_alive();
    if (path == "/" || path == "/index.html") {
      co_await reply(stream, http::status::ok, "text/html; charset=utf-8",
                     std::string(page_html()), keep, head);
    } else {
      // Nothing but the page exists: no file system behind any path ("/../etc/passwd").
      co_await reply(stream, http::status::not_found, "text/plain", "not found\n", keep, head);
    }
    if (!keep) break;
  }
  beast::error_code ec;
  stream.socket().shutdown(tcp::socket::shutdown_both, ec);
  stream.socket().close(ec);
}

ViewServer::ViewServer(const ViewOptions& options, const std::string& db_path, LiveFeed* live)
    : impl_{std::make_unique<Impl>()} {
  impl_->options = options;
  impl_->live = live;
  check_idle_timeout(options.idle_timeout_s);
  if (options.max_connections < 1 || options.max_connections > 10000) {
    throw InputError("", "--max-connections", std::to_string(options.max_connections),
                     "must be in [1, 10000]");
  }
  const asio::ip::address addr =
      listen_address(options.bind, options.allow_remote, "the view");
  if (live == nullptr) {
    impl_->store = std::make_unique<analysis::Store>(
        db_path, analysis::StoreOptions{.read_only = true});
  }
  const tcp::endpoint ep(addr, options.port);
  tcp::acceptor& a = impl_->acceptor;
  a.open(ep.protocol());
  a.set_option(tcp::acceptor::reuse_address(true));
  a.bind(ep);
  a.listen(asio::socket_base::max_listen_connections);
}

ViewServer::~ViewServer() {
  stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

std::uint16_t ViewServer::port() const { return impl_->acceptor.local_endpoint().port(); }
std::string ViewServer::address() const {
  return impl_->acceptor.local_endpoint().address().to_string();
}
std::string ViewServer::url() const {
  const auto a = impl_->acceptor.local_endpoint().address();
  return a.is_v6() ? fmt::format("http://[{}]:{}/", a.to_string(), port())
                   : fmt::format("http://{}:{}/", a.to_string(), port());
}

void ViewServer::run(bool handle_signals) {
  asio::signal_set signals(impl_->ctx);
  if (handle_signals) {
    signals.add(SIGINT);
    signals.add(SIGTERM);
    signals.async_wait([this](const boost::system::error_code& ec, int) {
      if (!ec) stop();
    });
  }
  asio::co_spawn(impl_->ctx, impl_->accept_loop(), asio::detached);
  impl_->ctx.run();
}

void ViewServer::start_background() {
  impl_->thread = std::thread([this] { run(/*handle_signals=*/false); });
}

void ViewServer::stop() {
  if (impl_->stopping.exchange(true)) return;
  asio::post(impl_->ctx, [this] {
    boost::system::error_code ec;
    impl_->acceptor.close(ec);
    for (auto& w : impl_->sessions) {
      if (auto s = w.lock()) s->close_now();
    }
    impl_->ctx.stop();
  });
}

void ViewServer::wake_live() {
  asio::post(impl_->ctx, [this] { impl_->wake_all(); });
}

std::size_t ViewServer::open_connections() const { return impl_->open.load(); }
std::uint64_t ViewServer::accepted_connections() const { return impl_->accepted.load(); }
std::uint64_t ViewServer::websocket_sessions() const { return impl_->ws_sessions.load(); }

}  // namespace cosearch::scenarios::view
