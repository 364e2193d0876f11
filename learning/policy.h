#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "learning/algo/ppo.h"
#include "learning/algo/qmix.h"
#include "learning/task.h"

namespace cosearch::learning {

// A trained learner as a file: the algorithm, its checkpoint, and the greedy policy that
// `cosearch run --spectrum|--search FILE` plays from it.

enum class Algorithm : std::uint8_t { kMappo, kIppo, kQmix, kIql };

/// "mappo" | "ippo" | "qmix" | "iql"; throws learning::Error for anything else.
Algorithm parse_algorithm(std::string_view name);
std::string_view algorithm_name(Algorithm a);
/// MAPPO or IPPO (policy gradient), as against QMIX or IQL (value based).
bool is_ppo(Algorithm a);

/// Writes the checkpoint file of a trained learner (the header, the algorithm's name, then
/// the algorithm's own state): exactly one of `ppo` and `qmix` is given.
void write_checkpoint(const std::string& path, Algorithm a, const Ppo* ppo, const Qmix* qmix);

/// A trained policy for greedy playback (the argmax of the actor's masked distribution, or
/// of the Q values), loaded from a checkpoint that train() wrote.
class Policy {
 public:
  virtual ~Policy() = default;
  /// Throws learning::Error when the file is not a learner checkpoint of this version.
  static std::unique_ptr<Policy> load(const std::string& path);
  virtual Algorithm algorithm() const = 0;
  virtual const TaskSpec& spec() const = 0;
  /// Agent `agent`'s action for its observation (obs_dim floats) and mask (num_actions).
  virtual int act(int agent, std::span<const float> obs, std::span<const std::uint8_t> mask) = 0;
};

}  // namespace cosearch::learning
