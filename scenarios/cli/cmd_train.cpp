// `cosearch train spectrum|search`: trains MAPPO / IPPO / QMIX / IQL on the co-simulation's
// learning tasks. Rollouts are logged to the results database as an event trace and each
// update reads its batch back from it; the curve goes to train_episodes with the run.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>

#include <unistd.h>

#include <boost/program_options.hpp>
#include <fmt/format.h>

#include "analysis/run_writer.h"
#include "analysis/sqlite_trace_store.h"
#include "analysis/store.h"
#include "des/error.h"
#include "learning/error.h"
#include "learning/trainer.h"
#include "scenarios/cli/cli.h"
#include "scenarios/cli/options.h"
#include "scenarios/cli/progress.h"
#include "scenarios/config/scenario.h"
#include "scenarios/tasks/tasks.h"
#include "scenarios/world/world.h"

namespace po = boost::program_options;

namespace cosearch::scenarios {
namespace {

double metric(const std::vector<learning::Metric>& ms, const std::string& name, double dflt = 0) {
  for (const auto& m : ms) {
    if (m.name == name) return m.value;
  }
  return dflt;
}

// SIGINT/SIGTERM: finish the update in hand, write the checkpoint, keep the curve so far.
std::atomic<bool> g_train_stop{false};
extern "C" void on_train_interrupt(int) { g_train_stop.store(true); }

}  // namespace

int cmd_train(const std::vector<std::string>& args) {
  std::string algo = "mappo", db = "results.db", out, replay, trace_store = "sqlite";
  int episodes = 1000, threads = 1, envs = 1, save_every = 0, slots = 1000, rollout_steps = 0;
  std::uint64_t seed = 1;
  bool json = false, quiet = false;
  po::options_description desc(
      "cosearch train spectrum|search [SCENARIO] [options] [--section.key=value ...]\n\n"
      "Trains the task's agents on the co-simulation (SPEC §5) and writes a checkpoint that\n"
      "`cosearch run --spectrum FILE` / `--search FILE` plays greedily.\n\noptions");
  desc.add_options()("help,h", "show this help")(
      "algo", po::value(&algo)->default_value(algo), "mappo|ippo|qmix|iql")(
      "episodes", po::value(&episodes)->default_value(episodes), "training episodes")(
      "slots", po::value(&slots)->default_value(slots), "spectrum: slots per episode")(
      "seed", po::value(&seed)->default_value(seed), "learner and episode seed")(
      "threads", po::value(&threads)->default_value(threads), "worker threads")(
      "envs", po::value(&envs)->default_value(envs), "parallel environments per rollout")(
      "rollout-steps", po::value(&rollout_steps)->default_value(rollout_steps),
      "PPO: steps per environment between updates (0: the task's episode limit)")(
      "db", po::value(&db)->default_value(db), "results database: the trace and the curve")(
      "trace-store", po::value(&trace_store)->default_value(trace_store),
      "where rollouts go between collection and update: sqlite|memory|none")(
      "out", po::value(&out), "checkpoint file (default: TASK-ALGO.ckpt)")(
      "save-every", po::value(&save_every)->default_value(save_every), "checkpoint every K episodes")(
      "replay", po::value(&replay), "repeat the PPO updates of the latest trace in this database")(
      "json", po::bool_switch(&json), "one JSON object per episode on stdout")(
      "quiet,q", po::bool_switch(&quiet), "no progress on stderr");
  ParsedCommand cmd = parse_command(args, desc, {"task", "scenario"});
  if (cmd.vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  if (cmd.positional.empty()) throw InputError("", "task", "", "expected spectrum or search");
  const std::string task = cmd.positional[0];
  if (task != "spectrum" && task != "search") {
    throw InputError("", "task", task, "expected spectrum or search");
  }
  if (episodes < 1) throw InputError("", "--episodes", std::to_string(episodes), "must be >= 1");
  if (slots < 1) throw InputError("", "--slots", std::to_string(slots), "must be >= 1");
  if (threads < 1) throw InputError("", "--threads", std::to_string(threads), "must be >= 1");
  if (envs < 1) throw InputError("", "--envs", std::to_string(envs), "must be >= 1");
  if (rollout_steps < 0) {
    throw InputError("", "--rollout-steps", std::to_string(rollout_steps), "must be >= 0");
  }
  if (trace_store != "sqlite" && trace_store != "memory" && trace_store != "none") {
    throw InputError("", "--trace-store", trace_store, "expected sqlite, memory or none");
  }
  const std::string path = cmd.positional.size() > 1 ? cmd.positional[1] : std::string();
  std::vector<Override> ov = cmd.overrides;
  const Scenario sc = path.empty() ? Scenario::defaults(ov) : Scenario::load(path, ov);
  if (out.empty()) out = fmt::format("{}-{}.ckpt", task, algo);

  learning::TrainerConfig cfg;
  try {
    cfg.algorithm = learning::parse_algorithm(algo);
  } catch (const learning::Error&) {
    throw InputError("", "--algo", algo, "expected mappo, ippo, qmix or iql");
  }
  cfg.episodes = episodes;
  cfg.num_envs = envs;
  cfg.rollout_steps = rollout_steps;
  cfg.seed = seed;
  cfg.threads = threads;
  cfg.checkpoint_path = out;
  cfg.save_every = save_every;
  // SPEC §1/§5 learning rates and the paper's network shapes, from [learning].
  const LearningConfig& lc = sc.learning;
  if (task == "spectrum") {
    cfg.ppo.actor.hidden = cfg.ppo.critic.hidden = lc.spectrum_hidden;
    cfg.ppo.actor_lr = lc.spectrum_actor_lr;
    cfg.ppo.critic_lr = lc.spectrum_critic_lr;
  } else {
    cfg.ppo.actor.conv_channels = cfg.ppo.critic.conv_channels = lc.search_conv;
    cfg.ppo.actor.hidden = cfg.ppo.critic.hidden = lc.search_hidden;
    cfg.ppo.actor_lr = lc.search_actor_lr;
    cfg.ppo.critic_lr = lc.search_critic_lr;
    cfg.ppo.epochs = lc.search_epochs;
    cfg.ppo.minibatches = lc.search_minibatches;
    cfg.ppo.entropy_coef = lc.search_entropy;
  }
  cfg.ppo.share_parameters = lc.share_parameters;
  cfg.ppo.centralized_critic = cfg.algorithm == learning::Algorithm::kMappo;
  cfg.qmix.mixer = cfg.algorithm == learning::Algorithm::kQmix;
  cfg.qmix.agent = cfg.ppo.actor;

  learning::TaskFactory factory = [&](int /*env*/) -> std::unique_ptr<learning::Task> {
    if (task == "spectrum") return std::make_unique<SpectrumTask>(sc, slots);
    return std::make_unique<SearchTask>(sc);
  };

  if (!replay.empty()) {
    const auto trace = analysis::SqliteTraceStore::latest_trace(replay);
    if (!trace) throw InputError(replay, "", "", "no training trace in this database");
    analysis::SqliteTraceStore store(replay, *trace);
    const learning::TaskSpec spec = factory(0)->spec();
    learning::replay_updates(spec, cfg, store, out);
    fmt::print(stderr, "replayed {} rollouts of trace {} from {} into {}\n", store.rollout_count(),
               *trace, replay, out);
    return 0;
  }

  analysis::Store results(db);  // fails early on a foreign file
  const std::string trace = fmt::format("train-{}-{}-{}", task, analysis::utc_now_iso(), getpid());
  std::unique_ptr<learning::TraceStore> store;
  if (trace_store == "sqlite") store = std::make_unique<analysis::SqliteTraceStore>(db, trace);
  if (trace_store == "memory") store = std::make_unique<learning::MemoryTraceStore>();

  analysis::RunInfo info = make_run_info(sc, "train", task == "spectrum" ? algo : "perfect",
                                         task == "search" ? algo : "");
  info.episodes = episodes;
  info.seed = seed;
  info.label = fmt::format("train {} {}", task, algo);
  info.threads = threads;
  analysis::RunWriter writer(std::move(info));
  writer.add_param("task", task);
  writer.add_param("algo", algo);
  writer.add_param("checkpoint", out);
  writer.add_param("trace_store", trace_store);
  writer.add_param("trace", trace);
  writer.add_param("envs", std::to_string(envs));
  writer.add_param("rollout_steps", std::to_string(rollout_steps));
  if (task == "spectrum") writer.add_param("slots", std::to_string(slots));

  Progress progress(fmt::format("train {} {}", task, algo), static_cast<std::uint64_t>(episodes),
                    "episodes");
  progress.set_enabled(!quiet);
  std::int64_t steps_total = 0;
  const auto on_episode = [&](const learning::EpisodeReport& r) {
    steps_total += r.steps;
    analysis::TrainEpisodeRow row;
    row.task = task;
    row.algo = algo;
    row.episode = r.episode;
    row.reward = r.reward;
    row.steps = r.steps;
    row.wall_s = r.wall_s;
    // The learner's figures after the latest update (none before the first).
    const bool ppo = learning::is_ppo(cfg.algorithm);
    std::string learner = "{}";
    if (r.updates > 0 && ppo) {
      row.policy_loss = r.ppo.policy_loss;
      row.value_loss = r.ppo.value_loss;
      row.entropy = r.ppo.entropy;
      learner = fmt::format(
          "{{\"updates\": {}, \"policy_loss\": {}, \"value_loss\": {}, \"entropy\": {}, "
          "\"approx_kl\": {}, \"clip_fraction\": {}}}",
          r.updates, r.ppo.policy_loss, r.ppo.value_loss, r.ppo.entropy, r.ppo.approx_kl,
          r.ppo.clip_fraction);
    } else if (r.updates > 0) {
      row.value_loss = r.td_loss;
      learner = fmt::format("{{\"updates\": {}, \"td_loss\": {}, \"epsilon\": {}}}", r.updates,
                            r.td_loss, r.epsilon);
    }
    std::string status;
    const double rate = r.wall_s > 0 ? double(steps_total) / r.wall_s : 0;
    if (task == "spectrum") {
      row.genie_fraction = metric(r.metrics, "genie_fraction");
      status = fmt::format("reward {:.3f}/step, genie {:.3f}, {:.0f} steps/s", r.mean_reward,
                           *row.genie_fraction, rate);
      if (json) {
        fmt::print("{{\"episode\": {}, \"reward\": {}, \"mean_reward\": {}, \"steps\": {}, "
                   "\"wall_s\": {}, \"genie_fraction\": {}, \"learner\": {}}}\n",
                   r.episode, r.reward, r.mean_reward, r.steps, r.wall_s, *row.genie_fraction,
                   learner);
      }
    } else {
      row.cycles = static_cast<std::int64_t>(metric(r.metrics, "cycles"));
      row.coverage = metric(r.metrics, "coverage");
      status = fmt::format("reward {:.3f}, cycles {}, coverage {:.3f}, {:.0f} steps/s", r.reward,
                           *row.cycles, *row.coverage, rate);
      if (json) {
        fmt::print("{{\"episode\": {}, \"reward\": {}, \"steps\": {}, \"wall_s\": {}, "
                   "\"cycles\": {}, \"coverage\": {}, \"learner\": {}}}\n",
                   r.episode, r.reward, r.steps, r.wall_s, *row.cycles, *row.coverage, learner);
      }
    }
    if (r.updates > 0 && ppo) status += fmt::format(", entropy {:.2f}", r.ppo.entropy);
    if (json) std::fflush(stdout);
    writer.add_train_episode(std::move(row));
    progress.update(static_cast<std::uint64_t>(r.episode + 1), status);
  };
  learning::TrainResult res;
  g_train_stop.store(false);
  cfg.stop_requested = [] { return g_train_stop.load(); };
  auto old_int = std::signal(SIGINT, on_train_interrupt);
  auto old_term = std::signal(SIGTERM, on_train_interrupt);
  const auto restore_signals = [&] {
    std::signal(SIGINT, old_int);
    std::signal(SIGTERM, old_term);
  };
  try {
    res = learning::train(factory, cfg, on_episode, store.get());
    restore_signals();
  } catch (const std::exception& e) {
    restore_signals();
    try {
      writer.abandon(results, analysis::RunStatus::kFailed, e.what());
    } catch (...) {
    }
    throw;
  }
  writer.add_param("env_steps", std::to_string(res.env_steps));
  writer.add_param("updates", std::to_string(res.updates));
  if (res.stopped) {
    progress.finish(fmt::format("interrupted after {} episodes", res.episodes));
    const std::int64_t run_id = writer.commit(
        results, analysis::RunStatus::kInterrupted,
        fmt::format("interrupted by a signal after {} of {} episodes", res.episodes, episodes));
    fmt::print(stderr, "interrupted: {} episodes trained; checkpoint {}; curve so far: run {} in {} "
                       "(status interrupted)\n",
               res.episodes, out, run_id, db);
    return 130;
  }
  progress.finish(fmt::format("{} env steps, {} updates", res.env_steps, res.updates));
  const std::int64_t run_id = writer.commit(results);
  fmt::print(stderr, "trained {} episodes in {:.1f} s; checkpoint {}; curve: run {} in {} "
                     "(cosearch query {} training_curve)\n",
             res.episodes, res.wall_s, out, run_id, db, db);
  return 0;
}

}  // namespace cosearch::scenarios
