// `cosearch bench learner`: the learner's speed on the paper's two network shapes, for one
// and two threads. Rollout: one whole step of three agents at batch 1 (three actor forwards,
// masked sampling, three critic forwards) = Ppo::act on one environment. Update: one PPO
// update (Ppo::update) on a rollout of random inputs, in agent-sample-epochs per second.
// GFLOP/s counts 2 flops per multiply-add of the layers (Net::forward_macs/backward_macs).
// The machine's read bandwidth is measured by summing a 256 MB array; the search step is
// memory-bound (every step streams the first-layer weights of six networks), so its floor is
// the bytes of all weights over that bandwidth. Products: the search networks' widest layer
// in our kernels (learning/nn/gemm.h) against Eigen's products, in the same run.
// Train: `cosearch train search` end to end on the paper scenario (the real task, teacher and
// update), env steps per second for the paper's MAPPO and for the imitation recipe of
// docs/STUDIES.md, in the same run.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <fmt/format.h>

#include "learning/algo/ppo.h"
#include "learning/nn/gemm.h"
#include "learning/parallel.h"
#include "learning/trainer.h"
#include "scenarios/bench/bench.h"
#include "scenarios/config/scenario.h"
#include "scenarios/tasks/tasks.h"

namespace cosearch::scenarios {
namespace {

using Clock = std::chrono::steady_clock;
// CPU seconds of this process (all threads): on a shared machine, the one-thread figures per
// CPU second show the speed with the core to ourselves.
double cpu_seconds() { return process_cpu_seconds(); }

// Best of `trials` read passes over a 256 MB array (well beyond the last-level cache), split
// over `threads`; Eigen's vectorised sum reads faster here than a plain multi-lane loop.
double read_bandwidth_gb_per_s(int threads, int trials) {
  const std::size_t n = std::size_t{64} << 20;  // 64 Mi floats = 256 MB
  std::vector<float> a(n, 1.0f);
  double best = 0;
  volatile float sink = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const auto t0 = Clock::now();
    float total = 0;
#pragma omp parallel for num_threads(threads) reduction(+ : total) schedule(static)
    for (int part = 0; part < threads; ++part) {
      const std::size_t len = n / static_cast<std::size_t>(threads);
      total += Eigen::Map<const Eigen::VectorXf>(a.data() + len * static_cast<std::size_t>(part),
                                                 static_cast<Eigen::Index>(len))
                   .sum();
    }
    const double s = seconds_since(t0);
    sink = sink + total;
    best = std::max(best, static_cast<double>(n * sizeof(float)) / s / 1e9);
  }
  return best;
}

struct Shape {
  std::string name;
  learning::TaskSpec task;
  learning::PpoConfig ppo;
  int update_steps;   // rollout length of the update benchmark (one environment)
  int update_epochs;  // epochs per timed update (the metric is per epoch)
  bool rollout = true;  // also time the rollout step
};

std::vector<Shape> shapes(bool quick) {
  using learning::MapShape;
  std::vector<Shape> out;
  // Spectrum (MODEL §5): obs = 16 channels' RSSI, state = 3 x 16, 16 actions; 64-64 MLPs.
  Shape spectrum{.name = "spectrum",
                 .task = {.num_agents = 3, .obs_dim = 16, .state_dim = 48, .num_actions = 16,
                          .max_steps = 1000},
                 .ppo = {},
                 .update_steps = quick ? 200 : 1000,
                 .update_epochs = 15};
  out.push_back(spectrum);
  // Search: obs = 25x25 local TPM + position (2) + last heading one-hot (9); state = 25x25
  // GTPM + all positions (6) + all headings (27); two 3x3 convs (16, 32), then 256-128.
  Shape search{.name = "search",
               .task = {.num_agents = 3, .obs_dim = 625 + 11, .state_dim = 625 + 33,
                        .num_actions = 9, .obs_map = {25, 25, 1}, .state_map = {25, 25, 1},
                        .max_steps = 500},
               .ppo = {},
               .update_steps = quick ? 16 : 128,
               .update_epochs = quick ? 1 : 3};
  search.ppo.actor = {.conv_channels = {16, 32}, .hidden = {256, 128}};
  search.ppo.critic = {.conv_channels = {16, 32}, .hidden = {256, 128}};
  search.ppo.critic_lr = 5e-3;
  out.push_back(search);
  // The same with the light trunk (`--learning.search_conv=8,8`), whose update the small
  // channel counts dominate: conv 1 -> 8 -> 8, so the flattened map is 5,000 wide.
  Shape light = search;
  light.name = "search-light";
  light.ppo.actor.conv_channels = {8, 8};
  light.ppo.critic.conv_channels = {8, 8};
  light.rollout = false;
  out.push_back(light);
  return out;
}

void fill_random(std::vector<float>& v, learning::Rng& rng) {
  for (float& x : v) x = static_cast<float>(rng.uniform());
}

// The first dense layer of the search networks (a 25 x 25 x 8 conv output into 256 units) in
// its three products of one update of 384 samples: forward (nt), weight gradient (nn with A
// transposed) and input gradient (nn through the ReLU gate). Each against Eigen's product of
// the same operands in the same run: the baseline the learner falls back to.
void bench_products(BenchReport& report, int trials, bool quick) {
  using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Index rows = quick ? 96 : 384, units = 256, inputs = 5000;
  learning::Rng rng{7};
  RowMajor x(rows, inputs), w(units, inputs), g(rows, units), y(rows, units), dw(units, inputs),
      dx(rows, inputs);
  for (RowMajor* m : {&x, &w, &g}) {
    for (Eigen::Index i = 0; i < m->size(); ++i) m->data()[i] = static_cast<float>(rng.normal());
  }
  const double flops = 2.0 * static_cast<double>(rows) * units * inputs;
  auto best_of = [&](auto&& f) {
    double best = 1e30;
    for (int t = 0; t < trials; ++t) {
      const auto t0 = Clock::now();
      f();
      best = std::min(best, seconds_since(t0));
    }
    return flops / best / 1e9;
  };
  struct Case {
    const char* name;
    double ours, eigen;
  };
  const Case cases[] = {
      {"forward", best_of([&] {
         learning::gemm::nt(rows, units, inputs, x.data(), inputs, w.data(), inputs, y.data(),
                            units);
       }),
       best_of([&] { y.noalias() = x * w.transpose(); })},
      {"weight_grad", best_of([&] {
         learning::gemm::nn(units, inputs, rows, g.data(), 1, units, x.data(), inputs, dw.data(),
                            inputs);
       }),
       best_of([&] { dw.noalias() = g.transpose() * x; })},
      {"input_grad", best_of([&] {
         learning::gemm::nn(rows, inputs, units, g.data(), units, 1, w.data(), inputs, dx.data(),
                            inputs, {.gate = x.data(), .ldg = inputs});
       }),
       best_of([&] {
         dx.noalias() = g * w;
         dx = (x.array() > 0.0f).select(dx, 0.0f);
       })},
  };
  for (const Case& c : cases) {
    const std::string name = std::string("products/") + c.name + "/1t";
    report.add(name, std::string("gflops_") + learning::gemm::kernels(), c.ours, "GFLOP/s");
    report.add(name, "gflops_eigen", c.eigen, "GFLOP/s");
    report.add(name, "speedup", c.ours / c.eigen, "x");
  }
}

// One `cosearch train search` on the paper scenario with `overrides`, on `threads` threads,
// for `rollouts` whole rollouts (500 steps: the cycle limit) and their updates.
learning::TrainResult train_search(const std::vector<Override>& overrides, int rollouts,
                                   int threads) {
  const Scenario sc = Scenario::defaults(overrides);
  // Long enough that the run ends by stop_requested, after `rollouts` updates.
  const int episodes = 1'000'000;
  learning::TrainerConfig cfg =
      trainer_config(sc.learning, "search", learning::Algorithm::kMappo, episodes);
  cfg.threads = threads;
  cfg.seed = 11;
  int updates = 0;
  cfg.stop_requested = [&] { return ++updates >= rollouts; };
  return learning::train(
      [&](int) -> std::unique_ptr<learning::Task> { return std::make_unique<SearchTask>(sc); },
      cfg);
}

// The paper's MAPPO (every key at its default: conv 8, 8, 15 epochs, critics on the global
// state) against the recipe of docs/STUDIES.md ("Learned search") that trained the shipped
// paper-search-mappo-imitation.ckpt: every episode imitates tour, with the teammates' cells
// and headings and 8 epochs, so no critic is evaluated or trained. A training's rate is its
// env steps over the time of its rollouts and updates: building the networks (their
// orthogonal initialisation, a fixed cost of the order of a second) is left out, as it is
// from the rate of a real training, where it is one second of ten minutes. The whole call,
// setup included, is reported beside it.
int train_rollouts(bool quick) { return quick ? 1 : 3; }

void bench_train(BenchReport& report, bool quick, int threads) {
  const int rollouts = train_rollouts(quick);
  const std::string suffix = fmt::format("/{}t", threads);
  const learning::TrainResult paper = train_search({}, rollouts, threads);
  const learning::TrainResult recipe = train_search({{"learning.imitation_episodes", "1000000"},
                                                     {"learning.imitation_teacher", "tour"},
                                                     {"learning.search_teammates", "true"},
                                                     {"learning.search_teammate_headings", "true"},
                                                     {"learning.ppo_epochs", "8"}},
                                                    rollouts, threads);
  auto rate = [](const learning::TrainResult& r) {
    return static_cast<double>(r.env_steps) / (r.wall_s - r.setup_s);
  };
  auto whole = [](const learning::TrainResult& r) {
    return static_cast<double>(r.env_steps) / r.wall_s;
  };
  for (const auto& [name, r] : {std::pair{"paper_mappo", &paper}, std::pair{"recipe", &recipe}}) {
    const std::string key = fmt::format("search/train/{}{}", name, suffix);
    report.add(key, "env_steps_per_s", rate(*r), "steps/s");
    report.add(key, "setup_s", r->setup_s, "s");
    report.add(key, "env_steps_per_s_with_setup", whole(*r), "steps/s");
  }
  report.add("search/train/recipe" + suffix, "speedup", rate(recipe) / rate(paper), "x");
  report.add("search/train/recipe" + suffix, "speedup_with_setup", whole(recipe) / whole(paper),
             "x");
}

}  // namespace

int bench_learner(const BenchOptions& options) {
  BenchReport report("learner", options.json);
  // `cosearch bench learner spectrum/update search/rollout/2t`: only the cases whose name
  // contains one of the arguments (the bandwidth is always measured: the floor needs it).
  auto wanted = [&](const std::string& name) {
    if (options.extra.empty()) return true;
    return std::any_of(options.extra.begin(), options.extra.end(),
                       [&](const std::string& a) { return name.find(a) != std::string::npos; });
  };
  const int trials = options.quick ? 2 : 5;
  // The machine is shared: the 1-minute load average before and after, beside the figures.
  auto load1 = [] {
    double l[1] = {0};
    return getloadavg(l, 1) == 1 ? l[0] : -1.0;
  };
  report.add("machine/load", "load1_start", load1(), "runnable");
  double bandwidth[3] = {0, 0, 0};
  for (int t : {1, 2}) {
    bandwidth[t] = read_bandwidth_gb_per_s(t, trials);
    report.add(t == 1 ? "machine/read_bandwidth" : "machine/read_bandwidth/2t", "gb_per_s",
               bandwidth[t], "GB/s");
  }
  for (const Shape& sh : shapes(options.quick)) {
    for (int t : {1, 2}) {
      learning::set_num_threads(t);
      const std::string suffix = fmt::format("/{}t", t);
      const bool rollout_wanted = sh.rollout && wanted(sh.name + "/rollout" + suffix);
      const bool update_wanted = wanted(sh.name + "/update" + suffix);
      if (!rollout_wanted && !update_wanted) continue;
      const int n = sh.task.num_agents;
      learning::Rng rng{7};

      // --- rollout: one step of all agents at batch 1 ---
      std::vector<float> obs(static_cast<std::size_t>(n * sh.task.obs_dim));
      std::vector<float> state(static_cast<std::size_t>(sh.task.state_dim));
      std::vector<std::uint8_t> mask(static_cast<std::size_t>(n * sh.task.num_actions), 1);
      mask[0] = 0;  // one forbidden action, so the masked path runs
      fill_random(obs, rng);
      fill_random(state, rng);
      std::vector<std::int32_t> actions(static_cast<std::size_t>(n));
      std::vector<float> logp(static_cast<std::size_t>(n)), values(static_cast<std::size_t>(n));
      const learning::StepBatch batch{1, obs, mask, state};
      const bool big = !sh.task.obs_map.empty();
      const int reps = options.quick ? (big ? 5 : 2000) : (big ? 40 : 20000);
      if (rollout_wanted) {
        learning::Ppo ppo(sh.task, sh.ppo, 1);
        for (int w = 0; w < std::max(2, reps / 10); ++w) ppo.act(batch, actions, logp, values);
        double best = 1e30, best_cpu = 1e30;
        for (int trial = 0; trial < trials; ++trial) {
          const auto t0 = Clock::now();
          const double c0 = cpu_seconds();
          for (int r = 0; r < reps; ++r) ppo.act(batch, actions, logp, values);
          best = std::min(best, seconds_since(t0) / reps);
          best_cpu = std::min(best_cpu, (cpu_seconds() - c0) / reps);
        }
        const double step_macs =
            static_cast<double>(n) *
            static_cast<double>(ppo.actor(0).forward_macs() + ppo.critic(0).forward_macs());
        report.add(sh.name + "/rollout" + suffix, "latency_us", best * 1e6, "us");
        if (t == 1)
          report.add(sh.name + "/rollout" + suffix, "cpu_latency_us", best_cpu * 1e6, "CPU us");
        report.add(sh.name + "/rollout" + suffix, "gflops", 2 * step_macs / best / 1e9, "GFLOP/s");
        if (big) {
          const double bytes =
              4.0 * n *
              static_cast<double>(ppo.actor(0).num_parameters() + ppo.critic(0).num_parameters());
          const double floor_s = bytes / (bandwidth[t] * 1e9);
          report.add(sh.name + "/rollout" + suffix, "floor_us", floor_s * 1e6, "us");
          report.add(sh.name + "/rollout" + suffix, "vs_floor", best / floor_s, "x");
        }
      }
      if (!update_wanted) continue;

      // --- update: one PPO update on a rollout of random inputs ---
      learning::PpoConfig cfg = sh.ppo;
      cfg.epochs = sh.update_epochs;
      learning::Ppo learner(sh.task, cfg, 2);
      learning::Rollout roll;
      roll.resize(sh.update_steps, 1, sh.task);
      fill_random(roll.obs, rng);
      fill_random(roll.state, rng);
      fill_random(roll.reward, rng);
      fill_random(roll.next_value, rng);
      std::fill(roll.mask.begin(), roll.mask.end(), std::uint8_t{1});
      for (std::size_t s = 0; s < roll.action.size(); ++s) {
        roll.action[s] = static_cast<std::int32_t>(
            rng.uniform_int(static_cast<std::uint64_t>(sh.task.num_actions)));
        roll.log_prob[s] = -std::log(static_cast<float>(sh.task.num_actions));
      }
      learner.update(roll);  // warm-up: sizes every workspace
      const int ureps = big ? 1 : (options.quick ? 3 : 10);
      double ubest = 1e30, ubest_cpu = 1e30;
      for (int trial = 0; trial < (big ? std::min(trials, 3) : trials); ++trial) {
        const auto t0 = Clock::now();
        const double c0 = cpu_seconds();
        for (int r = 0; r < ureps; ++r) learner.update(roll);
        ubest = std::min(ubest, seconds_since(t0) / ureps);
        ubest_cpu = std::min(ubest_cpu, (cpu_seconds() - c0) / ureps);
      }
      const double sample_epochs = static_cast<double>(sh.update_steps) * n * cfg.epochs;
      const double per_sample_macs =
          static_cast<double>(learner.actor(0).forward_macs() + learner.actor(0).backward_macs() +
                              learner.critic(0).forward_macs() + learner.critic(0).backward_macs());
      const double sps = sample_epochs / ubest;
      report.add(sh.name + "/update" + suffix, "samples_per_s", sps, "agent-sample-epochs/s");
      report.add(sh.name + "/update" + suffix, "gflops", 2 * per_sample_macs * sps / 1e9,
                 "GFLOP/s");
      if (t == 1) {
        report.add(sh.name + "/update" + suffix, "samples_per_cpu_s", sample_epochs / ubest_cpu,
                   "agent-sample-epochs/CPU-s");
      }
    }
  }
  for (int t : {1, 2}) {
    if (wanted(fmt::format("search/train/paper_mappo/{}t", t)) ||
        wanted(fmt::format("search/train/recipe/{}t", t))) {
      bench_train(report, options.quick, t);
    }
  }
  learning::set_num_threads(1);
  if (wanted("products")) bench_products(report, trials, options.quick);
  report.add("machine/load", "load1_end", load1(), "runnable");
  report.note(
      "rollout = Ppo::act for 3 agents at batch 1; update = Ppo::update, 1 minibatch; "
      "search update batch = " +
      std::to_string(shapes(options.quick)[1].update_steps) +
      " steps x 3 agents; best of several trials, wall clock (cpu_*: per CPU second, "
      "1 thread); search/train = learning::train on the paper scenario for " +
      std::to_string(train_rollouts(options.quick)) +
      " rollouts of 500 steps (seed 11), one pass, wall clock, env_steps_per_s over the "
      "rollouts and updates (setup_s, building the networks, left out; "
      "env_steps_per_s_with_setup: the whole call)");
  return 0;
}

}  // namespace cosearch::scenarios
