#include "learning/policy.h"

#include <string>

#include "learning/checkpoint.h"
#include "learning/error.h"

namespace cosearch::learning {
namespace {

constexpr char kHeaderTag[] = "cosearch-learner";

class PpoPolicy final : public Policy {
 public:
  PpoPolicy(Algorithm a, const TaskSpec& t, const PpoConfig& c) : algo_{a}, ppo_{t, c, 0} {}
  Ppo& ppo() { return ppo_; }
  Algorithm algorithm() const override { return algo_; }
  const TaskSpec& spec() const override { return ppo_.task(); }
  int act(int agent, std::span<const float> obs, std::span<const std::uint8_t> mask) override {
    return ppo_.greedy_action(agent, obs, mask);
  }

 private:
  Algorithm algo_;
  Ppo ppo_;
};

class QmixPolicy final : public Policy {
 public:
  QmixPolicy(Algorithm a, const TaskSpec& t, const QmixConfig& c) : algo_{a}, q_{t, c, 0} {}
  Qmix& qmix() { return q_; }
  Algorithm algorithm() const override { return algo_; }
  const TaskSpec& spec() const override { return q_.task(); }
  int act(int agent, std::span<const float> obs, std::span<const std::uint8_t> mask) override {
    return q_.greedy_action(agent, obs, mask);
  }

 private:
  Algorithm algo_;
  Qmix q_;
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
  if (is_ppo(a)) {
    // Read the header once to construct, then load everything from the start.
    CheckpointReader h = CheckpointReader::open(path);
    h.tag(kHeaderTag);
    h.str();
    TaskSpec t;
    PpoConfig c;
    Ppo::read_header(h, t, c);
    auto p = std::make_unique<PpoPolicy>(a, t, c);
    p->ppo().load(r);
    return p;
  }
  CheckpointReader h = CheckpointReader::open(path);
  h.tag(kHeaderTag);
  h.str();
  TaskSpec t;
  QmixConfig c;
  Qmix::read_header(h, t, c);
  auto p = std::make_unique<QmixPolicy>(a, t, c);
  p->qmix().load(r);
  return p;
}

}  // namespace cosearch::learning
