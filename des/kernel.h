#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "core/assert.h"
#include "des/time.h"

namespace cosearch::des {

/// Priority of an event among events at the same instant: lower runs first. 16 levels.
using Priority = std::uint8_t;
inline constexpr Priority kHighestPriority = 0;
inline constexpr Priority kDefaultPriority = 8;
inline constexpr Priority kLowestPriority = 15;

/// Largest payload an event may carry inline (bytes); checked at compile time.
inline constexpr std::size_t kMaxPayloadBytes = 40;

/// A typed handle for one registered event type. Scheduling a payload of another type
/// through it does not compile.
template <class T>
struct EventType {
  std::uint16_t id = 0xFFFF;
  bool valid() const { return id != 0xFFFF; }
};

/// Names one scheduled event. Always valid: a default-constructed id, or the id of an
/// event that already ran or was cancelled, is inert (cancel is then a no-op).
struct EventId {
  std::uint32_t slot = 0xFFFFFFFFu;
  std::uint32_t generation = 0;
  friend bool operator==(const EventId&, const EventId&) = default;
};

/// Thrown when an event is scheduled before now(): a modelling error, not user input.
class SchedulingError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// What an observer sees after every executed event.
struct EventInfo {
  Time time;
  std::uint64_t sequence;  ///< the kernel's counter at scheduling time
  std::uint16_t type;      ///< EventType<T>::id
  Priority priority;
  const void* payload;     ///< valid only during the observer call
  std::uint32_t payload_size;
};

/// The discrete-event kernel: one priority queue of events ordered by (time, priority,
/// sequence number at scheduling), so equal times run first-in first-out unless a priority
/// says otherwise. Nothing depends on registration order or heap internals.
///
/// Storage: each pending event owns a 64-byte record (payload inline, ordering key, type,
/// generation) in a pool whose free slots are reused last-in first-out, so the event a
/// handler schedules lands in the cache line the event just run left warm. The queue itself
/// is a binary radix heap on the event time (monotone: nothing is scheduled before now())
/// whose 16-byte keys (time, slot) are all it moves; the records of events about to run are
/// prefetched as their keys drop into the lowest buckets. The events of the current instant
/// move to a small binary heap ordered by (time, priority, sequence). Cancel flips the
/// record's generation (O(1)); the key is skipped when it comes up (lazy deletion, as ns-3).
/// After warm-up nothing allocates per event.
class Kernel {
 public:
  /// `reserve` pre-sizes the heap and the record pool (events pending at once).
  explicit Kernel(std::size_t reserve = 1024);
  Kernel(const Kernel&) = delete;
  Kernel& operator=(const Kernel&) = delete;

  /// Registers `handler` for payload type T: `handler(const T&)` runs for each such event.
  /// The handler object must outlive the kernel's use of it. `name` labels traces.
  template <class T, class H>
  EventType<T> register_handler(H& handler, std::string_view name = {}) {
    check_payload<T>();
    return EventType<T>{add_handler(&trampoline<T, H>, &handler, nullptr, sizeof(T), name)};
  }
  /// The same with a plain function and a context pointer.
  template <class T>
  EventType<T> register_handler(void (*fn)(void* ctx, const T&), void* ctx,
                                std::string_view name = {}) {
    check_payload<T>();
    // Round-trips through the generic void(*)() type, which is well-defined.
    return EventType<T>{add_handler(&fn_trampoline<T>, ctx, reinterpret_cast<void (*)()>(fn),
                                    sizeof(T), name)};
  }

  /// Schedules `payload` for `type` at absolute time `t` (>= now(), else SchedulingError).
  template <class T>
  EventId schedule_at(Time t, EventType<T> type, const T& payload,
                      Priority priority = kDefaultPriority) {
    COSEARCH_ASSERT(type.valid() && type.id < handlers_.size(), "unregistered event type");
    if (t < now_) throw_past(t);
    COSEARCH_ASSERT(priority <= kLowestPriority, "priority out of range");
    const std::uint32_t slot = acquire_slot();
    Record& r = records_[slot];
    r.order = (static_cast<std::uint64_t>(priority) << kSeqBits) | next_seq_++;
    r.type = type.id;
    std::memcpy(r.payload, &payload, sizeof(T));  // constant size: inlined
    return enqueue(t.ns(), slot);
  }
  /// Schedules at now() + dt (dt >= 0).
  template <class T>
  EventId schedule_in(Time dt, EventType<T> type, const T& payload,
                      Priority priority = kDefaultPriority) {
    return schedule_at(now_ + dt, type, payload, priority);
  }

  /// Cancels a pending event in O(1). Returns false (and does nothing) when the event already
  /// ran, was cancelled, or `id` is default-constructed.
  bool cancel(EventId id);
  /// True while the event is scheduled and neither run nor cancelled.
  bool is_pending(EventId id) const;

  /// Runs the next event. Returns false when no event is pending (or stop() was called).
  bool step();
  /// Runs until no event is pending or stop() is called.
  void run();
  /// Runs every event with time < t, then sets now() to t (unless stop() was called first).
  void run_until(Time t);
  /// Makes run() / run_until() return after the current event. Cleared when they start.
  void stop() { stopped_ = true; }

  Time now() const { return now_; }
  /// Events scheduled and not yet run or cancelled.
  std::size_t pending() const { return pending_; }
  std::uint64_t events_processed() const { return processed_; }
  /// The name given at registration (or "event#ID").
  const std::string& type_name(std::uint16_t type) const { return handlers_[type].name; }
  std::size_t type_count() const { return handlers_.size(); }

  /// Observers see every executed event after its handler returns. They must not schedule
  /// or mutate the model. Returns a handle for remove_observer.
  using ObserverFn = void (*)(void* ctx, const EventInfo&);
  std::size_t add_observer(ObserverFn fn, void* ctx);
  void remove_observer(std::size_t handle);

 private:
  using RawFn = void (*)(void* ctx, void (*aux)(), const void* payload);

  static constexpr int kSeqBits = 60;
  // Binary radix heap: bucket b (1..64) holds the times t > last_ whose highest bit that
  // differs from last_ is bit b - 1. (Wider digits move each key fewer times but spread the
  // keys over many more buffers; measured slower at every population here.)
  static constexpr std::size_t kBuckets = 65;
  // Keys that drop into buckets 1..kPrefetchBucket (times within about 1 us of the base) run
  // soon: their records are prefetched then, hiding the one random access per event. In the
  // hold model at 10^6 pending this took 5.0 M to 10.7 M events/CPU-s (6 and 8: 10.6 M; 4: 9.4 M).
  static constexpr std::size_t kPrefetchBucket = 10;

  struct Handler {
    RawFn fn;
    void* ctx;
    void (*aux)();
    std::uint32_t payload_size;
    std::string name;
  };
  /// One scheduled event, in the pool: one cache line.
  struct alignas(64) Record {
    std::uint64_t order;       // priority (4 bits) | sequence (60 bits)
    std::uint32_t generation;  // odd while the event is pending
    std::uint16_t type;
    alignas(8) unsigned char payload[kMaxPayloadBytes];
  };
  static_assert(sizeof(Record) == 64, "records are one cache line");
  /// What the radix heap moves: 16 bytes.
  struct Key {
    std::int64_t time_ns;
    std::uint64_t slot;
  };
  /// The instant heap orders by the full key, so it carries the order word.
  struct InstantKey {
    std::int64_t time_ns;
    std::uint64_t order;
    std::uint32_t slot;
  };
  struct Observer {
    ObserverFn fn;
    void* ctx;
  };

  template <class T>
  static constexpr void check_payload() {
    static_assert(std::is_trivially_copyable_v<T>, "event payloads must be trivially copyable");
    static_assert(sizeof(T) <= kMaxPayloadBytes, "event payload larger than kMaxPayloadBytes");
    static_assert(alignof(T) <= 8, "event payload over-aligned");
  }
  template <class T, class H>
  static void trampoline(void* ctx, void (*)(), const void* p) {
    (*static_cast<H*>(ctx))(*static_cast<const T*>(p));
  }
  template <class T>
  static void fn_trampoline(void* ctx, void (*aux)(), const void* p) {
    reinterpret_cast<void (*)(void*, const T&)>(aux)(ctx, *static_cast<const T*>(p));
  }

  std::uint16_t add_handler(RawFn fn, void* ctx, void (*aux)(), std::size_t size,
                            std::string_view name);
  /// Takes a free record (growing the pool when none is free).
  std::uint32_t acquire_slot() {
    if (!free_.empty()) {
      const std::uint32_t slot = free_.back();
      free_.pop_back();
      return slot;
    }
    return grow_pool();
  }
  std::uint32_t grow_pool();
  /// Queues the record in `slot` (order, type and payload set) for time t.
  EventId enqueue(std::int64_t t, std::uint32_t slot);
  [[noreturn]] void throw_past(Time t) const;
  std::size_t bucket_of(std::int64_t t) const {
    const auto x = static_cast<std::uint64_t>(t ^ last_);  // non-zero: t > last_
    return static_cast<std::size_t>(64 - __builtin_clzll(x));
  }
  /// The lowest non-empty bucket (requires occupied_ != 0).
  std::size_t lowest_bucket() const {
    return static_cast<std::size_t>(__builtin_ctzll(occupied_)) + 1;
  }
  void bucket_push(std::size_t b, const Key& k) {
    bucket_min_[b] = std::min(bucket_min_[b], k.time_ns);  // branch-free: empty = max
    occupied_ |= 1ULL << (b - 1);
    buckets_[b].push_back(k);
  }
  void now_push(std::int64_t t, std::uint32_t slot);
  /// Makes the bucketed minimum time the new base and moves its events to the instant heap.
  void refill();
  bool run_one(Time limit);

  std::vector<Key> buckets_[kBuckets];
  std::int64_t bucket_min_[kBuckets];  // earliest time in each bucket; int64 max when empty
  std::uint64_t occupied_ = 0;         // bit b - 1 set when bucket b is non-empty
  std::int64_t last_ = 0;           // the radix heap's base time; every bucketed time > last_
  std::vector<InstantKey> instant_;  // binary min-heap on (time, order): times <= last_
  std::vector<Record> records_;
  std::vector<std::uint32_t> free_;
  std::vector<Handler> handlers_;
  std::vector<Observer> observers_;
  Time now_{};
  std::uint64_t next_seq_ = 0;
  std::uint64_t processed_ = 0;
  std::size_t pending_ = 0;
  bool stopped_ = false;
};

}  // namespace cosearch::des
