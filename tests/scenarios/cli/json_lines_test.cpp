// The CLI's --json lines are JSON that any reader accepts, also when a figure is undefined:
// a diverged loss (NaN) or an infinite rate prints as null, where fmt's "{}" printed
// "nan"/"inf", which no JSON parser reads (issue 14).
#include "scenarios/cli/json_lines.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <unistd.h>

#include <gtest/gtest.h>

#include "analysis/json_writer.h"

namespace cosearch::scenarios {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Python's json module reads NaN and Infinity unless parse_constant refuses them: strict.
int python_parses(const std::string& text) {
  static int calls = 0;
  const auto path =
      std::filesystem::temp_directory_path() /
      ("cosearch-json-" + std::to_string(getpid()) + "-" + std::to_string(++calls) + ".jsonl");
  std::ofstream(path) << text;
  const std::string cmd =
      "python3 -c 'import json, sys\n"
      "def bad(c): raise ValueError(c)\n"
      "for line in open(sys.argv[1]): assert isinstance(json.loads(line, parse_constant=bad), "
      "dict)' " +
      path.string();
  const int rc = std::system(cmd.c_str());
  std::filesystem::remove(path);
  return rc;
}

TEST(JsonLines, TrainEpisodeWithUndefinedLossesIsValidJson) {
  learning::EpisodeReport r;
  r.episode = 7;
  r.reward = 1.5;
  r.mean_reward = 0.5;
  r.steps = 3;
  r.wall_s = 0.25;
  r.metrics = {{"genie_fraction", 0.75}};
  r.updates = 2;
  r.ppo.policy_loss = kNaN;
  r.ppo.value_loss = kInf;
  r.ppo.entropy = -kInf;
  r.ppo.approx_kl = kNaN;
  r.ppo.clip_fraction = 0.125;
  const std::string line = train_episode_json("spectrum", r, /*ppo=*/true);
  EXPECT_EQ(line, R"({"episode":7,"reward":1.5,"mean_reward":0.5,"steps":3,"wall_s":0.25,)"
                  R"("genie_fraction":0.75,"learner":{"updates":2,"policy_loss":null,)"
                  R"("value_loss":null,"entropy":null,"approx_kl":null,"clip_fraction":0.125}})"
                  "\n");
  EXPECT_EQ(python_parses(line), 0) << line;
}

TEST(JsonLines, AnAnchoredPpoUpdateReportsTheLabelsCrossEntropy) {
  learning::EpisodeReport r;
  r.steps = 2;
  r.metrics = {{"cycles", 2}, {"coverage", 1.0}};
  r.updates = 1;
  r.ppo.anchor_loss = 0.25;
  const std::string line = train_episode_json("search", r, /*ppo=*/true);
  EXPECT_NE(line.find(R"("clip_fraction":0,"anchor_loss":0.25}})"), std::string::npos) << line;
  r.ppo.anchor_loss = 0;  // no anchor: no key
  EXPECT_EQ(train_episode_json("search", r, true).find("anchor_loss"), std::string::npos);
  EXPECT_EQ(python_parses(line), 0) << line;
}

TEST(JsonLines, TrainEpisodeOfQmixAndBeforeTheFirstUpdate) {
  learning::EpisodeReport r;
  r.episode = 0;
  r.reward = kNaN;
  r.steps = 4;
  r.metrics = {{"cycles", 4}, {"coverage", 0.5}};
  const std::string before = train_episode_json("search", r, /*ppo=*/false);
  EXPECT_EQ(before, R"({"episode":0,"reward":null,"steps":4,"wall_s":0,"cycles":4,"coverage":0.5,)"
                    R"("learner":{}})"
                    "\n");
  r.updates = 1;
  r.td_loss = kNaN;
  r.epsilon = 0.5;
  const std::string after = train_episode_json("search", r, /*ppo=*/false);
  EXPECT_NE(after.find(R"("learner":{"updates":1,"td_loss":null,"epsilon":0.5})"),
            std::string::npos)
      << after;
  EXPECT_EQ(python_parses(before + after), 0);
}

TEST(JsonWriter, NonFiniteNumbersAreNullAndStringsAreEscaped) {
  std::string out;
  analysis::JsonWriter(out)
      .begin_array()
      .value(kNaN)
      .value(kInf)
      .value(-kInf)
      .value(0.1)
      .value(std::int64_t{-3})
      .value("a\"b\\c\n\x01")
      .end_array();
  EXPECT_EQ(out, R"([null,null,null,0.1,-3,"a\"b\\c\n\u0001"])");
}

}  // namespace
}  // namespace cosearch::scenarios
