#include "des/kernel.h"

#include <algorithm>

#include <fmt/format.h>

namespace cosearch::des {

// The queue is a radix heap (Ahuja, Mehlhorn, Orlin, Tarjan 1990) on the event time, which is
// monotone because nothing is scheduled before now(). Bucket b > 0 holds the events whose time
// t has its highest bit differing from the base `last_` at position b - 1; all of them are
// later than `last_`, and lower buckets hold earlier times. When the instant heap runs dry,
// the lowest non-empty bucket holds the earliest time T (tracked per bucket): it becomes the
// base, its events at T move to the instant heap and the rest fall into lower buckets. Each
// event moves only downwards, through a few hot sequential vectors; the instant heap orders
// the events of one time by (priority, sequence).
// Events scheduled at or before the base (at the current instant, or after a run of cancelled
// events moved the base past now()) join the instant heap directly, which orders by the full
// (time, priority, sequence) key, so the order is exact in every case.

namespace {
struct Later {
  bool operator()(const auto& a, const auto& b) const {
    return a.time_ns != b.time_ns ? a.time_ns > b.time_ns : a.order > b.order;
  }
};
}  // namespace

Kernel::Kernel(std::size_t reserve) {
  // Every bucket gets a little room up front, so a run whose clock first crosses a new
  // power of two of nanoseconds does not allocate then (a long run crosses dozens).
  for (auto& b : buckets_) b.reserve(16);
  instant_.reserve(64);
  generation_.reserve(reserve);
  free_.reserve(reserve);
  live_.reserve(reserve / 64 + 1);
}

std::uint16_t Kernel::add_handler(RawFn fn, void* ctx, void (*aux)(), std::size_t size,
                                  std::string_view name) {
  if (handlers_.size() >= 0xFFFF) throw std::length_error("des::Kernel: too many event types");
  const auto id = static_cast<std::uint16_t>(handlers_.size());
  handlers_.push_back(Handler{fn, ctx, aux, static_cast<std::uint32_t>(size),
                              name.empty() ? fmt::format("event#{}", id) : std::string(name)});
  return id;
}

void Kernel::throw_past(Time t) const {
  throw SchedulingError(
      fmt::format("des::Kernel: cannot schedule an event at {} before now() = {}", t, now_));
}

void Kernel::bucket_push(const Entry& e) {
  const std::size_t b = bucket_of(e.time_ns);
  const std::uint64_t bit = 1ULL << (b - 1);
  if ((occupied_ & bit) == 0 || e.time_ns < bucket_min_[b]) bucket_min_[b] = e.time_ns;
  occupied_ |= bit;
  buckets_[b].push_back(e);
}

void Kernel::now_push(const Entry& e) {
  instant_.push_back(e);
  std::push_heap(instant_.begin(), instant_.end(), Later{});
}

EventId Kernel::push(Entry& e) {
  std::uint32_t slot;
  if (!free_.empty()) {
    slot = free_.back();
    free_.pop_back();
  } else {
    if (generation_.size() >= 0xFFFFFFFFu) throw std::length_error("des::Kernel: queue full");
    slot = static_cast<std::uint32_t>(generation_.size());
    generation_.push_back(0);
    if ((slot >> 6) >= live_.size()) live_.push_back(0);
  }
  const std::uint32_t gen = ++generation_[slot];
  set_live(slot, true);

  const auto prio = static_cast<std::uint64_t>(e.reserved);
  COSEARCH_ASSERT(prio <= kLowestPriority, "priority out of range");
  e.order = (prio << kSeqBits) | next_seq_++;
  e.slot = slot;
  e.reserved = 0;
  if (e.time_ns <= last_) {
    now_push(e);
  } else {
    bucket_push(e);
  }
  ++pending_;
  ++queued_;
  return EventId{slot, gen};
}

bool Kernel::cancel(EventId id) {
  if (id.slot >= generation_.size()) return false;
  if (generation_[id.slot] != id.generation || !is_live(id.slot)) return false;
  set_live(id.slot, false);
  --pending_;
  return true;
}

bool Kernel::is_pending(EventId id) const {
  return id.slot < generation_.size() && generation_[id.slot] == id.generation &&
         is_live(id.slot);
}

std::int64_t Kernel::bucket_min_time() const { return bucket_min_[lowest_bucket()]; }

void Kernel::refill(std::int64_t t) {
  const std::size_t b = lowest_bucket();
  occupied_ &= ~(1ULL << (b - 1));
  last_ = t;
  std::vector<Entry>& src = buckets_[b];
  for (const Entry& e : src) {
    if (e.time_ns == t) {
      now_push(e);
    } else {
      bucket_push(e);  // strictly lower bucket than b
    }
  }
  src.clear();
}

bool Kernel::run_one(Time limit) {
  for (;;) {
    if (instant_.empty()) {
      if (occupied_ == 0) return false;
      const std::int64_t t = bucket_min_time();
      if (t >= limit.ns()) return false;
      refill(t);
    }
    if (instant_.front().time_ns >= limit.ns()) return false;
    std::pop_heap(instant_.begin(), instant_.end(), Later{});
    // Copy out: the handler may schedule, which can reallocate the instant heap.
    const Entry e = instant_.back();
    const std::uint32_t slot = e.slot;
    const std::int64_t t = e.time_ns;
    const std::uint16_t type = e.type;
    const std::uint64_t order = e.order;
    const Handler& h = handlers_[type];
    const unsigned char* payload = e.payload;
    instant_.pop_back();
    --queued_;
    free_.push_back(slot);
    if (!is_live(slot)) continue;  // cancelled
    set_live(slot, false);
    --pending_;
    now_ = Time::from_ns(t);
    h.fn(h.ctx, h.aux, payload);
    ++processed_;
    if (!observers_.empty()) {
      const EventInfo info{now_, order & ((1ULL << kSeqBits) - 1), type,
                           static_cast<Priority>(order >> kSeqBits), payload,
                           handlers_[type].payload_size};
      for (const Observer& o : observers_) {
        if (o.fn != nullptr) o.fn(o.ctx, info);
      }
    }
    return true;
  }
}

bool Kernel::step() {
  stopped_ = false;
  return run_one(Time::max());
}

void Kernel::run() {
  stopped_ = false;
  while (!stopped_ && run_one(Time::max())) {
  }
}

void Kernel::run_until(Time t) {
  stopped_ = false;
  while (!stopped_ && run_one(t)) {
  }
  if (!stopped_ && t > now_) now_ = t;
}

std::size_t Kernel::add_observer(ObserverFn fn, void* ctx) {
  for (std::size_t i = 0; i < observers_.size(); ++i) {
    if (observers_[i].fn == nullptr) {
      observers_[i] = Observer{fn, ctx};
      return i;
    }
  }
  observers_.push_back(Observer{fn, ctx});
  return observers_.size() - 1;
}

void Kernel::remove_observer(std::size_t handle) {
  if (handle < observers_.size()) observers_[handle] = Observer{nullptr, nullptr};
  while (!observers_.empty() && observers_.back().fn == nullptr) observers_.pop_back();
}

}  // namespace cosearch::des
