// The server over real loopback TCP with a small blocking C++ client: seeded episodes equal
// the in-process ones, and each robustness case ends as PROTOCOL.md says.
#include "scenarios/server/server.h"

#include <chrono>
#include <cstring>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <gtest/gtest.h>

#include "scenarios/tasks/tasks.h"
#include "tests/scenarios/server/trajectory.h"

namespace asio = boost::asio;
using asio::ip::tcp;

namespace cosearch::scenarios::server {
namespace {

using namespace std::chrono_literals;

/// A server on a free loopback port, running on its own thread for the test's lifetime.
class Running {
 public:
  explicit Running(double idle_s = 30, std::size_t max_message = kDefaultMaxMessage) {
    ServerOptions opt;
    opt.port = 0;
    opt.threads = 2;
    opt.idle_timeout_s = idle_s;
    ServeConfig cfg;
    cfg.max_message = max_message;
    server_ = std::make_unique<Server>(opt, cfg);
    thread_ = std::thread([this] { server_->run(/*handle_signals=*/false); });
  }
  ~Running() {
    server_->stop();
    thread_.join();
  }
  Server& server() { return *server_; }
  std::uint16_t port() { return server_->port(); }

 private:
  std::unique_ptr<Server> server_;
  std::thread thread_;
};

/// A blocking client speaking the protocol.
class TcpClient {
 public:
  explicit TcpClient(std::uint16_t port) {
    socket_.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
    socket_.set_option(tcp::no_delay(true));
  }
  void send_raw(const std::vector<std::uint8_t>& bytes) { asio::write(socket_, asio::buffer(bytes)); }
  static std::vector<std::uint8_t> frame(const std::string& header) {
    std::vector<std::uint8_t> f(8 + header.size());
    const auto hlen = static_cast<std::uint32_t>(header.size());
    const std::uint32_t len = hlen + 4;
    std::memcpy(f.data(), &len, 4);
    std::memcpy(f.data() + 4, &hlen, 4);
    std::memcpy(f.data() + 8, header.data(), header.size());
    return f;
  }
  void send(const std::string& header) { send_raw(frame(header)); }
  /// Reads one reply; false at end of stream.
  bool recv() {
    std::uint8_t prefix[4];
    boost::system::error_code ec;
    asio::read(socket_, asio::buffer(prefix, 4), ec);
    if (ec) return false;
    const std::uint32_t len = read_frame_length(std::span<const std::uint8_t, 4>(prefix, 4));
    payload_.resize(len);
    asio::read(socket_, asio::buffer(payload_), ec);
    if (ec) return false;
    decode_reply(payload_, reply);
    return true;
  }
  std::string type() const { return field("type"); }
  std::string field(const char* key) const {
    JsonView v(reply.doc, 0);
    return reply.header().find(key, v) && v.is_string() ? std::string(v.string()) : "";
  }
  bool flag(const char* key) const {
    JsonView v(reply.doc, 0);
    return reply.header().find(key, v) && v.boolean();
  }
  std::string request(const std::string& header) {
    send(header);
    EXPECT_TRUE(recv());
    return type();
  }
  void close() { socket_.close(); }

  Message reply;

 private:
  asio::io_context io_;
  tcp::socket socket_{io_};
  std::vector<std::uint8_t> payload_;
};

testing::Trajectory run_over_tcp(TcpClient& c, const std::string& reset, std::uint64_t seed) {
  testing::Trajectory tr;
  EXPECT_EQ(c.request(reset), "reset") << c.field("error");
  auto record = [&](bool with_reward) {
    for (const char* name : {"reward", "obs", "mask", "state"}) {
      if (!with_reward && std::string(name) == "reward") continue;
      const ArrayView* a = c.reply.array(name);
      if (!a) {
        ADD_FAILURE() << "no array " << name;
        return;
      }
      tr.bytes.insert(tr.bytes.end(), a->bytes.begin(), a->bytes.end());
    }
  };
  record(false);
  for (;;) {
    const ArrayView* mask = c.reply.array("mask");
    const std::size_t m = mask->shape[1];
    std::string acts;
    for (std::uint32_t i = 0; i < mask->shape[0]; ++i) {
      if (i) acts += ',';
      acts += std::to_string(
          testing::rule_action(tr.steps, int(i), seed, mask->bytes.subspan(i * m, m)));
    }
    if (c.request(R"({"type":"step","actions":[)" + acts + "]}") != "step") {
      ADD_FAILURE() << c.field("error");
      break;
    }
    ++tr.steps;
    record(true);
    if (c.flag("terminated") || c.flag("truncated")) break;
  }
  return tr;
}

double metric(const Message& reply, const char* name) {
  JsonView metrics(reply.doc, 0), v(reply.doc, 0);
  if (!reply.header().find("metrics", metrics) || !metrics.find(name, v)) return -1;
  return v.number();
}

TEST(ServerTcp, SeededSpectrumEpisodeEqualsTheInProcessOne) {
  Running srv;
  TcpClient c(srv.port());
  const testing::Trajectory got =
      run_over_tcp(c, R"({"type":"reset","task":"spectrum","seed":21,"slots":40})", 21);
  SpectrumTask ref_task(Scenario::defaults(), 40);
  const testing::Trajectory ref = testing::run_in_process(ref_task, 21);
  EXPECT_EQ(got.steps, 40);
  EXPECT_TRUE(got.bytes == ref.bytes);
  EXPECT_EQ(metric(c.reply, "genie_fraction"), ref.metrics[0].value);
}

TEST(ServerTcp, SeededSearchEpisodeEqualsTheInProcessOneWithTheSameFinalCoverage) {
  Running srv;
  TcpClient c(srv.port());
  const testing::Trajectory got = run_over_tcp(
      c, R"({"type":"reset","task":"search","seed":8,"overrides":{"run.max_cycles":30}})", 8);
  SearchTask ref_task(Scenario::defaults({{"run.max_cycles", "30"}}));
  const testing::Trajectory ref = testing::run_in_process(ref_task, 8);
  EXPECT_EQ(got.steps, ref.steps);
  EXPECT_TRUE(got.bytes == ref.bytes);
  ASSERT_EQ(ref.metrics[1].name, "coverage");
  EXPECT_EQ(metric(c.reply, "coverage"), ref.metrics[1].value);
}

TEST(ServerTcp, MalformedMessagesGetErrorsAndTheConnectionStaysUsable) {
  Running srv;
  TcpClient c(srv.port());
  c.send_raw({5, 0, 0, 0, 'h', 'e', 'l', 'l', 'o'});  // header length "hell" > payload
  ASSERT_TRUE(c.recv());
  EXPECT_EQ(c.type(), "error");
  EXPECT_NE(c.field("error").find("truncated"), std::string::npos);
  c.send_raw({0, 0, 0, 0});  // an empty payload
  ASSERT_TRUE(c.recv());
  EXPECT_EQ(c.type(), "error");
  EXPECT_EQ(c.request("{\"type\":"), "error");
  EXPECT_NE(c.field("error").find("bad JSON"), std::string::npos);
  EXPECT_EQ(c.request(R"({"type":"dance"})"), "error");
  EXPECT_EQ(c.request(R"({"type":"hello"})"), "hello");
}

TEST(ServerTcp, PipelinedRequestsGetRepliesInOrder) {
  Running srv;
  TcpClient c(srv.port());
  auto two = TcpClient::frame(R"({"type":"hello"})");
  const auto step = TcpClient::frame(R"({"type":"step","actions":[0,0,0,0]})");
  two.insert(two.end(), step.begin(), step.end());
  c.send_raw(two);
  ASSERT_TRUE(c.recv());
  EXPECT_EQ(c.type(), "hello");
  ASSERT_TRUE(c.recv());
  EXPECT_EQ(c.type(), "error");
  EXPECT_EQ(c.field("error"), "step before reset: send a reset first");
}

TEST(ServerTcp, OversizedMessageGetsAFatalErrorThenTheConnectionCloses) {
  Running srv(30, 1024);
  TcpClient c(srv.port());
  c.send_raw({0x01, 0x08, 0, 0});  // announces 2049 bytes > 1024
  ASSERT_TRUE(c.recv());
  EXPECT_EQ(c.type(), "error");
  EXPECT_EQ(c.field("error"), "message of 2049 bytes exceeds the limit of 1024 bytes: closing");
  EXPECT_TRUE(c.flag("fatal"));
  EXPECT_FALSE(c.recv());  // closed
  TcpClient d(srv.port());  // and the server still serves
  EXPECT_EQ(d.request(R"({"type":"hello"})"), "hello");
}

TEST(ServerTcp, IdleConnectionTimesOut) {
  Running srv(0.3);
  TcpClient c(srv.port());
  EXPECT_EQ(c.request(R"({"type":"hello"})"), "hello");
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(c.recv());  // blocks until the server gives up on us
  EXPECT_EQ(c.type(), "error");
  EXPECT_EQ(c.field("error"), "idle for 0.3 s: closing");
  EXPECT_FALSE(c.recv());
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(waited, 250ms);
  EXPECT_LT(waited, 5s);
}

TEST(ServerTcp, ClientVanishingMidStepLeaksNothingAndTheServerServesTheNext) {
  Running srv;
  for (int k = 0; k < 20; ++k) {
    TcpClient c(srv.port());
    c.send(R"({"type":"reset","task":"search","seed":2,"overrides":{"run.max_cycles":10}})");
    c.send(R"({"type":"step","actions":[8,8,8]})");
    c.close();  // gone before reading anything
  }
  // Every connection's objects go away once the server notices.
  for (int k = 0; k < 500 && (srv.server().accepted_connections() < 20 ||
                              srv.server().open_connections() > 0);
       ++k) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(srv.server().open_connections(), 0u);
  EXPECT_EQ(srv.server().accepted_connections(), 20u);
  TcpClient d(srv.port());
  const testing::Trajectory got =
      run_over_tcp(d, R"({"type":"reset","task":"spectrum","seed":3,"slots":5})", 3);
  EXPECT_EQ(got.steps, 5);
}

TEST(ServerTcp, RefusesANonLoopbackAddressWithoutAllowRemote) {
  ServerOptions opt;
  opt.bind = "0.0.0.0";
  opt.port = 0;
  EXPECT_THROW(Server(opt, ServeConfig{}), InputError);
  opt.bind = "not-an-address";
  EXPECT_THROW(Server(opt, ServeConfig{}), InputError);
}

}  // namespace
}  // namespace cosearch::scenarios::server
