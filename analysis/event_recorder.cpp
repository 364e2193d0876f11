#include "analysis/event_recorder.h"

namespace cosearch::analysis {

EventRecorder::EventRecorder(RunWriter& writer, des::Kernel& kernel, std::int64_t episode)
    : writer_{writer}, kernel_{kernel}, episode_{episode} {
  if (!writer_.wants(TraceLevel::kFull)) return;
  handle_ = des::TraceSink::attach(kernel_, *this);
  attached_ = true;
}

EventRecorder::~EventRecorder() {
  if (attached_) kernel_.remove_observer(handle_);
}

void EventRecorder::on_event(const des::EventInfo& event) {
  const std::size_t type = event.type;
  if (type >= named_.size()) named_.resize(type + 1, false);
  if (!named_[type]) {
    writer_.add_event_type(event.type, kernel_.type_name(event.type));
    named_[type] = true;
  }
  writer_.add_event(EventRow{.episode = episode_,
                             .seq = event.sequence,
                             .time_ns = event.time.ns(),
                             .type = event.type,
                             .priority = event.priority});
  ++recorded_;
}

}  // namespace cosearch::analysis
