#include "scenarios/study/study_file.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <stdlib.h>

#include "des/error.h"

namespace cosearch::scenarios::study {
namespace {

namespace fs = std::filesystem;

// A study file in a fresh directory, removed at the end; scenario = the repository's paper.ini.
class StudyFile : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "cosearch-study-XXXXXX").string();
    dir_ = mkdtemp(tmpl.data());
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string write(const std::string& body) {
    const std::string path = (dir_ / "s.ini").string();
    std::ofstream(path) << "[study]\nscenario = " << COSEARCH_SOURCE_DIR
                        << "/scenarios/paper.ini\n" << body;
    return path;
  }
  Plan load(const std::string& body) { return load_plan(write(body), (dir_ / "w").string()); }
  // The one-line message of the InputError that loading `body` throws ("" if none).
  std::string error(const std::string& body) {
    try {
      load(body);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

// 2 algorithms x 2 seeds x 3 grid values = 12 training cells; the evaluation plays 2
// baselines and @t.mappo (2 seeds x 3 values = 6 checkpoints) against one search policy: 8.
TEST_F(StudyFile, ExpandsTheGridAndTheEvaluations) {
  const Plan p = load(
      "seeds = 1, 2\n"
      "[train.t]\ntask = spectrum\nalgos = mappo, qmix\nepisodes = 10\nslots = 20\n"
      "grid.radio.switch_penalty = 0, 0.1, 0.2\n"
      "[eval.e]\nspectrum = random, fixed, @t.mappo\nsearch = greedy\nepisodes = 2\n");
  ASSERT_EQ(p.cells.size(), 12u + 8u);
  std::size_t evals = 0, learned = 0;
  for (const Cell& c : p.cells) {
    if (c.kind != CellKind::kEval) continue;
    ++evals;
    if (!c.spectrum_learned) continue;
    ++learned;
    ASSERT_EQ(c.deps.size(), 1u);
    const Cell& t = p.cells[c.deps[0]];
    EXPECT_EQ(t.algo, "mappo");
    // The evaluation plays at the penalty its checkpoint was trained with.
    EXPECT_EQ(c.params, t.params);
    EXPECT_EQ(c.train_seed, t.seed);
  }
  EXPECT_EQ(evals, 8u);
  EXPECT_EQ(learned, 6u);
}

TEST_F(StudyFile, KeysAreStableAndFollowTheCommand) {
  const std::string body = "[train.t]\ntask = spectrum\nalgos = mappo\nepisodes = 10\n";
  const Plan a = load(body);
  const Plan b = load(body);
  ASSERT_EQ(a.cells.size(), 1u);
  EXPECT_EQ(a.cells[0].key, b.cells[0].key);
  // Another schedule is another cell: a restarted study does not take it for the old one.
  const Plan c = load("[train.t]\ntask = spectrum\nalgos = mappo\nepisodes = 11\n");
  EXPECT_NE(a.cells[0].key, c.cells[0].key);
  EXPECT_EQ(a.cells[0].label, c.cells[0].label);
}

// Each bad input names the file and line, the key and the value.
TEST_F(StudyFile, BadFilesGiveOneClearError) {
  // Line numbers: the fixture writes [study] on line 1 and scenario on line 2.
  EXPECT_NE(error("[train.t]\ntask = spectrum\nalgos = mappo, ppo\n")
                .find("s.ini:5: algos = \"ppo\": expected mappo, ippo, qmix or iql"),
            std::string::npos);
  EXPECT_NE(error("[train.t]\ntask = flying\nalgos = mappo\n")
                .find("s.ini:4: task = \"flying\": expected spectrum or search"),
            std::string::npos);
  EXPECT_NE(error("[train.t]\ntask = spectrum\nalgos = mappo\nepisodes = many\n")
                .find("s.ini:6: episodes = \"many\": expected an integer"),
            std::string::npos);
  EXPECT_NE(error("[train.t]\ntask = spectrum\nalgos = mappo\ngrid.radio.nope = 1, 2\n")
                .find("s.ini:6: grid.radio.nope = \"1\""),
            std::string::npos);
  EXPECT_NE(error("[train.t]\ntask = spectrum\nalgos = mappo\nset.jammer.count = -4\n")
                .find("s.ini:6: set.jammer.count = \"-4\""),
            std::string::npos);
  EXPECT_NE(error("[train.t]\ntask = spectrum\nalgos = mappo\ncolour = red\n")
                .find("s.ini:6: colour = \"red\": unknown key in [train.t]"),
            std::string::npos);
  EXPECT_NE(error("[eval.e]\nspectrum = @missing\nsearch = greedy\n")
                .find("s.ini:4: spectrum = \"@missing\": no [train.missing] section above"),
            std::string::npos);
  EXPECT_NE(error("[eval.e]\nspectrum = randomly\nsearch = greedy\n")
                .find("s.ini:4: spectrum = \"randomly\": unknown policy"),
            std::string::npos);
  EXPECT_NE(error("[train.t]\ntask = search\nalgos = mappo\n[eval.e]\nspectrum = @t\n"
                  "search = greedy\n")
                .find("s.ini:7: spectrum = \"@t\": [train.t] trains the search task"),
            std::string::npos);
  EXPECT_NE(error("[runs]\n").find("s.ini:3: unknown section [runs]"), std::string::npos);
  EXPECT_NE(error("[train.t]\ntask = spectrum\ntask = search\n").find("s.ini:5: task = "
                                                                       "\"search\": duplicate key"),
            std::string::npos);
  EXPECT_NE(error("[train.t]\nalgos = mappo\n").find("task = \"\": [train.t] needs this key"),
            std::string::npos);
  // A scenario that does not exist is named with the study file's line.
  const std::string path = (dir_ / "t.ini").string();
  std::ofstream(path) << "[study]\nscenario = nowhere.ini\n";
  try {
    load_plan(path, (dir_ / "w").string());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.ini:2: scenario = \"nowhere.ini\": cannot read"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace cosearch::scenarios::study
