#pragma once

#include <cstdint>
#include <string_view>

#include "des/kernel.h"

namespace cosearch::des {

/// A clock on top of the kernel: calls `callback(ctx, tick)` at phase, phase + period,
/// phase + 2 period, ... until stopped (a slot clock, a jammer's hop clock). The tick index
/// counts from 0. The clock keeps exactly one event pending while it runs.
class PeriodicClock {
 public:
  using Callback = void (*)(void* ctx, std::uint64_t tick);

  PeriodicClock(Kernel& kernel, Callback callback, void* ctx, std::string_view name = "clock",
                Priority priority = kDefaultPriority);
  /// Convenience: `target.on_tick(tick)` on an object.
  template <class H>
  static PeriodicClock for_object(Kernel& kernel, H& target, std::string_view name = "clock",
                                  Priority priority = kDefaultPriority) {
    return PeriodicClock(
        kernel, [](void* c, std::uint64_t tick) { static_cast<H*>(c)->on_tick(tick); }, &target,
        name, priority);
  }
  PeriodicClock(PeriodicClock&&) = delete;
  PeriodicClock(const PeriodicClock&) = delete;

  /// Starts ticking at absolute time `first` (>= now) with `period` (> 0); a running clock
  /// restarts. `first_tick` numbers the first tick.
  void start(Time first, Time period, std::uint64_t first_tick = 0);
  /// Cancels the pending tick; the clock can be started again.
  void stop();
  bool running() const { return kernel_.is_pending(next_); }
  Time period() const { return period_; }

 private:
  struct Tick {
    std::uint64_t index;
  };
  void operator()(const Tick& t);
  friend class Kernel;

  Kernel& kernel_;
  Callback callback_;
  void* ctx_;
  Priority priority_;
  EventType<Tick> type_;
  EventId next_{};
  Time period_{};
};

}  // namespace cosearch::des
