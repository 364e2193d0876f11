#include "learning/policy.h"

#include <optional>
#include <string>
#include <type_traits>
#include <utility>

#include "learning/checkpoint.h"
#include "learning/error.h"

namespace cosearch::learning {
namespace {

constexpr char kHeaderTag[] = "cosearch-learner";
constexpr char kPolicyTag[] = "cosearch-policy";  // export_policy(): actors and provenance

// The greedy policy of a trained Learner (Ppo or Qmix, whose Config is PpoConfig or
// QmixConfig): the argmax of the actor's masked distribution, or of the Q values.
template <class Learner, class Config>
class GreedyPolicy final : public Policy {
 public:
  GreedyPolicy(Algorithm a, const TaskSpec& t, const Config& c) : algo_{a}, learner_{t, c, 0} {}
  Algorithm algorithm() const override { return algo_; }
  const TaskSpec& spec() const override { return learner_.task(); }
  const std::string& provenance() const override { return provenance_; }
  int act(int agent, std::span<const float> obs, std::span<const std::uint8_t> mask) override {
    return learner_.greedy_action(agent, obs, mask);
  }

  /// Reads the learner's header from a copy of `r` (positioned after the file's preamble) to
  /// construct the learner, then loads everything through `r`: the whole learner from a
  /// checkpoint, the actors alone from a policy file (`provenance` set).
  static std::unique_ptr<Policy> load(Algorithm a, CheckpointReader& r,
                                      std::optional<std::string> provenance) {
    CheckpointReader h = r;
    TaskSpec t;
    Config c;
    Learner::read_header(h, t, c);
    auto p = std::make_unique<GreedyPolicy>(a, t, c);
    if constexpr (std::is_same_v<Learner, Ppo>) {
      if (provenance) {
        p->learner_.load_actors(r);
        p->provenance_ = std::move(*provenance);
        return p;
      }
    }
    p->learner_.load(r);
    return p;
  }

 private:
  Algorithm algo_;
  Learner learner_;
  std::string provenance_;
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

namespace {

// The reader of the MAPPO/IPPO checkpoint (or, with `policy_files`, policy file) at `path`,
// positioned at the learner's header; `algorithm` receives the file's algorithm name and
// `policy` whether it is a policy file.
CheckpointReader open_ppo(const std::string& path, bool policy_files, std::string& algorithm,
                          bool& policy) {
  CheckpointReader r = CheckpointReader::open(path);
  const std::string tag = r.str();
  if (tag != kHeaderTag && !(policy_files && tag == kPolicyTag)) {
    r.fail("expected section '" + std::string(kHeaderTag) + "'" +
           (policy_files ? " or '" + std::string(kPolicyTag) + "'" : std::string()) + ", found '" +
           tag + "'");
  }
  algorithm = r.str();
  if (!is_ppo(parse_algorithm(algorithm))) {
    r.fail("expected a MAPPO or IPPO learner (this one is " + algorithm + ")");
  }
  policy = tag == kPolicyTag;
  if (policy) (void)r.str();  // the provenance
  return r;
}

// The learner of open_ppo()'s file: a checkpoint restores everything, a policy file the
// actors (the rest as constructed).
std::unique_ptr<Ppo> load_ppo(const std::string& path, bool policy_files, std::string& algorithm) {
  bool policy = false;
  CheckpointReader r = open_ppo(path, policy_files, algorithm, policy);
  CheckpointReader h = r;
  TaskSpec t;
  PpoConfig c;
  Ppo::read_header(h, t, c);
  auto ppo = std::make_unique<Ppo>(t, c, 0);
  if (policy) {
    ppo->load_actors(r);
  } else {
    ppo->load(r);
  }
  return ppo;
}

}  // namespace

void export_policy(const std::string& checkpoint, const std::string& out,
                   std::string_view provenance, bool half) {
  std::string name;
  const std::unique_ptr<Ppo> ppo = load_ppo(checkpoint, false, name);
  CheckpointWriter w;
  w.tag(kPolicyTag);
  w.str(name);
  w.str(provenance);
  ppo->save_actors(w, half);
  w.save(out);
}

void read_ppo_header(const std::string& path, TaskSpec& task, PpoConfig& cfg) {
  std::string name;
  bool policy = false;
  CheckpointReader r = open_ppo(path, true, name, policy);
  Ppo::read_header(r, task, cfg);
}

void init_actors(const std::string& path, Ppo& into) {
  std::string name;
  const std::unique_ptr<Ppo> from = load_ppo(path, true, name);
  try {
    into.copy_actors(*from);
  } catch (const Error& e) {
    throw Error("policy " + path + ": " + e.what());
  }
}

std::unique_ptr<Policy> Policy::load(const std::string& path) {
  CheckpointReader r = CheckpointReader::open(path);
  const std::string tag = r.str();
  std::optional<std::string> provenance;
  if (tag != kHeaderTag && tag != kPolicyTag) {
    r.fail("expected section '" + std::string(kHeaderTag) + "' or '" + kPolicyTag + "', found '" +
           tag + "'");
  }
  const Algorithm a = parse_algorithm(r.str());
  if (tag == kPolicyTag) provenance = r.str();
  if (is_ppo(a)) return GreedyPolicy<Ppo, PpoConfig>::load(a, r, std::move(provenance));
  if (provenance) r.fail("a policy file of QMIX/IQL");
  return GreedyPolicy<Qmix, QmixConfig>::load(a, r, std::nullopt);
}

}  // namespace cosearch::learning
