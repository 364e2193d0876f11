#pragma once

#include <cstddef>

#include "des/kernel.h"

namespace cosearch::des {

/// Receives every executed event (attached through Kernel::add_observer). The SQLite store in
/// analysis implements it for the `trace = full` level. Implementations must not schedule or
/// change the model; the kernel's type_name() names each event's type.
class TraceSink {
 public:
  virtual ~TraceSink() = default;
  virtual void on_event(const EventInfo& event) = 0;

  /// Attaches `sink` to `kernel`; returns the handle for Kernel::remove_observer.
  static std::size_t attach(Kernel& kernel, TraceSink& sink) {
    return kernel.add_observer(
        +[](void* ctx, const EventInfo& e) { static_cast<TraceSink*>(ctx)->on_event(e); }, &sink);
  }
};

}  // namespace cosearch::des
