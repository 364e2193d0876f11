#include "learning/policy.h"

#include <string>

#include "learning/checkpoint.h"
#include "learning/error.h"

namespace cosearch::learning {
namespace {

constexpr char kHeaderTag[] = "cosearch-learner";

// The greedy policy of a trained Learner (Ppo or Qmix, whose Config is PpoConfig or
// QmixConfig): the argmax of the actor's masked distribution, or of the Q values.
template <class Learner, class Config>
class GreedyPolicy final : public Policy {
 public:
  GreedyPolicy(Algorithm a, const TaskSpec& t, const Config& c) : algo_{a}, learner_{t, c, 0} {}
  Algorithm algorithm() const override { return algo_; }
  const TaskSpec& spec() const override { return learner_.task(); }
  int act(int agent, std::span<const float> obs, std::span<const std::uint8_t> mask) override {
    return learner_.greedy_action(agent, obs, mask);
  }

  /// Reads the header of the checkpoint at `path` once to construct the learner, then loads
  /// everything through `r` (positioned after the algorithm's name).
  static std::unique_ptr<Policy> load(Algorithm a, const std::string& path, CheckpointReader& r) {
    CheckpointReader h = CheckpointReader::open(path);
    h.tag(kHeaderTag);
    h.str();
    TaskSpec t;
    Config c;
    Learner::read_header(h, t, c);
    auto p = std::make_unique<GreedyPolicy>(a, t, c);
    p->learner_.load(r);
    return p;
  }

 private:
  Algorithm algo_;
  Learner learner_;
};

}  // namespace

Algorithm parse_algorithm(std::string_view name) {
  if (name == "mappo") return Algorithm::kMappo;
  if (name == "ippo") return Algorithm::kIppo;
  if (name == "qmix") return Algorithm::kQmix;
  if (name == "iql") return Algorithm::kIql;
  throw Error("algorithm \"" + std::string(name) + "\": expected mappo, ippo, qmix or iql");
}

std::string_view algorithm_name(Algorithm a) {
  switch (a) {
    case Algorithm::kMappo: return "mappo";
    case Algorithm::kIppo: return "ippo";
    case Algorithm::kQmix: return "qmix";
    case Algorithm::kIql: return "iql";
  }
  return "?";
}

bool is_ppo(Algorithm a) { return a == Algorithm::kMappo || a == Algorithm::kIppo; }

void write_checkpoint(const std::string& path, Algorithm a, const Ppo* ppo, const Qmix* qmix) {
  CheckpointWriter w;
  w.tag(kHeaderTag);
  w.str(algorithm_name(a));
  if (ppo != nullptr) ppo->save(w);
  if (qmix != nullptr) qmix->save(w);
  w.save(path);
}

std::unique_ptr<Policy> Policy::load(const std::string& path) {
  CheckpointReader r = CheckpointReader::open(path);
  r.tag(kHeaderTag);
  const Algorithm a = parse_algorithm(r.str());
  if (is_ppo(a)) return GreedyPolicy<Ppo, PpoConfig>::load(a, path, r);
  return GreedyPolicy<Qmix, QmixConfig>::load(a, path, r);
}

}  // namespace cosearch::learning
