// The server's step path allocates nothing once warmed up: a session's decode, dispatch,
// task step and reply encoding reuse their buffers (compact and JSON steps alike).
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "scenarios/server/session.h"
#include "tests/support/allocation_counter.h"

namespace cosearch::scenarios::server {
namespace {

std::vector<std::uint8_t> json_payload(const std::string& header) {
  std::vector<std::uint8_t> p(4 + header.size());
  const auto n = static_cast<std::uint32_t>(header.size());
  std::memcpy(p.data(), &n, 4);
  std::memcpy(p.data() + 4, header.data(), header.size());
  return p;
}

/// Steps a session with each agent's first allowed action, as compact steps or as JSON steps
/// written into a fixed template (so that building the request allocates nothing either).
struct Stepper {
  Session& session;
  bool compact;
  std::vector<std::uint8_t> payload;
  std::vector<std::uint8_t> mask;
  std::size_t actions_at = 0;

  Stepper(Session& s, bool c) : session{s}, compact{c} {
    const learning::TaskSpec spec = s.task()->spec();
    const auto n = static_cast<std::size_t>(spec.num_agents);
    mask.resize(static_cast<std::size_t>(spec.num_actions));
    if (compact) {
      payload.assign(8 + 4 * n, 0);
      const std::uint32_t kind = kCompactStep;
      std::memcpy(payload.data() + 4, &kind, 4);
      actions_at = 8;
    } else {
      std::string h = R"({"type":"step","actions":[)";
      actions_at = 4 + h.size();
      for (std::size_t i = 0; i < n; ++i) h += i ? ",  " : "  ";  // two digits per action
      payload = json_payload(h + "]}");
    }
  }

  void step(MessageWriter& out) {
    const learning::Task& task = *session.task();
    const int n = task.spec().num_agents;
    for (int i = 0; i < n; ++i) {
      task.action_mask(i, mask);
      std::int32_t a = 0;
      while (!mask[static_cast<std::size_t>(a)]) ++a;
      const auto k = static_cast<std::size_t>(i);
      if (compact) {
        std::memcpy(payload.data() + actions_at + 4 * k, &a, 4);
      } else {
        payload[actions_at + 3 * k] = static_cast<std::uint8_t>(a >= 10 ? '0' + a / 10 : ' ');
        payload[actions_at + 3 * k + 1] = static_cast<std::uint8_t>('0' + a % 10);
      }
    }
    session.handle(payload, out);
  }
};

/// Allocations during `steps` steps after `warm` warm-up steps.
std::uint64_t step_allocations(const std::string& reset, bool compact, int warm, int steps) {
  ServeConfig config;
  Session session(config);
  MessageWriter out;
  EXPECT_TRUE(session.handle(json_payload(R"({"type":"hello","version":2})"), out));
  session.handle(json_payload(reset), out);
  EXPECT_TRUE(session.episode_running());
  Stepper stepper(session, compact);
  for (int k = 0; k < warm; ++k) stepper.step(out);
  const std::uint64_t before = test_support::allocation_count();
  for (int k = 0; k < steps; ++k) stepper.step(out);
  const std::uint64_t after = test_support::allocation_count();
  // Every request was a valid step: the episode is still running and the reply is a step.
  EXPECT_TRUE(session.episode_running());
  Message reply;
  decode_reply(out.frame().subspan(4), reply);
  JsonView type = reply.header();
  EXPECT_TRUE(reply.header().find("type", type) && type.string() == "step");
  EXPECT_EQ(reply.compact, compact);
  JsonView step = reply.header();
  const auto stepped = static_cast<std::uint64_t>(warm + steps);
  if (compact) {
    EXPECT_EQ(reply.step, stepped);
  } else {
    EXPECT_TRUE(reply.header().find("step", step) && step.number() == double(stepped));
  }
  return after - before;
}

TEST(ServerAllocation, TheCounterSeesTheSessionsAllocations) {
  ServeConfig config;
  Session session(config);
  MessageWriter out;
  const std::uint64_t before = test_support::allocation_count();
  session.handle(json_payload(R"({"type":"reset","task":"spectrum","seed":2})"), out);
  EXPECT_GT(test_support::allocation_count(), before);  // building the task allocates
}

TEST(ServerAllocation, SpectrumStepsAllocateNothingAfterWarmUp) {
  const std::string reset = R"({"type":"reset","task":"spectrum","seed":2,"slots":100000})";
  EXPECT_EQ(step_allocations(reset, /*compact=*/true, 50, 2000), 0u);
  EXPECT_EQ(step_allocations(reset, /*compact=*/false, 50, 2000), 0u);
}

TEST(ServerAllocation, SearchStepsAllocateNothingAfterWarmUp) {
  const std::string reset =
      R"({"type":"reset","task":"search","seed":2,"overrides":{"run.max_cycles":100000}})";
  EXPECT_EQ(step_allocations(reset, /*compact=*/true, 20, 100), 0u);
  EXPECT_EQ(step_allocations(reset, /*compact=*/false, 20, 100), 0u);
}

}  // namespace
}  // namespace cosearch::scenarios::server
