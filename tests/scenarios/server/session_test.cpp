#include "scenarios/server/session.h"

#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "des/random.h"
#include "learning/trainer.h"
#include "scenarios/tasks/tasks.h"
#include "scenarios/world/world.h"
#include "tests/scenarios/server/trajectory.h"

namespace cosearch::scenarios::server {
namespace {

/// Drives a Session with header text and decodes its replies.
struct Client {
  ServeConfig config;
  Session session{config};
  MessageWriter out;
  Message reply;
  bool open = true;

  std::string send(const std::string& header) {
    std::vector<std::uint8_t> p(4 + header.size());
    const auto n = static_cast<std::uint32_t>(header.size());
    std::memcpy(p.data(), &n, 4);
    std::memcpy(p.data() + 4, header.data(), header.size());
    open = session.handle(p, out);
    decode_reply(out.frame().subspan(4), reply);
    JsonView t(reply.doc, 0);
    EXPECT_TRUE(reply.header().find("type", t));
    return std::string(t.string());
  }
  /// Sends a compact step (protocol version 2); returns the reply's type ("step" for a
  /// compact reply too).
  std::string send_compact(const std::vector<std::int32_t>& actions) {
    std::vector<std::uint8_t> p(8 + 4 * actions.size());
    const std::uint32_t fixed[2] = {0, kCompactStep};
    std::memcpy(p.data(), fixed, 8);
    std::memcpy(p.data() + 8, actions.data(), 4 * actions.size());
    open = session.handle(p, out);
    decode_reply(out.frame().subspan(4), reply);
    JsonView t(reply.doc, 0);
    EXPECT_TRUE(reply.header().find("type", t));
    return std::string(t.string());
  }
  bool done() const {
    if (reply.compact) return (reply.flags & (kCompactTerminated | kCompactTruncated)) != 0;
    return flag("terminated") || flag("truncated");
  }
  std::string error() const {
    JsonView e(reply.doc, 0);
    return reply.header().find("error", e) ? std::string(e.string()) : "";
  }
  bool flag(const char* key) const {
    JsonView v(reply.doc, 0);
    return reply.header().find(key, v) && v.boolean();
  }
};

TEST(Session, HelloListsTheServedTasksAndVersion) {
  Client c;
  ASSERT_EQ(c.send(R"({"type":"hello","version":1})"), "hello");
  JsonView tasks(c.reply.doc, 0), version(c.reply.doc, 0);
  ASSERT_TRUE(c.reply.header().find("tasks", tasks));
  ASSERT_EQ(tasks.size(), 2u);
  EXPECT_EQ(tasks.at(0).string(), "spectrum");
  EXPECT_EQ(tasks.at(1).string(), "search");
  ASSERT_TRUE(c.reply.header().find("version", version));
  EXPECT_EQ(version.number(), 1.0);
  EXPECT_EQ(c.session.version(), 1);
  // Version 2 (compact steps) is agreed when asked for; an unknown version is an error that
  // leaves the agreed one as it was.
  ASSERT_EQ(c.send(R"({"type":"hello","version":2})"), "hello");
  ASSERT_TRUE(c.reply.header().find("version", version));
  EXPECT_EQ(version.number(), 2.0);
  EXPECT_EQ(c.session.version(), 2);
  EXPECT_EQ(c.send(R"({"type":"hello","version":3})"), "error");
  EXPECT_NE(c.error().find("version 3 is not supported"), std::string::npos);
  EXPECT_EQ(c.session.version(), 2);
}

TEST(Session, StepBeforeResetIsAnErrorAndTheSessionStaysUsable) {
  Client c;
  ASSERT_EQ(c.send(R"({"type":"step","actions":[0,0,0,0]})"), "error");
  EXPECT_EQ(c.error(), "step before reset: send a reset first");
  EXPECT_TRUE(c.open);
  EXPECT_EQ(c.send(R"({"type":"reset","task":"spectrum","seed":3,"slots":5})"), "reset");
}

TEST(Session, ResetReturnsArraysShapedByTheSpec) {
  Client c;
  ASSERT_EQ(c.send(R"({"type":"reset","task":"spectrum","seed":3,"slots":5})"), "reset");
  // The spec decides every shape: obs [N, M], mask [N, M], state [N x M] (model defaults: N = 3, M = 16).
  const ArrayView* obs = c.reply.array("obs");
  const ArrayView* mask = c.reply.array("mask");
  const ArrayView* state = c.reply.array("state");
  ASSERT_TRUE(obs && mask && state);
  const learning::TaskSpec s = c.session.task()->spec();
  EXPECT_EQ(obs->shape[0], std::uint32_t(s.num_agents));
  EXPECT_EQ(obs->shape[1], std::uint32_t(s.obs_dim));
  EXPECT_EQ(mask->shape[1], std::uint32_t(s.num_actions));
  EXPECT_EQ(state->elements(), std::size_t(s.state_dim));
  EXPECT_EQ(s.num_agents, 3);
  EXPECT_EQ(s.obs_dim, 16);
  EXPECT_EQ(state->elements(), 48u);
  EXPECT_EQ(state->dtype, DType::kF32);
  EXPECT_EQ(mask->dtype, DType::kU8);
}

TEST(Session, InvalidActionsAreErrorsThatChangeNothing) {
  Client c;
  ASSERT_EQ(c.send(R"({"type":"reset","task":"spectrum","seed":3,"slots":5})"), "reset");
  const int n = c.session.task()->spec().num_agents;
  const int m = c.session.task()->spec().num_actions;
  std::string zeros = "0";
  for (int i = 1; i < n; ++i) zeros += ",0";
  EXPECT_EQ(c.send(R"({"type":"step","actions":[0]})"), "error");
  EXPECT_NE(c.error().find("wrong number of actions: got 1"), std::string::npos);
  EXPECT_EQ(c.send(R"({"type":"step","actions":[)" + std::to_string(m) + zeros.substr(1) + "]}"), "error");
  EXPECT_NE(c.error().find("agent 0: action " + std::to_string(m) + " out of range"), std::string::npos);
  EXPECT_EQ(c.send(R"({"type":"step","actions":[-1)" + zeros.substr(1) + "]}"), "error");
  EXPECT_EQ(c.send(R"({"type":"step","actions":["a")" + zeros.substr(1) + "]}"), "error");
  EXPECT_EQ(c.send(R"({"type":"step"})"), "error");
  // None of those stepped: five valid steps still end the 5-slot episode exactly.
  for (int k = 1; k <= 5; ++k) {
    ASSERT_EQ(c.send(R"({"type":"step","actions":[)" + zeros + "]}"), "step") << c.error();
    EXPECT_EQ(c.flag("truncated"), k == 5);
  }
}

TEST(Session, MaskedActionIsAnError) {
  Client c;
  ASSERT_EQ(c.send(R"({"type":"reset","task":"search","seed":1,"overrides":{"run.max_cycles":5}})"),
            "reset")
      << c.error();
  const ArrayView* mask = c.reply.array("mask");
  ASSERT_NE(mask, nullptr);
  const std::size_t m = mask->shape[1];
  // Find a masked action of agent 0 (UAVs start at the area's edge, so some heading leaves it).
  int masked = -1;
  for (std::size_t a = 0; a < m; ++a) {
    if (!mask->bytes[a]) masked = static_cast<int>(a);
  }
  ASSERT_GE(masked, 0);
  std::string acts = std::to_string(masked);
  for (std::uint32_t i = 1; i < mask->shape[0]; ++i) {
    acts += ',';
    acts += std::to_string(testing::rule_action(0, int(i), 0, mask->bytes.subspan(i * m, m)));
  }
  EXPECT_EQ(c.send(R"({"type":"step","actions":[)" + acts + "]}"), "error");
  EXPECT_NE(c.error().find("agent 0: action " + std::to_string(masked) + " is masked"),
            std::string::npos);
}

TEST(Session, StepAfterTheEpisodeEndedIsAnErrorUntilReset) {
  Client c;
  ASSERT_EQ(c.send(R"({"type":"reset","task":"spectrum","seed":3,"slots":1})"), "reset");
  const std::string step = R"({"type":"step","actions":[0,0,0]})";
  ASSERT_EQ(c.send(step), "step");
  EXPECT_TRUE(c.flag("truncated"));
  JsonView metrics(c.reply.doc, 0);
  EXPECT_TRUE(c.reply.header().find("metrics", metrics));
  EXPECT_EQ(c.send(step), "error");
  EXPECT_EQ(c.error(), "step after the episode ended (at step 1): send a reset");
  EXPECT_EQ(c.send(R"({"type":"reset","seed":4})"), "reset");  // the task is kept
  EXPECT_EQ(c.send(step), "step") << c.error();
}

TEST(Session, BadOverrideIsAnErrorNamingTheKey) {
  Client c;
  ASSERT_EQ(c.send(R"({"type":"reset","task":"spectrum","overrides":{"radio.nope":1}})"), "error");
  EXPECT_NE(c.error().find("radio.nope"), std::string::npos);
  ASSERT_EQ(c.send(R"({"type":"reset","task":"spectrum","overrides":{"uav.count":-2}})"), "error");
  EXPECT_NE(c.error().find("uav.count"), std::string::npos);
  EXPECT_FALSE(c.session.episode_running());
  EXPECT_EQ(c.send(R"({"type":"reset","task":"teleport"})"), "error");
  EXPECT_NE(c.error().find("unknown task \"teleport\""), std::string::npos);
  EXPECT_EQ(c.send(R"({"type":"reset"})"), "error");
  EXPECT_EQ(c.send(R"({"type":"reset","task":"spectrum","seed":-1})"), "error");
  EXPECT_EQ(c.send(R"({"type":"reset","task":"spectrum","slots":2,"overrides":{"uav.count":3}})"),
            "reset");
  EXPECT_EQ(c.session.task()->spec().num_agents, 3);
}

TEST(Session, CloseRepliesAndEndsTheConnection) {
  Client c;
  EXPECT_EQ(c.send(R"({"type":"close"})"), "close");
  EXPECT_FALSE(c.open);
}

TEST(Session, CompactStepNeedsProtocolVersion2) {
  Client c;
  ASSERT_EQ(c.send(R"({"type":"reset","task":"spectrum","seed":3,"slots":5})"), "reset");
  JsonView names(c.reply.doc, 0);
  EXPECT_FALSE(c.reply.header().find("info_names", names));  // version 1: no compact layout
  EXPECT_EQ(c.send_compact({0, 0, 0}), "error");
  EXPECT_NE(c.error().find("compact step: needs protocol version 2"), std::string::npos);
  EXPECT_TRUE(c.open);
  ASSERT_EQ(c.send(R"({"type":"hello","version":2})"), "hello");
  ASSERT_EQ(c.send_compact({0, 0, 0}), "step") << c.error();
  EXPECT_TRUE(c.reply.compact);
  EXPECT_EQ(c.reply.step, 1u);  // the refused compact step changed nothing
}

TEST(Session, InvalidCompactActionsAreErrorsThatChangeNothing) {
  Client c;
  ASSERT_EQ(c.send(R"({"type":"hello","version":2})"), "hello");
  EXPECT_EQ(c.send_compact({0, 0, 0}), "error");
  EXPECT_EQ(c.error(), "step before reset: send a reset first");
  ASSERT_EQ(c.send(R"({"type":"reset","task":"spectrum","seed":3,"slots":3})"), "reset");
  const int m = c.session.task()->spec().num_actions;
  EXPECT_EQ(c.send_compact({0, 0}), "error");
  EXPECT_NE(c.error().find("wrong number of actions: got 2"), std::string::npos);
  EXPECT_EQ(c.send_compact({0, 0, 0, 0}), "error");
  EXPECT_EQ(c.send_compact({0, m, 0}), "error");
  EXPECT_NE(c.error().find("agent 1: action " + std::to_string(m) + " out of range"),
            std::string::npos);
  EXPECT_EQ(c.send_compact({0, 0, -1}), "error");
  EXPECT_NE(c.error().find("agent 2: action -1 out of range"), std::string::npos);
  EXPECT_EQ(c.send_compact({std::numeric_limits<std::int32_t>::min(), 0, 0}), "error");
  // None of those stepped: three valid steps end the 3-slot episode, the last one with the
  // full JSON reply and its metrics.
  for (int k = 1; k <= 3; ++k) {
    ASSERT_EQ(c.send_compact({0, 0, 0}), "step") << c.error();
    EXPECT_EQ(c.reply.compact, k < 3);
    EXPECT_EQ(c.done(), k == 3);
  }
  JsonView metrics(c.reply.doc, 0);
  EXPECT_TRUE(c.reply.header().find("metrics", metrics));
  EXPECT_EQ(c.send_compact({0, 0, 0}), "error");
  EXPECT_EQ(c.error(), "step after the episode ended (at step 3): send a reset");
}

TEST(Session, CompactMaskedActionIsAnError) {
  Client c;
  ASSERT_EQ(c.send(R"({"type":"hello","version":2})"), "hello");
  ASSERT_EQ(c.send(R"({"type":"reset","task":"search","seed":1,"overrides":{"run.max_cycles":5}})"),
            "reset")
      << c.error();
  const ArrayView* mask = c.reply.array("mask");
  ASSERT_NE(mask, nullptr);
  const std::size_t m = mask->shape[1];
  std::vector<std::int32_t> acts(mask->shape[0]);
  int masked = -1;
  for (std::size_t a = 0; a < m; ++a) {
    if (!mask->bytes[a]) masked = static_cast<int>(a);
  }
  ASSERT_GE(masked, 0);
  acts[0] = masked;
  for (std::uint32_t i = 1; i < mask->shape[0]; ++i) {
    acts[i] = testing::rule_action(0, int(i), 0, mask->bytes.subspan(i * m, m));
  }
  EXPECT_EQ(c.send_compact(acts), "error");
  EXPECT_NE(c.error().find("agent 0: action " + std::to_string(masked) + " is masked"),
            std::string::npos);
}

// The dispatcher's trajectory is the in-process one, byte for byte (the same seed and rule),
// with JSON steps and with compact steps; the compact replies' info equals the JSON info.
void expect_same_trajectory(const std::string& reset, learning::Task& reference,
                            std::uint64_t seed) {
  Client c, j;  // c steps as told below; j always with JSON steps, for the info figures
  for (const bool compact : {false, true}) {
    SCOPED_TRACE(compact ? "compact steps" : "JSON steps");
    if (compact) {
      ASSERT_EQ(c.send(R"({"type":"hello","version":2})"), "hello");
    }
    ASSERT_EQ(c.send(reset), "reset") << c.error();
    ASSERT_EQ(j.send(reset), "reset") << j.error();
    std::vector<std::string> names;
    if (compact) {
      JsonView v(c.reply.doc, 0);
      ASSERT_TRUE(c.reply.header().find("info_names", v));
      for (std::uint32_t k = 0; k < v.size(); ++k) names.emplace_back(v.at(k).string());
    }
    std::vector<std::uint8_t> bytes;
    auto record = [&](bool with_reward) {
      for (const char* name : {"reward", "obs", "mask", "state"}) {
        if (!with_reward && std::string(name) == "reward") continue;
        const ArrayView* a = c.reply.array(name);
        ASSERT_NE(a, nullptr) << name;
        bytes.insert(bytes.end(), a->bytes.begin(), a->bytes.end());
      }
    };
    record(false);
    std::int64_t compact_replies = 0;
    for (std::int64_t t = 0;; ++t) {
      const ArrayView* mask = c.reply.array("mask");
      const std::size_t m = mask->shape[1];
      std::vector<std::int32_t> acts;
      std::string text;
      for (std::uint32_t i = 0; i < mask->shape[0]; ++i) {
        acts.push_back(testing::rule_action(t, int(i), seed, mask->bytes.subspan(i * m, m)));
        if (i) text += ',';
        text += std::to_string(acts.back());
      }
      const std::string step = R"({"type":"step","actions":[)" + text + "]}";
      ASSERT_EQ(compact ? c.send_compact(acts) : c.send(step), "step") << c.error();
      ASSERT_EQ(j.send(step), "step") << j.error();
      record(true);
      if (c.reply.compact) {
        ++compact_replies;
        // The same figures as the JSON reply's "info", in the order the reset named them.
        JsonView info(j.reply.doc, 0), v(j.reply.doc, 0);
        ASSERT_TRUE(j.reply.header().find("info", info));
        ASSERT_EQ(c.reply.info_count(), names.size());
        ASSERT_EQ(info.size(), names.size());
        for (std::size_t k = 0; k < names.size(); ++k) {
          ASSERT_TRUE(info.find(names[k], v)) << names[k];
          EXPECT_EQ(c.reply.info(k), v.number()) << names[k];
        }
        EXPECT_EQ(c.reply.step, static_cast<std::uint64_t>(t + 1));
      }
      if (c.done()) break;
    }
    EXPECT_TRUE(j.done());
    if (compact) {
      EXPECT_GT(compact_replies, 0);
      EXPECT_FALSE(c.reply.compact);  // the last step's reply is the full one, with metrics
      JsonView metrics(c.reply.doc, 0);
      EXPECT_TRUE(c.reply.header().find("metrics", metrics));
    }
    const testing::Trajectory ref = testing::run_in_process(reference, seed);
    EXPECT_EQ(bytes.size(), ref.bytes.size());
    EXPECT_TRUE(bytes == ref.bytes);
  }
}

TEST(Session, SpectrumTrajectoryEqualsTheInProcessOne) {
  SpectrumTask ref(Scenario::defaults(), 30);
  expect_same_trajectory(R"({"type":"reset","task":"spectrum","seed":11,"slots":30})", ref, 11);
}

TEST(Session, SearchTrajectoryEqualsTheInProcessOne) {
  SearchTask ref(Scenario::defaults({{"run.max_cycles", "25"}}));
  expect_same_trajectory(
      R"({"type":"reset","task":"search","seed":5,"overrides":{"run.max_cycles":25}})", ref, 5);
}

// ---- One seed rule (MODEL §6): episode k of seed S is the same episode in run, train, serve

/// A SearchTask that notes, at every reset, the target layout and agent 0's first observation.
class NotingTask final : public learning::Task {
 public:
  struct Start {
    std::vector<mission::Cell> targets;
    std::vector<float> obs;
  };
  NotingTask(const Scenario& sc, std::vector<Start>& starts) : inner_{sc}, starts_{starts} {}
  learning::TaskSpec spec() const override { return inner_.spec(); }
  void reset(std::uint64_t seed) override {
    inner_.reset(seed);
    Start s{inner_.mission().layout().targets,
            std::vector<float>(static_cast<std::size_t>(inner_.spec().obs_dim))};
    inner_.observation(0, s.obs);
    starts_.push_back(std::move(s));
  }
  learning::StepOutcome step(std::span<const int> a, std::span<float> r) override {
    return inner_.step(a, r);
  }
  void observation(int i, std::span<float> out) const override { inner_.observation(i, out); }
  void action_mask(int i, std::span<std::uint8_t> out) const override {
    inner_.action_mask(i, out);
  }
  void state(std::span<float> out) const override { inner_.state(out); }
  void episode_metrics(std::vector<learning::Metric>& out) const override {
    inner_.episode_metrics(out);
  }

 private:
  SearchTask inner_;
  std::vector<Start>& starts_;
};

bool same_cells(const std::vector<mission::Cell>& a, const std::vector<mission::Cell>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].x != b[i].x || a[i].y != b[i].y) return false;
  }
  return true;
}

TEST(SeedRule, RunTrainAndServePlayTheSameFirstEpisodesOfASeed) {
  constexpr std::uint64_t kSeed = 7;
  constexpr int kEpisodes = 3;
  const std::vector<Override> ov{{"run.seed", "7"}, {"run.max_cycles", "2"}};
  const Scenario sc = Scenario::defaults(ov);

  // cosearch run: World's episode k.
  World world(sc, "perfect", "greedy");
  std::vector<std::vector<mission::Cell>> run_layouts;
  for (int k = 0; k < kEpisodes; ++k) {
    world.mission().start_episode(world.episode_seeds(k));
    run_layouts.push_back(world.mission().layout().targets);
  }
  EXPECT_FALSE(same_cells(run_layouts[0], run_layouts[1]));  // a new layout each episode

  // cosearch train --seed 7: the trainer's episodes, as its task saw them.
  std::vector<NotingTask::Start> train;
  learning::TrainerConfig cfg;
  cfg.episodes = kEpisodes;
  cfg.seed = kSeed;
  cfg.ppo.actor.conv_channels = cfg.ppo.critic.conv_channels = {2};
  cfg.ppo.actor.hidden = cfg.ppo.critic.hidden = {8};
  cfg.ppo.epochs = 1;
  learning::train([&](int) { return std::make_unique<NotingTask>(sc, train); }, cfg);
  ASSERT_GE(train.size(), std::size_t{kEpisodes});

  // cosearch serve (run.seed = 7): resets without a seed, then one with seed 7, episode 2.
  // The session reads its config at each reset, so the client's overrides apply.
  Client c;
  c.config.overrides = ov;
  std::vector<std::vector<float>> served;
  auto reset = [&](const std::string& header) {
    ASSERT_EQ(c.send(header), "reset") << c.error();
    const ArrayView* obs = c.reply.array("obs");
    ASSERT_NE(obs, nullptr);
    const std::size_t d = obs->shape[1];
    std::vector<float> first(d);
    std::memcpy(first.data(), obs->bytes.data(), d * sizeof(float));
    served.push_back(std::move(first));
  };
  for (int k = 0; k < kEpisodes; ++k) reset(R"({"type":"reset","task":"search"})");
  reset(R"({"type":"reset","task":"search","seed":7,"episode":2})");
  JsonView v(c.reply.doc, 0);
  ASSERT_TRUE(c.reply.header().find("episode", v));
  EXPECT_EQ(v.number(), 2.0);

  for (int k = 0; k < kEpisodes; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    EXPECT_TRUE(same_cells(train[uk].targets, run_layouts[uk])) << "train vs run, episode " << k;
    EXPECT_EQ(train[uk].obs, served[uk]) << "train vs serve, episode " << k;
  }
  EXPECT_EQ(served[3], served[2]) << "seed 7, episode 2 asked for by name";
  // The rule itself, pinned: SeedTree(7).child("episode", 0).
  EXPECT_EQ(des::episode_seeds(kSeed, 0).seed(), des::SeedTree(kSeed).derive("episode/0"));
}

}  // namespace
}  // namespace cosearch::scenarios::server
