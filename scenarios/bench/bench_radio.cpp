// `cosearch bench radio`: spectrum slots per second through the des kernel for the paper
// scenario (3 UAVs, 16 channels, 3 jammers sweeping one channel per slot, sense-avoid policy,
// RSSI included), and the share of that time spent in the kernel. The kernel share comes from a
// twin run with the same events (SlotStart, SlotEnd, one hop per jammer per slot, at the same
// priorities) whose handlers do nothing.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <time.h>
#include <vector>

#include <fmt/format.h>

#include "des/kernel.h"
#include "des/periodic.h"
#include "des/random.h"
#include "radio/channel_policy.h"
#include "radio/config.h"
#include "radio/jammer.h"
#include "radio/slot_engine.h"
#include "scenarios/bench/bench.h"

namespace cosearch::scenarios {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double thread_cpu_s() { return thread_cpu_seconds(); }

struct Rate {
  double wall = 0.0;  // slots per wall-clock second
  double cpu = 0.0;   // slots per CPU second of this thread
  void keep_best(const Rate& o) {
    wall = std::max(wall, o.wall);
    cpu = std::max(cpu, o.cpu);
  }
};

// Times `body`, which runs `slots` slots.
template <class F>
Rate timed(std::uint64_t slots, F&& body) {
  const auto t0 = Clock::now();
  const double c0 = thread_cpu_s();
  body();
  const double cpu = thread_cpu_s() - c0;
  const double wall = seconds_since(t0);
  return Rate{static_cast<double>(slots) / wall, static_cast<double>(slots) / cpu};
}

struct Case {
  std::string name;
  std::string policy;
  radio::RadioConfig cfg;
};

// Slots per second of one engine run (after a warm-up of 1% of the slots).
Rate run_engine(const Case& c, std::uint64_t slots) {
  des::Kernel kernel;
  const des::SeedTree seeds(2025);
  radio::SlotEngine engine(kernel, c.cfg, 3, seeds);
  radio::PolicyOptions opt;
  opt.rng = seeds.stream("radio.policy");
  auto policy = radio::make_channel_policy(c.policy, opt);
  engine.set_policy(*policy);
  des::Rng layout = seeds.stream("bench.layout");
  std::vector<radio::UavPosition> pos;
  for (int i = 0; i < 3; ++i)
    pos.push_back({layout.uniform(0, 5000), layout.uniform(0, 5000), 100.0});
  engine.set_uav_positions(pos);
  engine.start_jammers(des::Time::zero());
  engine.step_idle_slot();
  engine.run_slots(kernel.now(), slots / 100 + 1);
  return timed(slots, [&] { engine.run_slots(kernel.now(), slots); });
}

// Slots per second of the RL stepping path: one step_slot() per slot.
Rate run_stepping(const Case& c, std::uint64_t slots) {
  des::Kernel kernel;
  const des::SeedTree seeds(2025);
  radio::SlotEngine engine(kernel, c.cfg, 3, seeds);
  radio::ExternalPolicy policy(3);
  engine.set_policy(policy);
  engine.set_uav_positions(
      std::vector<radio::UavPosition>{{800, 900, 100}, {4100, 2000, 100}, {2600, 4400, 100}});
  engine.start_jammers(des::Time::zero());
  const std::vector<int> actions = {1, 6, 11};
  double sink = 0.0;
  const Rate r = timed(slots, [&] {
    for (std::uint64_t s = 0; s < slots; ++s) {
      policy.set_channels(actions);
      sink += engine.step_slot().uavs[0].rate_bps;
    }
  });
  if (sink < 0) fmt::print(stderr, "impossible\n");
  return r;
}

// The same event pattern with empty handlers: what the kernel alone costs per slot.
struct EmptySlots {
  struct Start {
    std::uint64_t remaining;
  };
  struct End {
    std::uint64_t remaining;
  };
  des::Kernel* kernel = nullptr;
  des::EventType<Start> start;
  des::EventType<End> end;
  des::Time slot = des::Time::from_ms(100);
  void on_start(const Start& e) {
    kernel->schedule_in(slot, end, End{e.remaining}, radio::kSlotEndPriority);
  }
  void on_end(const End& e) {
    if (e.remaining > 1) {
      kernel->schedule_in(des::Time::zero(), start, Start{e.remaining - 1},
                          radio::kSlotStartPriority);
    } else {
      kernel->stop();
    }
  }
  void on_tick(std::uint64_t) {}
};

Rate run_empty(int jammers, std::uint64_t slots) {
  des::Kernel kernel;
  EmptySlots h;
  h.kernel = &kernel;
  h.start = kernel.register_handler<EmptySlots::Start>(
      +[](void* c, const EmptySlots::Start& e) { static_cast<EmptySlots*>(c)->on_start(e); }, &h);
  h.end = kernel.register_handler<EmptySlots::End>(
      +[](void* c, const EmptySlots::End& e) { static_cast<EmptySlots*>(c)->on_end(e); }, &h);
  std::vector<std::unique_ptr<des::PeriodicClock>> clocks;
  for (int j = 0; j < jammers; ++j) {
    clocks.push_back(std::make_unique<des::PeriodicClock>(
        kernel, [](void* c, std::uint64_t t) { static_cast<EmptySlots*>(c)->on_tick(t); }, &h,
        "hop", radio::kJammerHopPriority));
  }
  for (auto& c : clocks) c->start(des::Time::from_ms(100), des::Time::from_ms(100));
  kernel.schedule_at(des::Time::zero(), h.start, EmptySlots::Start{slots},
                     radio::kSlotStartPriority);
  return timed(slots, [&] { kernel.run(); });
}

}  // namespace

int bench_radio(const BenchOptions& options) {
  BenchReport report("radio", options.json);
  const std::uint64_t slots = options.quick ? 200000 : 2000000;
  const int reps = options.quick ? 1 : 3;
  std::vector<Case> cases;
  cases.push_back({"paper/sense-avoid", "sense-avoid", radio::RadioConfig{}});
  if (!options.quick) {
    cases.push_back({"paper/random", "random", radio::RadioConfig{}});
    cases.push_back({"paper/sweep-predict", "sweep-predict", radio::RadioConfig{}});
    cases.push_back({"paper/genie", "genie", radio::RadioConfig{}});
    radio::RadioConfig uav;
    uav.rssi_model = radio::RssiModel::kUav;
    cases.push_back({"rssi-uav/sense-avoid", "sense-avoid", uav});
    radio::RadioConfig split;
    split.jammer.dwell_slots = 1.3;
    split.jammer.hop_offset_slots = 0.5;
    cases.push_back({"dwell-1.3/sense-avoid", "sense-avoid", split});
  }
  Rate empty;
  for (int rep = 0; rep < reps; ++rep) empty.keep_best(run_empty(3, slots));
  for (const Case& c : cases) {
    // Best of `reps`: a busy neighbour core only lowers the numbers.
    Rate best;
    for (int rep = 0; rep < reps; ++rep) best.keep_best(run_engine(c, slots));
    report.add(c.name, "slots_per_s", best.wall, "1/s");
    report.add(c.name, "slots_per_cpu_s", best.cpu, "1/s");
    report.add(c.name, "kernel_share", best.cpu / empty.cpu, "fraction");
  }
  Rate step;
  for (int rep = 0; rep < reps; ++rep) step.keep_best(run_stepping(cases[0], slots / 4));
  report.add("paper/step_slot", "slots_per_s", step.wall, "1/s");
  report.add("paper/step_slot", "slots_per_cpu_s", step.cpu, "1/s");
  report.add("kernel-only", "slots_per_s", empty.wall, "1/s");
  report.add("kernel-only", "slots_per_cpu_s", empty.cpu, "1/s");
  report.note(
      fmt::format("1 thread; {} slots per run, best of {}; 5 kernel events per slot "
                  "(start, end, 3 hops); kernel_share = CPU time per slot of the "
                  "empty-handler twin (kernel-only) / CPU time per slot of the case; "
                  "slots_per_cpu_s counts this thread's CPU time only",
                  slots, reps));
  return 0;
}

}  // namespace cosearch::scenarios
