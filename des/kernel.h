#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "des/assert.h"
#include "des/time.h"

namespace cosearch::des {

/// Priority of an event among events at the same instant: lower runs first. 16 levels.
using Priority = std::uint8_t;
inline constexpr Priority kHighestPriority = 0;
inline constexpr Priority kDefaultPriority = 8;
inline constexpr Priority kLowestPriority = 15;

/// Largest payload an event may carry inline (bytes); checked at compile time.
inline constexpr std::size_t kMaxPayloadBytes = 48;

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
/// Storage: the queue is a 4-ary min-heap of 16-byte keys (time, priority, sequence, record
/// slot) packed into one unsigned 128-bit integer, so one comparison orders two events. Each
/// key names a fixed-size record holding the handler id and the payload inline. Records come
/// from a free list; after warm-up nothing allocates per event. Cancel flags the record in
/// O(1); the key is skipped when it reaches the top (lazy deletion, as ns-3).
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
    return push(t, type.id, priority, &payload, sizeof(T));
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

  /// Testing hook: the next sequence number. Sequence numbers have 36 bits; on overflow the
  /// kernel renumbers the pending events in order (O(n log n), once per 6.9e10 events).
  void set_next_sequence_for_testing(std::uint64_t seq) { next_seq_ = seq; }

 private:
  using RawFn = void (*)(void* ctx, void (*aux)(), const void* payload);
  __extension__ using Key = unsigned __int128;

  static constexpr int kSlotBits = 24;
  static constexpr int kSeqBits = 36;
  static constexpr std::uint64_t kSlotMask = (1ULL << kSlotBits) - 1;
  static constexpr std::uint64_t kSeqLimit = 1ULL << kSeqBits;

  struct Handler {
    RawFn fn;
    void* ctx;
    void (*aux)();
    std::uint32_t payload_size;
    std::string name;
  };
  struct Record {
    std::uint32_t generation = 1;
    std::uint16_t type = 0;
    std::uint8_t cancelled = 0;
    std::uint8_t priority = 0;
    alignas(8) unsigned char payload[kMaxPayloadBytes];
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
  EventId push(Time t, std::uint16_t type, Priority prio, const void* payload, std::size_t size);
  [[noreturn]] void throw_past(Time t) const;
  void renumber();
  void sift_up(std::size_t i, Key k);
  Key pop_top();
  bool run_one(Time limit);

  std::vector<Key> heap_;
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
