#include "des/periodic.h"

#include <stdexcept>

namespace cosearch::des {

PeriodicClock::PeriodicClock(Kernel& kernel, Callback callback, void* ctx, std::string_view name,
                             Priority priority)
    : kernel_{kernel}, callback_{callback}, ctx_{ctx}, priority_{priority} {
  type_ = kernel_.register_handler<Tick>(
      +[](void* self, const Tick& t) { (*static_cast<PeriodicClock*>(self))(t); }, this, name);
}

void PeriodicClock::start(Time first, Time period, std::uint64_t first_tick) {
  if (period <= Time::zero()) throw std::invalid_argument("des::PeriodicClock: period must be > 0");
  stop();
  period_ = period;
  next_ = kernel_.schedule_at(first, type_, Tick{first_tick}, priority_);
}

void PeriodicClock::stop() {
  kernel_.cancel(next_);
  next_ = EventId{};
}

void PeriodicClock::operator()(const Tick& t) {
  // Schedule the next tick first so the callback may stop() the clock.
  next_ = kernel_.schedule_in(period_, type_, Tick{t.index + 1}, priority_);
  callback_(ctx_, t.index);
}

}  // namespace cosearch::des
