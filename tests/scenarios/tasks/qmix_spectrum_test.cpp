// A short QMIX run on the spectrum task (MODEL §5) with a fixed seed: the greedy-with-little-
// exploration episodes at the end choose better channels than the first, random ones.
#include <algorithm>
#include <cstdio>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

#include "learning/trainer.h"
#include "scenarios/tasks/tasks.h"

namespace cosearch::scenarios {
namespace {

TEST(SpectrumQmix, AShortRunImprovesOnItsFirstEpisodes) {
  const Scenario sc = Scenario::defaults();
  learning::TrainerConfig cfg;
  cfg.algorithm = learning::Algorithm::kQmix;
  cfg.episodes = 40;
  cfg.seed = 1;
  cfg.qmix.mixer = true;
  cfg.qmix.agent.hidden = sc.learning.spectrum_hidden;
  cfg.qmix.learning_starts = 200;
  cfg.qmix.epsilon_anneal_episodes = 10;
  std::vector<double> genie;
  const auto on_episode = [&](const learning::EpisodeReport& r) {
    for (const learning::Metric& m : r.metrics) {
      if (m.name == "genie_fraction") genie.push_back(m.value);
    }
  };
  learning::train([&](int) { return std::make_unique<SpectrumTask>(sc, 200); }, cfg, on_episode);
  ASSERT_EQ(genie.size(), 40u);
  const double first = std::accumulate(genie.begin(), genie.begin() + 5, 0.0) / 5;
  const double last = std::accumulate(genie.end() - 5, genie.end(), 0.0) / 5;
  std::fprintf(stderr, "genie fraction, episodes 0-4: %.4f, 35-39: %.4f\n", first, last);
  // Measured with this seed: 0.7924 (epsilon 1 falling to 0.62) to 0.9414 (epsilon 0.05).
  EXPECT_GT(last, first + 0.05) << "first " << first << ", last " << last;
}

}  // namespace
}  // namespace cosearch::scenarios
