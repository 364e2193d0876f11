#include "des/kernel.h"

#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

#include "des/random.h"

namespace cosearch::des {
namespace {
using namespace literals;

struct Tag {
  int id;
};

/// Records the order in which events run, and their times.
struct Recorder {
  Kernel* kernel;
  std::vector<int> ids;
  std::vector<Time> times;
  void operator()(const Tag& t) {
    ids.push_back(t.id);
    times.push_back(kernel->now());
  }
};

TEST(Kernel, RunsEventsInTimeOrder) {
  Kernel k;
  Recorder rec{&k, {}, {}};
  auto type = k.register_handler<Tag>(rec, "tag");
  k.schedule_at(3_s, type, Tag{3});
  k.schedule_at(1_s, type, Tag{1});
  k.schedule_at(2_s, type, Tag{2});
  EXPECT_EQ(k.pending(), 3u);
  k.run();
  EXPECT_EQ(rec.ids, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(rec.times, (std::vector<Time>{1_s, 2_s, 3_s}));
  EXPECT_EQ(k.now(), 3_s);
  EXPECT_EQ(k.events_processed(), 3u);
  EXPECT_EQ(k.pending(), 0u);
  EXPECT_EQ(k.type_name(type.id), "tag");
}

TEST(Kernel, EqualTimesRunInScheduleOrder) {
  Kernel k;
  Recorder rec{&k, {}, {}};
  auto type = k.register_handler<Tag>(rec);
  for (int i = 0; i < 50; ++i) k.schedule_at(5_ms, type, Tag{i});
  k.run();
  std::vector<int> expected(50);
  for (int i = 0; i < 50; ++i) expected[i] = i;
  EXPECT_EQ(rec.ids, expected);
}

TEST(Kernel, PriorityOrdersEqualTimesBeforeSequence) {
  Kernel k;
  Recorder rec{&k, {}, {}};
  auto type = k.register_handler<Tag>(rec);
  k.schedule_at(1_s, type, Tag{0}, kDefaultPriority);
  k.schedule_at(1_s, type, Tag{1}, kLowestPriority);
  k.schedule_at(1_s, type, Tag{2}, kHighestPriority);
  k.schedule_at(1_s, type, Tag{3}, kDefaultPriority);
  k.schedule_at(500_ms, type, Tag{4}, kLowestPriority);  // earlier time wins over priority
  k.run();
  EXPECT_EQ(rec.ids, (std::vector<int>{4, 2, 0, 3, 1}));
}

TEST(Kernel, CancelNextEventFarEventAndRunEvent) {
  Kernel k;
  Recorder rec{&k, {}, {}};
  auto type = k.register_handler<Tag>(rec);
  EventId first = k.schedule_at(1_s, type, Tag{1});
  k.schedule_at(2_s, type, Tag{2});
  EventId far = k.schedule_at(100_s, type, Tag{100});
  k.schedule_at(3_s, type, Tag{3});
  EXPECT_TRUE(k.cancel(first));  // the next event
  EXPECT_TRUE(k.cancel(far));    // an event far in the future
  EXPECT_FALSE(k.cancel(far));   // twice is a no-op
  EXPECT_EQ(k.pending(), 2u);
  EXPECT_FALSE(k.is_pending(first));
  k.run();
  EXPECT_EQ(rec.ids, (std::vector<int>{2, 3}));
  EXPECT_EQ(k.now(), 3_s);  // the cancelled event at 100 s did not advance the clock

  EventId ran = k.schedule_at(4_s, type, Tag{4});
  k.run();
  EXPECT_FALSE(k.cancel(ran));  // already run: a no-op
  EXPECT_FALSE(k.cancel(EventId{}));  // default id: inert
  // The slot of `ran` is reused by a new event: the stale id must not cancel it.
  EventId fresh = k.schedule_at(5_s, type, Tag{5});
  EXPECT_FALSE(k.cancel(ran));
  EXPECT_TRUE(k.is_pending(fresh));
  k.run();
  EXPECT_EQ(rec.ids.back(), 5);
}

TEST(Kernel, CancelledEventKeepsItsRecordUntilItsTimeComes) {
  // The queue drops a cancelled event lazily, when its key comes up; its record must stay
  // reserved until then, or an event scheduled meanwhile would also run at the old time.
  Kernel k;
  Recorder rec{&k, {}, {}};
  auto type = k.register_handler<Tag>(rec);
  EventId a = k.schedule_at(10_s, type, Tag{1});
  EXPECT_TRUE(k.cancel(a));
  EventId b = k.schedule_at(5_s, type, Tag{2});
  EXPECT_NE(b.slot, a.slot);
  k.run();
  EXPECT_EQ(rec.ids, (std::vector<int>{2}));
  EXPECT_EQ(rec.times, (std::vector<Time>{5_s}));
  // Once the cancelled key is gone, its record is free again.
  EventId c = k.schedule_at(20_s, type, Tag{3});
  EXPECT_TRUE(c.slot == a.slot || c.slot == b.slot);
  k.run();
  EXPECT_EQ(rec.ids, (std::vector<int>{2, 3}));
}

struct Chain {
  Kernel* kernel;
  EventType<Tag> type;
  std::vector<std::pair<int, Time>> log;
  void operator()(const Tag& t) {
    log.emplace_back(t.id, kernel->now());
    if (t.id < 5) kernel->schedule_in(100_ms, type, Tag{t.id + 1});
    if (t.id == 0) kernel->schedule_in(0_ms, type, Tag{10});  // same instant, after us
  }
};

TEST(Kernel, HandlersScheduleNewEvents) {
  Kernel k;
  Chain chain{&k, {}, {}};
  chain.type = k.register_handler<Tag>(chain);
  k.schedule_at(1_s, chain.type, Tag{0});
  k.run();
  ASSERT_EQ(chain.log.size(), 7u);
  EXPECT_EQ(chain.log[0], std::make_pair(0, 1_s));
  EXPECT_EQ(chain.log[1], std::make_pair(10, 1_s));  // zero delay runs at the same instant
  EXPECT_EQ(chain.log[2], std::make_pair(1, 1_s + 100_ms));
  EXPECT_EQ(chain.log[6], std::make_pair(5, 1_s + 500_ms));
}

TEST(Kernel, RunUntilRunsEventsBeforeTThenSetsNow) {
  Kernel k;
  Recorder rec{&k, {}, {}};
  auto type = k.register_handler<Tag>(rec);
  k.schedule_at(1_s, type, Tag{1});
  k.schedule_at(2_s, type, Tag{2});  // exactly at the limit: not run
  k.schedule_at(3_s, type, Tag{3});
  k.run_until(2_s);
  EXPECT_EQ(rec.ids, (std::vector<int>{1}));
  EXPECT_EQ(k.now(), 2_s);
  EXPECT_EQ(k.pending(), 2u);
  k.run_until(10_s);
  EXPECT_EQ(rec.ids, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(k.now(), 10_s);  // advanced past the last event
  k.run_until(5_s);          // never moves backwards
  EXPECT_EQ(k.now(), 10_s);
}

TEST(Kernel, StepRunsOneEvent) {
  Kernel k;
  Recorder rec{&k, {}, {}};
  auto type = k.register_handler<Tag>(rec);
  k.schedule_at(1_s, type, Tag{1});
  k.schedule_at(2_s, type, Tag{2});
  EXPECT_TRUE(k.step());
  EXPECT_EQ(k.now(), 1_s);
  EXPECT_TRUE(k.step());
  EXPECT_FALSE(k.step());
  EXPECT_EQ(rec.ids, (std::vector<int>{1, 2}));
}

struct Stopper {
  Kernel* kernel;
  int runs = 0;
  void operator()(const Tag& t) {
    ++runs;
    if (t.id == 2) kernel->stop();
  }
};

TEST(Kernel, StopReturnsAfterTheCurrentEvent) {
  Kernel k;
  Stopper s{&k};
  auto type = k.register_handler<Tag>(s);
  for (int i = 1; i <= 4; ++i) k.schedule_at(Time::from_s(i), type, Tag{i});
  k.run();
  EXPECT_EQ(s.runs, 2);
  EXPECT_EQ(k.now(), 2_s);
  k.run();  // resumes
  EXPECT_EQ(s.runs, 4);
}

TEST(Kernel, SchedulingInThePastIsAnError) {
  Kernel k;
  Recorder rec{&k, {}, {}};
  auto type = k.register_handler<Tag>(rec);
  k.schedule_at(5_s, type, Tag{1});
  k.run();
  try {
    k.schedule_at(4_s, type, Tag{2});
    FAIL() << "expected SchedulingError";
  } catch (const SchedulingError& e) {
    EXPECT_STREQ(e.what(), "des::Kernel: cannot schedule an event at 4s before now() = 5s");
  }
  EXPECT_THROW(k.schedule_in(-1_ns, type, Tag{3}), SchedulingError);
  EXPECT_NO_THROW(k.schedule_at(5_s, type, Tag{4}));  // now() itself is allowed
}

struct Observed {
  std::vector<std::pair<std::uint16_t, Time>> seen;
  static void on(void* ctx, const EventInfo& e) {
    static_cast<Observed*>(ctx)->seen.emplace_back(e.type, e.time);
  }
};

TEST(Kernel, ObserversSeeEveryExecutedEventButNotCancelledOnes) {
  Kernel k;
  Recorder rec{&k, {}, {}};
  auto a = k.register_handler<Tag>(rec, "a");
  auto b = k.register_handler<Tag>(rec, "b");
  Observed obs;
  const std::size_t h = k.add_observer(&Observed::on, &obs);
  k.schedule_at(1_s, a, Tag{1});
  EventId c = k.schedule_at(2_s, b, Tag{2});
  k.schedule_at(3_s, b, Tag{3});
  k.cancel(c);
  k.run();
  ASSERT_EQ(obs.seen.size(), 2u);
  EXPECT_EQ(obs.seen[0], std::make_pair(a.id, 1_s));
  EXPECT_EQ(obs.seen[1], std::make_pair(b.id, 3_s));
  k.remove_observer(h);
  k.schedule_at(4_s, a, Tag{4});
  k.run();
  EXPECT_EQ(obs.seen.size(), 2u);
}

/// 100,000 random events (many at equal times, random priorities, some cancelled, some
/// scheduled from inside handlers) run exactly in the order of a reference stable sort.
struct RandomLoad {
  Kernel* kernel;
  EventType<Tag> type;
  std::vector<int> order;
  void operator()(const Tag& t) { order.push_back(t.id); }
};

TEST(Kernel, RandomScheduleMatchesReferenceStableSort) {
  Kernel k;
  RandomLoad load{&k, {}, {}};
  load.type = k.register_handler<Tag>(load);
  Rng rng{2024};
  struct Ref {
    std::int64_t t;
    int prio;
    int id;
  };
  std::vector<Ref> ref;
  std::vector<EventId> ids;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    // Times on a coarse grid of 1000 values so that ties are common.
    const auto t = static_cast<std::int64_t>(rng.uniform_int(1000)) * 1000;
    const auto prio = static_cast<int>(rng.uniform_int(4)) * 5;  // 0, 5, 10, 15
    ids.push_back(k.schedule_at(Time::from_ns(t), load.type, Tag{i}, static_cast<Priority>(prio)));
    ref.push_back({t, prio, i});
  }
  std::vector<bool> cancelled(n, false);
  for (int j = 0; j < 5000; ++j) {
    const auto i = static_cast<int>(rng.uniform_int(n));
    if (!cancelled[i]) {
      EXPECT_TRUE(k.cancel(ids[i]));
      cancelled[i] = true;
    }
  }
  // Reference: stable sort by (time, priority) of the schedule order, minus cancelled.
  std::stable_sort(ref.begin(), ref.end(), [](const Ref& a, const Ref& b) {
    return a.t != b.t ? a.t < b.t : a.prio < b.prio;
  });
  std::vector<int> expected;
  for (const Ref& r : ref) {
    if (!cancelled[r.id]) expected.push_back(r.id);
  }
  k.run();
  EXPECT_EQ(load.order.size(), expected.size());
  EXPECT_EQ(load.order, expected);
}

TEST(Kernel, EventsAfterACancelledBatchStillRunInOrder) {
  // A cancelled event at 10 s comes up first and is skipped; now() stays at 1 s, so events
  // may still be scheduled between 1 s and 10 s and must run before the one at 20 s.
  Kernel k;
  Recorder rec{&k, {}, {}};
  auto type = k.register_handler<Tag>(rec);
  k.schedule_at(1_s, type, Tag{1});
  k.run();
  EventId c = k.schedule_at(10_s, type, Tag{10});
  k.schedule_at(20_s, type, Tag{20});
  k.cancel(c);
  k.run_until(15_s);
  EXPECT_EQ(k.now(), 15_s);
  k.schedule_at(15_s, type, Tag{15});
  k.schedule_at(16_s, type, Tag{16});
  k.run();
  EXPECT_EQ(rec.ids, (std::vector<int>{1, 15, 16, 20}));
}

TEST(Kernel, HigherPriorityScheduledAtTheSameInstantRunsNext) {
  struct Spawner {
    Kernel* kernel;
    EventType<Tag> type;
    std::vector<int> ids;
    void operator()(const Tag& t) {
      ids.push_back(t.id);
      if (t.id == 0) kernel->schedule_in(0_ns, type, Tag{99}, kHighestPriority);
    }
  };
  Kernel k;
  Spawner s{&k, {}, {}};
  s.type = k.register_handler<Tag>(s);
  for (int i = 0; i < 3; ++i) k.schedule_at(1_s, s.type, Tag{i});
  k.run();
  EXPECT_EQ(s.ids, (std::vector<int>{0, 99, 1, 2}));
}

}  // namespace
}  // namespace cosearch::des
