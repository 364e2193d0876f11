#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "learning/task.h"
#include "scenarios/config/scenario.h"
#include "scenarios/server/protocol.h"

namespace cosearch::scenarios::server {

/// What every session of one server shares: the base scenario and the task defaults.
struct ServeConfig {
  std::string scenario_text;            ///< the scenario file's text ("" = model defaults)
  std::string scenario_name;            ///< for messages ("paper.ini")
  std::vector<Override> overrides;      ///< from the command line, before each reset's own
  int spectrum_slots = 1000;            ///< MODEL §5: a spectrum episode is 1000 slots
  std::size_t max_message = kDefaultMaxMessage;
};

/// The tasks a session can serve, in the order `hello` lists them.
std::span<const std::string_view> served_tasks();

/// One client's environment: the protocol's state machine over a learning::Task, with no
/// networking (the server feeds it decoded requests; tests and the fuzzer call it directly).
/// States: no episode -> (reset) -> running -> (a step that ends the episode) -> ended ->
/// (reset) -> running ... A request that is wrong in this state is an error reply and leaves
/// the state as it was, except a failed reset, which ends any running episode.
class Session {
 public:
  explicit Session(const ServeConfig& config);
  ~Session();

  /// Handles one payload (a frame without its length prefix): decodes it, dispatches it and
  /// writes the reply frame into `out`. Never throws for bad input: problems become error
  /// replies. Returns false when the connection should close after sending the reply.
  bool handle(std::span<const std::uint8_t> payload, MessageWriter& out);

  /// Dispatches one decoded request (throws ProtocolError or InputError for a bad one).
  /// Returns false for `close`.
  bool dispatch(const Message& request, MessageWriter& out);

  bool episode_running() const { return running_; }
  /// The protocol version the last hello agreed on (1 until a hello asks for more).
  int version() const { return version_; }
  const learning::Task* task() const { return task_.get(); }

 private:
  void reset(const Message& request, MessageWriter& out);
  void step(const Message& request, MessageWriter& out);
  void write_arrays(MessageWriter& out);
  void write_compact(MessageWriter& out, const learning::StepOutcome& outcome);

  const ServeConfig& config_;
  Message request_;
  std::unique_ptr<learning::Task> task_;
  int task_kind_ = -1;
  std::string task_key_;  ///< task name + options + overrides the current task was built from
  std::string key_scratch_;
  learning::TaskSpec spec_{};
  int version_ = 1;
  bool running_ = false, ended_ = false;
  std::uint64_t seed_ = 0;          ///< the run seed whose episodes resets play
  std::uint64_t next_episode_ = 0;  ///< the episode of seed_ a reset without one plays
  std::int64_t step_ = 0;
  std::vector<int> actions_;
  std::vector<float> rewards_;
  std::vector<std::uint8_t> mask_;
  std::vector<learning::Metric> metrics_;
  std::vector<learning::Metric> info_;  ///< the step's info figures (names kept between steps)
  std::vector<Override> overrides_;
};

}  // namespace cosearch::scenarios::server
