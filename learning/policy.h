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

/// Writes the policy file of the MAPPO/IPPO checkpoint at `checkpoint` to `out`: the header
/// and the actors only, without the critics, optimiser moments, value normalisers and random
/// streams (a third or less of the bytes), and `provenance`, free text saying where it came
/// from. Policy::load plays it exactly as the checkpoint. Throws learning::Error for a file
/// that is not a MAPPO/IPPO checkpoint. `half` stores the weights rounded to binary16 (half
/// the bytes again; the file then plays the rounded weights, which may break a near tie
/// between two actions the other way).
void export_policy(const std::string& checkpoint, const std::string& out,
                   std::string_view provenance, bool half = false);

/// Sets the actors of `into` to those of the MAPPO/IPPO checkpoint or policy file at `path`
/// (Ppo::copy_actors: the critics, optimiser moments and streams stay `into`'s), the warm
/// start of TrainerConfig::init_policy. Throws learning::Error naming the file when it is not
/// such a file or its actors do not fit `into`'s.
void init_actors(const std::string& path, Ppo& into);
/// The task and config in the header of the MAPPO/IPPO checkpoint or policy file at `path`
/// (read without building its networks). Throws learning::Error naming the file otherwise.
void read_ppo_header(const std::string& path, TaskSpec& task, PpoConfig& cfg);

/// A trained policy for greedy playback (the argmax of the actor's masked distribution, or
/// of the Q values), loaded from a checkpoint that train() wrote or a policy file that
/// export_policy() wrote.
class Policy {
 public:
  virtual ~Policy() = default;
  /// Throws learning::Error when the file is not a learner checkpoint of this version.
  static std::unique_ptr<Policy> load(const std::string& path);
  virtual Algorithm algorithm() const = 0;
  virtual const TaskSpec& spec() const = 0;
  /// A policy file's provenance text; empty for a checkpoint.
  virtual const std::string& provenance() const = 0;
  /// Agent `agent`'s action for its observation (obs_dim floats) and mask (num_actions).
  virtual int act(int agent, std::span<const float> obs, std::span<const std::uint8_t> mask) = 0;
};

}  // namespace cosearch::learning
