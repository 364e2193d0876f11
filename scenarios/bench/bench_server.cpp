// `cosearch bench server`: steps per second of the spectrum and search tasks (SPEC defaults)
// in-process (the Task in a C++ loop, reading observations, masks and state every step as the
// server does), through the Session dispatcher (decode + step + encode, no sockets), and from
// a blocking C++ client over loopback TCP; the last two with JSON steps (protocol version 1)
// and with compact steps (version 2). The Python client's rate over loopback, with these
// figures after it: analysis/python/examples/bench_client.py --cosearch PATH.
#include <chrono>
#include <cstring>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <fmt/format.h>

#include "scenarios/bench/bench.h"
#include "scenarios/server/server.h"
#include "scenarios/tasks/tasks.h"

namespace asio = boost::asio;
using asio::ip::tcp;

namespace cosearch::scenarios {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::unique_ptr<learning::Task> make_task(const std::string& name) {
  const Scenario sc = Scenario::defaults();
  if (name == "spectrum") return std::make_unique<SpectrumTask>(sc, 1000);
  return std::make_unique<SearchTask>(sc);
}

double in_process(const std::string& name, double seconds) {
  auto task = make_task(name);
  const learning::TaskSpec s = task->spec();
  const auto n = static_cast<std::size_t>(s.num_agents);
  const auto d = static_cast<std::size_t>(s.obs_dim);
  const auto m = static_cast<std::size_t>(s.num_actions);
  std::vector<float> obs(n * d), state(static_cast<std::size_t>(s.state_dim)), reward(n);
  std::vector<std::uint8_t> mask(n * m);
  std::vector<int> actions(n);
  std::uint64_t steps = 0, seed = 1;
  task->reset(seed);
  const auto t0 = Clock::now();
  for (;;) {
    for (std::size_t i = 0; i < n; ++i) {
      task->observation(int(i), std::span<float>(obs).subspan(i * d, d));
      task->action_mask(int(i), std::span<std::uint8_t>(mask).subspan(i * m, m));
      actions[i] = 0;
      while (!mask[i * m + static_cast<std::size_t>(actions[i])]) ++actions[i];
    }
    task->state(state);
    ++steps;
    if (task->step(actions, reward).done()) {
      task->reset(++seed);
      if (seconds_since(t0) > seconds) break;
    } else if (steps % 256 == 0 && seconds_since(t0) > seconds) {
      break;
    }
  }
  return double(steps) / seconds_since(t0);
}

std::vector<std::uint8_t> frame(const std::string& header) {
  std::vector<std::uint8_t> f(8 + header.size());
  const auto hlen = static_cast<std::uint32_t>(header.size());
  const std::uint32_t len = hlen + 4;
  std::memcpy(f.data(), &len, 4);
  std::memcpy(f.data() + 4, &hlen, 4);
  std::memcpy(f.data() + 8, header.data(), header.size());
  return f;
}

/// The first allowed action of each agent, from a reply's mask.
void first_allowed(const server::Message& reply, std::vector<std::int32_t>& actions) {
  const server::ArrayView* mask = reply.array("mask");
  const std::size_t m = mask->shape[1];
  actions.resize(mask->shape[0]);
  for (std::uint32_t i = 0; i < mask->shape[0]; ++i) {
    std::int32_t a = 0;
    while (!mask->bytes[i * m + static_cast<std::size_t>(a)]) ++a;
    actions[i] = a;
  }
}

/// The step request for `actions`: a JSON header (version 1) or a compact frame (version 2).
void step_request(const std::vector<std::int32_t>& actions, bool compact,
                  std::vector<std::uint8_t>& out) {
  if (!compact) {
    std::string h = R"({"type":"step","actions":[)";
    for (std::size_t i = 0; i < actions.size(); ++i) {
      if (i) h += ',';
      h += std::to_string(actions[i]);
    }
    out = frame(h + "]}");
    return;
  }
  const auto len = static_cast<std::uint32_t>(server::kCompactRequestFixedBytes + 4 * actions.size());
  const std::uint32_t fixed[3] = {len, 0, server::kCompactStep};
  out.resize(4 + len);
  std::memcpy(out.data(), fixed, sizeof fixed);
  std::memcpy(out.data() + sizeof fixed, actions.data(), 4 * actions.size());
}

bool episode_over(const server::Message& reply) {
  if (reply.compact) {
    return (reply.flags & (server::kCompactTerminated | server::kCompactTruncated)) != 0;
  }
  server::JsonView v(reply.doc, 0);
  bool over = false;
  if (reply.header().find("terminated", v)) over = over || v.boolean();
  if (reply.header().find("truncated", v)) over = over || v.boolean();
  return over;
}

const char* hello(bool compact) {
  return compact ? R"({"type":"hello","version":2})" : R"({"type":"hello","version":1})";
}

double through_session(const std::string& name, double seconds, bool compact) {
  server::ServeConfig cfg;
  server::Session session(cfg);
  server::MessageWriter out;
  server::Message reply;
  std::vector<std::int32_t> actions;
  std::vector<std::uint8_t> request;
  auto handle = [&](const std::vector<std::uint8_t>& f) {
    session.handle(std::span<const std::uint8_t>(f).subspan(4), out);
    server::decode_reply(out.frame().subspan(4), reply);
  };
  std::uint64_t steps = 0;
  handle(frame(hello(compact)));
  handle(frame(R"({"type":"reset","task":")" + name + R"(","seed":1})"));
  const auto t0 = Clock::now();
  for (;;) {
    first_allowed(reply, actions);
    step_request(actions, compact, request);
    handle(request);
    ++steps;
    if (episode_over(reply)) {
      handle(frame(fmt::format(R"({{"type":"reset","seed":{}}})", steps)));
      if (seconds_since(t0) > seconds) break;
    } else if (steps % 256 == 0 && seconds_since(t0) > seconds) {
      break;
    }
  }
  return double(steps) / seconds_since(t0);
}

double over_tcp(const std::string& name, double seconds, std::uint16_t port, bool compact) {
  asio::io_context io;
  tcp::socket sock(io);
  sock.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
  sock.set_option(tcp::no_delay(true));
  std::vector<std::uint8_t> payload, request;
  std::vector<std::int32_t> actions;
  server::Message reply;
  auto send = [&](const std::vector<std::uint8_t>& f) {
    asio::write(sock, asio::buffer(f));
    std::uint8_t prefix[4];
    asio::read(sock, asio::buffer(prefix, 4));
    payload.resize(server::read_frame_length(std::span<const std::uint8_t, 4>(prefix, 4)));
    asio::read(sock, asio::buffer(payload));
    server::decode_reply(payload, reply);
  };
  std::uint64_t steps = 0;
  send(frame(hello(compact)));
  send(frame(R"({"type":"reset","task":")" + name + R"(","seed":1})"));
  const auto t0 = Clock::now();
  for (;;) {
    first_allowed(reply, actions);
    step_request(actions, compact, request);
    send(request);
    ++steps;
    if (episode_over(reply)) {
      send(frame(fmt::format(R"({{"type":"reset","seed":{}}})", steps)));
      if (seconds_since(t0) > seconds) break;
    } else if (steps % 256 == 0 && seconds_since(t0) > seconds) {
      break;
    }
  }
  return double(steps) / seconds_since(t0);
}

}  // namespace

int bench_server(const BenchOptions& options) {
  const double seconds = options.quick ? 0.3 : 2.0;
  BenchReport report("server", options.json);
  server::ServerOptions sopt;
  sopt.port = 0;
  sopt.threads = std::max(1, options.threads);
  server::Server srv(sopt, server::ServeConfig{});
  std::thread th([&] { srv.run(/*handle_signals=*/false); });
  for (const std::string task : {"spectrum", "search"}) {
    report.add(task, "in_process", in_process(task, seconds), "steps/s");
    report.add(task, "session_dispatch_json", through_session(task, seconds, false), "steps/s");
    report.add(task, "session_dispatch_compact", through_session(task, seconds, true), "steps/s");
    report.add(task, "cpp_client_loopback_json", over_tcp(task, seconds, srv.port(), false),
               "steps/s");
    report.add(task, "cpp_client_loopback_compact", over_tcp(task, seconds, srv.port(), true),
               "steps/s");
  }
  srv.stop();
  th.join();
  report.note(fmt::format("server threads: {}; the Python client with these figures after it: "
                          "/usr/bin/python3 analysis/python/examples/bench_client.py "
                          "--cosearch PATH/cosearch",
                          sopt.threads));
  return 0;
}

}  // namespace cosearch::scenarios
