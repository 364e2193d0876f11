#include "scenarios/server/server.h"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstring>
#include <thread>
#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <vector>

#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/redirect_error.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>
#include <fmt/format.h>

#include "des/error.h"
#include "scenarios/config/listen.h"

namespace asio = boost::asio;
using asio::ip::tcp;

namespace cosearch::scenarios::server {
namespace {

using Clock = std::chrono::steady_clock;

/// The first read buffer; it grows up to one maximal frame when a client sends a large one.
constexpr std::size_t kInitialBuffer = 64 * 1024;

/// One client: a socket, its Session and buffers, and two coroutines on the connection's
/// strand: the reader (requests in, replies out) and the watchdog (idle timeout).
class Connection : public std::enable_shared_from_this<Connection> {
 public:
  Connection(tcp::socket socket, const ServeConfig& config, Clock::duration idle,
             std::atomic<std::size_t>& open)
      : socket_{std::move(socket)},
        timer_{socket_.get_executor()},
        config_{config},
        session_{config},
        idle_{idle},
        open_{open} {
    ++open_;
    socket_.non_blocking(true);
    in_.resize(kInitialBuffer);
  }
  ~Connection() { --open_; }

  void start() {
    deadline_ = Clock::now() + idle_;
    auto self = shared_from_this();
    asio::co_spawn(socket_.get_executor(), [self] { return self->reader(); }, asio::detached);
    asio::co_spawn(socket_.get_executor(), [self] { return self->watchdog(); }, asio::detached);
  }

 private:
  asio::awaitable<void> send(std::span<const std::uint8_t> frame) {
    // A reply almost always fits the socket's send buffer: write it at once (the socket is
    // non-blocking), sparing a trip through the scheduler per step; wait only for the rest.
    boost::system::error_code ec;
    std::size_t done = socket_.write_some(asio::buffer(frame.data(), frame.size()), ec);
    if (ec == asio::error::would_block || ec == asio::error::try_again) {
      done = 0;
    } else if (ec) {
      throw boost::system::system_error(ec);
    }
    if (done == frame.size()) co_return;
    writing_ = true;
    deadline_ = Clock::now() + idle_;  // a client that stops reading times out as well
    co_await asio::async_write(socket_, asio::buffer(frame.data() + done, frame.size() - done),
                               asio::use_awaitable);
    writing_ = false;
  }

  asio::awaitable<void> reader() {
    try {
      for (;;) {
        std::size_t pos = 0;
        bool keep = true;
        while (keep && have_ - pos >= kFrameHeaderBytes) {
          const std::uint32_t len = read_frame_length(
              std::span<const std::uint8_t, kFrameHeaderBytes>(in_.data() + pos, kFrameHeaderBytes));
          if (len > config_.max_message) {
            // The rest of the stream cannot be framed without reading it all: reply and close.
            co_await send(writer_.error(
                fmt::format("message of {} bytes exceeds the limit of {} bytes: closing", len,
                            config_.max_message),
                /*fatal=*/true));
            keep = false;
            break;
          }
          if (have_ - pos - kFrameHeaderBytes < len) break;
          keep = session_.handle(
              std::span<const std::uint8_t>(in_.data() + pos + kFrameHeaderBytes, len), writer_);
          pos += kFrameHeaderBytes + len;
          co_await send(writer_.frame());
        }
        if (!keep) break;
        if (pos > 0) {
          std::memmove(in_.data(), in_.data() + pos, have_ - pos);
          have_ -= pos;
        }
        if (have_ >= kFrameHeaderBytes) {
          const std::size_t need = kFrameHeaderBytes + read_frame_length(
              std::span<const std::uint8_t, kFrameHeaderBytes>(in_.data(), kFrameHeaderBytes));
          if (need > in_.size()) in_.resize(need);
        }
        deadline_ = Clock::now() + idle_;
        have_ += co_await socket_.async_read_some(
            asio::buffer(in_.data() + have_, in_.size() - have_), asio::use_awaitable);
      }
    } catch (const std::exception&) {
      // End of stream, a reset connection, a timeout closing the socket or a failure in this
      // session: the connection ends, nothing else does.
    }
    close();
  }

  asio::awaitable<void> watchdog() {
    boost::system::error_code ec;
    while (socket_.is_open()) {
      timer_.expires_at(deadline_);
      co_await timer_.async_wait(asio::redirect_error(asio::use_awaitable, ec));
      if (!socket_.is_open()) break;
      if (deadline_ <= Clock::now()) {
        if (!writing_) {
          // Best effort: the reader waits on a read, so this write does not interleave.
          const auto frame = idle_writer_.error(
              fmt::format("idle for {} s: closing",
                          std::chrono::duration<double>(idle_).count()),
              /*fatal=*/true);
          boost::system::error_code wec;
          asio::write(socket_, asio::buffer(frame.data(), frame.size()), wec);
        }
        close();
        break;
      }
    }
  }

  void close() {
    boost::system::error_code ec;
    if (socket_.is_open()) {
      socket_.shutdown(tcp::socket::shutdown_both, ec);
      socket_.close(ec);
    }
    timer_.cancel();
  }

  tcp::socket socket_;
  asio::steady_timer timer_;
  const ServeConfig& config_;
  Session session_;
  MessageWriter writer_, idle_writer_;
  std::vector<std::uint8_t> in_;
  std::size_t have_ = 0;
  Clock::duration idle_;
  Clock::time_point deadline_{};
  bool writing_ = false;
  std::atomic<std::size_t>& open_;
};

}  // namespace

// One io_context per pool thread (Asio's io_context-per-thread pattern): a connection lives on
// one thread, so a step costs no hand-off between threads (futex wake-ups cost more than the
// spectrum step itself). Connections are dealt out round-robin; each still runs on a strand.
struct Server::Impl {
  explicit Impl(int threads) : contexts{make_contexts(threads)} {
    for (auto& c : contexts) work.emplace_back(asio::make_work_guard(*c));
  }
  static std::vector<std::unique_ptr<asio::io_context>> make_contexts(int threads) {
    std::vector<std::unique_ptr<asio::io_context>> v;
    for (int t = 0; t < threads; ++t) {
      v.push_back(std::make_unique<asio::io_context>(/*concurrency_hint=*/1));
    }
    return v;
  }
  // Declared before the contexts: the connections that the contexts destroy last use them.
  ServerOptions options;
  ServeConfig config;
  std::atomic<std::size_t> open{0};
  std::atomic<std::uint64_t> accepted{0};
  std::atomic<bool> stopping{false};
  std::vector<std::unique_ptr<asio::io_context>> contexts;
  std::vector<asio::executor_work_guard<asio::io_context::executor_type>> work;
  asio::io_context& ctx = *contexts.front();  // the acceptor's and the signals'
  tcp::acceptor acceptor{ctx};
  std::size_t next_context = 0;

  asio::awaitable<void> accept_loop() {
    const auto idle = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(options.idle_timeout_s));
    asio::steady_timer backoff(ctx);
    for (;;) {
      asio::io_context& home = *contexts[next_context++ % contexts.size()];
      tcp::socket socket(asio::make_strand(home));
      boost::system::error_code ec;
      co_await acceptor.async_accept(socket, asio::redirect_error(asio::use_awaitable, ec));
      if (ec) {
        if (stopping.load() || !acceptor.is_open()) co_return;
        // Out of descriptors or a transient error: wait a little instead of spinning.
        fmt::print(stderr, "cosearch serve: accept: {}\n", ec.message());
        backoff.expires_after(std::chrono::milliseconds(100));
        co_await backoff.async_wait(asio::redirect_error(asio::use_awaitable, ec));
        continue;
      }
      socket.set_option(tcp::no_delay(true), ec);
      ++accepted;
      try {
        std::make_shared<Connection>(std::move(socket), config, idle, open)->start();
      } catch (const std::exception& e) {
        fmt::print(stderr, "cosearch serve: connection setup: {}\n", e.what());
      }
    }
  }
};

namespace {
int checked_threads(int threads) {
  if (threads < 1 || threads > 256) {
    throw InputError("", "--threads", std::to_string(threads), "must be in [1, 256]");
  }
  return threads;
}
}  // namespace

Server::Server(const ServerOptions& options, ServeConfig config)
    : impl_{std::make_unique<Impl>(checked_threads(options.threads))} {
  impl_->options = options;
  impl_->config = std::move(config);
  check_idle_timeout(options.idle_timeout_s);
  if (impl_->config.max_message < 64 || impl_->config.max_message > (std::size_t{1} << 30)) {
    throw InputError("", "--max-message", std::to_string(impl_->config.max_message),
                     "must be in [64, 2^30] bytes");
  }
  const asio::ip::address addr =
      listen_address(options.bind, options.allow_remote, "the protocol");
  const tcp::endpoint ep(addr, options.port);
  tcp::acceptor& a = impl_->acceptor;
  a.open(ep.protocol());
  a.set_option(tcp::acceptor::reuse_address(true));
  a.bind(ep);
  a.listen(asio::socket_base::max_listen_connections);
}

Server::~Server() = default;

std::uint16_t Server::port() const { return impl_->acceptor.local_endpoint().port(); }

std::string Server::address() const {
  return impl_->acceptor.local_endpoint().address().to_string();
}

void Server::run(bool handle_signals) {
  asio::signal_set signals(impl_->ctx);
  if (handle_signals) {
    signals.add(SIGINT);
    signals.add(SIGTERM);
    signals.async_wait([this](const boost::system::error_code& ec, int) {
      if (!ec) stop();
    });
  }
  asio::co_spawn(impl_->ctx, impl_->accept_loop(), asio::detached);
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < impl_->contexts.size(); ++t) {
    pool.emplace_back([this, t] { impl_->contexts[t]->run(); });
  }
  impl_->ctx.run();
  for (std::thread& t : pool) t.join();
}

void Server::stop() {
  impl_->stopping.store(true);
  asio::post(impl_->ctx, [this] {
    boost::system::error_code ec;
    impl_->acceptor.close(ec);
    for (auto& c : impl_->contexts) c->stop();
  });
}

std::size_t Server::open_connections() const { return impl_->open.load(); }
std::uint64_t Server::accepted_connections() const { return impl_->accepted.load(); }

}  // namespace cosearch::scenarios::server
