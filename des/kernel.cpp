#include "des/kernel.h"

#include <algorithm>

#include <fmt/format.h>

namespace cosearch::des {

// Key layout, most significant first: time (64 bits, never negative: now() starts at 0 and
// nothing is scheduled before now) | priority (4) | sequence (36) | record slot (24).
// Ordering the keys as unsigned integers is exactly the (time, priority, sequence) order;
// the slot bits never decide since sequence numbers are unique.

Kernel::Kernel(std::size_t reserve) {
  heap_.reserve(reserve);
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

EventId Kernel::push(Time t, std::uint16_t type, Priority prio, const void* payload,
                     std::size_t size) {
  std::uint32_t slot;
  if (!free_.empty()) {
    slot = free_.back();
    free_.pop_back();
  } else {
    if (records_.size() > kSlotMask) {
      throw std::length_error("des::Kernel: more than 2^24 events pending");
    }
    slot = static_cast<std::uint32_t>(records_.size());
    records_.emplace_back();
  }
  Record& r = records_[slot];
  r.type = type;
  r.cancelled = 0;
  r.priority = prio;
  std::memcpy(r.payload, payload, size);

  if (next_seq_ >= kSeqLimit) renumber();
  COSEARCH_ASSERT(prio <= kLowestPriority, "priority out of range");
  const std::uint64_t low = (static_cast<std::uint64_t>(prio & 0xF) << (kSeqBits + kSlotBits)) |
                            (next_seq_ << kSlotBits) | slot;
  ++next_seq_;
  const Key k = (static_cast<Key>(static_cast<std::uint64_t>(t.ns())) << 64) | low;
  heap_.push_back(k);
  sift_up(heap_.size() - 1, k);
  ++pending_;
  return EventId{slot, r.generation};
}

void Kernel::sift_up(std::size_t i, Key k) {
  Key* h = heap_.data();
  while (i > 0) {
    const std::size_t parent = (i - 1) >> 2;
    if (h[parent] <= k) break;
    h[i] = h[parent];
    i = parent;
  }
  h[i] = k;
}

Kernel::Key Kernel::pop_top() {
  Key* h = heap_.data();
  const Key top = h[0];
  const Key last = h[heap_.size() - 1];
  heap_.pop_back();
  const std::size_t n = heap_.size();
  if (n == 0) return top;
  // Hole sift-down of `last` from the root; 4 children share one 64-byte cache line.
  std::size_t i = 0;
  for (;;) {
    const std::size_t c = 4 * i + 1;
    if (c >= n) break;
    std::size_t m = c;
    Key mk = h[c];
    if (c + 3 < n) {
      const std::size_t a = h[c + 1] < h[c] ? c + 1 : c;
      const std::size_t b = h[c + 3] < h[c + 2] ? c + 3 : c + 2;
      m = h[b] < h[a] ? b : a;
      mk = h[m];
    } else {
      for (std::size_t j = c + 1; j < n; ++j) {
        if (h[j] < mk) {
          mk = h[j];
          m = j;
        }
      }
    }
    if (last <= mk) break;
    h[i] = mk;
    i = m;
  }
  h[i] = last;
  return top;
}

bool Kernel::cancel(EventId id) {
  if (id.slot >= records_.size()) return false;
  Record& r = records_[id.slot];
  if (r.generation != id.generation || r.cancelled) return false;
  r.cancelled = 1;
  --pending_;
  return true;
}

bool Kernel::is_pending(EventId id) const {
  if (id.slot >= records_.size()) return false;
  const Record& r = records_[id.slot];
  return r.generation == id.generation && !r.cancelled;
}

bool Kernel::run_one(Time limit) {
  while (!heap_.empty()) {
    const Key top = heap_[0];
    const auto t = static_cast<std::int64_t>(static_cast<std::uint64_t>(top >> 64));
    if (t >= limit.ns()) return false;
    pop_top();
    const auto low = static_cast<std::uint64_t>(top);
    const auto slot = static_cast<std::uint32_t>(low & kSlotMask);
    Record& r = records_[slot];
    // Retire the record before dispatch: the handler may schedule into this very slot.
    ++r.generation;
    free_.push_back(slot);
    if (r.cancelled) continue;
    --pending_;
    now_ = Time::from_ns(t);
    const Handler& h = handlers_[r.type];
    alignas(8) unsigned char payload[kMaxPayloadBytes];
    std::memcpy(payload, r.payload, h.payload_size);
    const std::uint16_t type = r.type;
    const Priority prio = r.priority;
    h.fn(h.ctx, h.aux, payload);
    ++processed_;
    if (!observers_.empty()) {
      const EventInfo info{now_, (low >> kSlotBits) & (kSeqLimit - 1), type, prio, payload,
                           handlers_[type].payload_size};
      for (const Observer& o : observers_) {
        if (o.fn != nullptr) o.fn(o.ctx, info);
      }
    }
    return true;
  }
  return false;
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

void Kernel::renumber() {
  // Drop cancelled keys, sort the rest (a sorted array is a valid heap) and reassign
  // sequence numbers 0..n-1 in the same order, so the run order is unchanged.
  std::vector<Key> live;
  live.reserve(heap_.size());
  for (Key k : heap_) {
    const auto slot = static_cast<std::uint32_t>(static_cast<std::uint64_t>(k) & kSlotMask);
    if (records_[slot].cancelled) {
      ++records_[slot].generation;
      free_.push_back(slot);
    } else {
      live.push_back(k);
    }
  }
  std::sort(live.begin(), live.end());
  std::uint64_t seq = 0;
  for (Key& k : live) {
    const auto low = static_cast<std::uint64_t>(k);
    const std::uint64_t prio = low >> (kSeqBits + kSlotBits);
    const std::uint64_t slot = low & kSlotMask;
    const std::uint64_t nl = (prio << (kSeqBits + kSlotBits)) | (seq++ << kSlotBits) | slot;
    k = (k >> 64 << 64) | nl;
  }
  heap_ = std::move(live);
  heap_.reserve(records_.capacity());
  next_seq_ = seq;
}

}  // namespace cosearch::des
