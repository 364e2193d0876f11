#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "analysis/run_writer.h"
#include "des/kernel.h"
#include "des/trace_sink.h"

namespace cosearch::analysis {

/// The trace sink of `trace = full`: buffers one EventRow per executed kernel event of one
/// episode into a RunWriter (and each event type's name, once), so the events reach the
/// database with the rest of the run in its single transaction. Attaches itself to the kernel
/// on construction when the writer wants full traces (otherwise does nothing) and detaches on
/// destruction; construct one per episode (per kernel):
///
///   analysis::EventRecorder recorder(writer, kernel, episode);
///   kernel.run_until(end);
class EventRecorder final : public des::TraceSink {
 public:
  EventRecorder(RunWriter& writer, des::Kernel& kernel, std::int64_t episode);
  ~EventRecorder() override;
  EventRecorder(const EventRecorder&) = delete;
  EventRecorder& operator=(const EventRecorder&) = delete;

  void on_event(const des::EventInfo& event) override;
  /// Events recorded so far by this recorder.
  std::uint64_t recorded() const { return recorded_; }

 private:
  RunWriter& writer_;
  des::Kernel& kernel_;
  std::int64_t episode_;
  std::size_t handle_ = 0;
  bool attached_ = false;
  std::uint64_t recorded_ = 0;
  std::vector<bool> named_;
};

}  // namespace cosearch::analysis
