#include "des/kernel.h"

#include <algorithm>

#include <fmt/format.h>

namespace cosearch::des {

// The queue is a radix heap (Ahuja, Mehlhorn, Orlin, Tarjan 1990) on the event time, which is
// monotone because nothing is scheduled before now(). Bucket b > 0 holds the keys whose time
// t has its highest bit differing from the base `last_` at position b - 1; all of them are
// later than `last_`, and lower buckets hold earlier times. When the instant heap runs dry,
// the lowest non-empty bucket holds the earliest time T (tracked per bucket): it becomes the
// base, its keys at T move to the instant heap and the rest fall into lower buckets. Each key
// moves only downwards, through a few hot sequential vectors; the instant heap orders the
// events of one time by (priority, sequence).
// Events scheduled at or before the base (at the current instant, or after a run of cancelled
// events moved the base past now()) join the instant heap directly, which orders by the full
// (time, priority, sequence) key, so the order is exact in every case.
// The heap moves 16-byte keys; the payload stays in the event's record. At a million pending
// events the records do not fit any cache, so a record is prefetched when its key lands in
// one of the lowest buckets, some dozens of events before it runs.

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
  std::fill(std::begin(bucket_min_), std::end(bucket_min_), Time::max().ns());
  instant_.reserve(64);
  records_.reserve(reserve);
  free_.reserve(reserve);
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

std::uint32_t Kernel::grow_pool() {
  if (records_.size() >= 0xFFFFFFFFu) throw std::length_error("des::Kernel: queue full");
  records_.emplace_back();
  records_.back().generation = 0;  // even: not pending
  return static_cast<std::uint32_t>(records_.size() - 1);
}

void Kernel::now_push(std::int64_t t, std::uint32_t slot) {
  instant_.push_back(InstantKey{t, records_[slot].order, slot});
  if (instant_.size() > 1) std::push_heap(instant_.begin(), instant_.end(), Later{});
}

EventId Kernel::enqueue(std::int64_t t, std::uint32_t slot) {
  const std::uint32_t gen = ++records_[slot].generation;  // odd: pending
  if (t <= last_) {
    now_push(t, slot);
  } else {
    bucket_push(bucket_of(t), Key{t, slot});
  }
  ++pending_;
  return EventId{slot, gen};
}

bool Kernel::cancel(EventId id) {
  if (!is_pending(id)) return false;
  ++records_[id.slot].generation;  // even: the key is skipped when it comes up
  --pending_;
  return true;
}

bool Kernel::is_pending(EventId id) const {
  return id.slot < records_.size() && (id.generation & 1) != 0 &&
         records_[id.slot].generation == id.generation;
}

void Kernel::refill() {
  const std::size_t b = lowest_bucket();
  const std::int64_t t = bucket_min_[b];
  occupied_ &= ~(1ULL << (b - 1));
  bucket_min_[b] = Time::max().ns();
  last_ = t;
  std::vector<Key>& src = buckets_[b];
  const Record* records = records_.data();
  for (const Key& k : src) {
    if (k.time_ns == t) {
      now_push(t, static_cast<std::uint32_t>(k.slot));
    } else {
      const std::size_t nb = bucket_of(k.time_ns);  // strictly lower than b
      if (nb <= kPrefetchBucket) __builtin_prefetch(records + k.slot);
      bucket_push(nb, k);
    }
  }
  src.clear();
}

bool Kernel::run_one(Time limit) {
  for (;;) {
    if (instant_.empty()) {
      if (occupied_ == 0) return false;
      if (bucket_min_[lowest_bucket()] >= limit.ns()) return false;
      refill();
    }
    const InstantKey top = instant_.front();
    if (top.time_ns >= limit.ns()) return false;
    if (instant_.size() > 1) std::pop_heap(instant_.begin(), instant_.end(), Later{});
    instant_.pop_back();
    Record& r = records_[top.slot];
    if ((r.generation & 1) == 0) {  // cancelled: the record is free now that its key is gone
      free_.push_back(top.slot);
      continue;
    }
    ++r.generation;
    // Copy out, then free the record before the handler runs: an event the handler schedules
    // reuses this warm cache line, and growing the pool cannot invalidate the payload.
    const std::uint16_t type = r.type;
    alignas(8) unsigned char payload[kMaxPayloadBytes];
    std::memcpy(payload, r.payload, kMaxPayloadBytes);
    free_.push_back(top.slot);
    --pending_;
    now_ = Time::from_ns(top.time_ns);
    const Handler& h = handlers_[type];
    h.fn(h.ctx, h.aux, payload);
    ++processed_;
    if (!observers_.empty()) {
      const EventInfo info{now_, top.order & ((1ULL << kSeqBits) - 1), type,
                           static_cast<Priority>(top.order >> kSeqBits), payload,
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
