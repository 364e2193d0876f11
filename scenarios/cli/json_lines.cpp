#include "scenarios/cli/json_lines.h"

#include "analysis/json_writer.h"

namespace cosearch::scenarios {
namespace {

double metric(const std::vector<learning::Metric>& ms, const std::string& name) {
  for (const auto& m : ms) {
    if (m.name == name) return m.value;
  }
  return 0;
}

}  // namespace

std::string train_episode_json(const std::string& task, const learning::EpisodeReport& r,
                               bool ppo) {
  std::string line;
  analysis::JsonWriter w(line);
  w.begin_object().key("episode").value(std::int64_t{r.episode}).key("reward").value(r.reward);
  if (task == "spectrum") w.key("mean_reward").value(r.mean_reward);
  w.key("steps").value(std::int64_t{r.steps}).key("wall_s").value(r.wall_s);
  if (task == "spectrum") {
    w.key("genie_fraction").value(metric(r.metrics, "genie_fraction"));
  } else {
    w.key("cycles").value(static_cast<std::int64_t>(metric(r.metrics, "cycles")));
    w.key("coverage").value(metric(r.metrics, "coverage"));
  }
  w.key("learner").begin_object();
  if (r.updates > 0) {
    w.key("updates").value(std::int64_t{r.updates});
    if (ppo && r.imitation) w.key("imitation").value(true);  // policy_loss: cross-entropy
    if (ppo) {
      w.key("policy_loss").value(r.ppo.policy_loss).key("value_loss").value(r.ppo.value_loss);
      w.key("entropy").value(r.ppo.entropy).key("approx_kl").value(r.ppo.approx_kl);
      w.key("clip_fraction").value(r.ppo.clip_fraction);
      // learning.imitation_anchor: the teacher's labels' cross-entropy beside the surrogate.
      if (!r.imitation && r.ppo.anchor_loss > 0) w.key("anchor_loss").value(r.ppo.anchor_loss);
    } else {
      w.key("td_loss").value(r.td_loss).key("epsilon").value(r.epsilon);
    }
  }
  w.end_object().end_object();
  line += '\n';
  return line;
}

}  // namespace cosearch::scenarios
