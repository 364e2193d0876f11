// `cosearch train spectrum|search`: trains MAPPO / IPPO / QMIX / IQL on the co-simulation's
// learning tasks. Rollouts are logged to the results database as an event trace and each
// update reads its batch back from it; the curve goes to train_episodes with the run.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <thread>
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
#include "scenarios/cli/interrupt.h"
#include "scenarios/cli/json_lines.h"
#include "scenarios/cli/options.h"
#include "scenarios/cli/progress.h"
#include "scenarios/cli/train_view.h"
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

// The command line of `cosearch train`.
struct TrainOptions {
  std::string task;  ///< spectrum or search
  std::string algo = "mappo", db = "results.db", out, replay, trace_store = "sqlite", init;
  int episodes = 1000, threads = 1, envs = 1, save_every = 0, slots = 1000, rollout_steps = 0;
  std::uint64_t seed = 1;
  bool json = false, quiet = false;
  int view_port = -1;  ///< --view: < 0 none
  view::ViewOptions view;
};

po::options_description train_options(TrainOptions& o) {
  po::options_description desc(
      "cosearch train spectrum|search [SCENARIO] [options] [--section.key=value ...]\n\n"
      "Trains the task's agents on the co-simulation (MODEL §5) and writes a checkpoint that\n"
      "`cosearch run --spectrum FILE` / `--search FILE` plays greedily.\n\noptions");
  desc.add_options()("help,h", "show this help")("algo", po::value(&o.algo)->default_value(o.algo),
                                                 "mappo|ippo|qmix|iql")(
      "episodes", po::value(&o.episodes)->default_value(o.episodes), "training episodes")(
      "slots", po::value(&o.slots)->default_value(o.slots), "spectrum: slots per episode")(
      "seed", po::value(&o.seed)->default_value(o.seed), "learner and episode seed")(
      "threads", po::value(&o.threads)->default_value(o.threads), "worker threads")(
      "envs", po::value(&o.envs)->default_value(o.envs), "parallel environments per rollout")(
      "rollout-steps", po::value(&o.rollout_steps)->default_value(o.rollout_steps),
      "PPO: steps per environment between updates (0: the task's episode limit)")(
      "db", po::value(&o.db)->default_value(o.db), "results database: the trace and the curve")(
      "trace-store", po::value(&o.trace_store)->default_value(o.trace_store),
      "where rollouts go between collection and update: sqlite|memory|none (sqlite and memory "
      "keep every rollout of the run, for --replay: memory holds about 2.7 MB a paper search "
      "episode)")("out", po::value(&o.out), "checkpoint file (default: TASK-ALGO.ckpt)")(
      "init", po::value(&o.init),
      "MAPPO/IPPO: start the actors from this checkpoint or policy file (the critics, "
      "optimiser and streams from --seed)")(
      "save-every", po::value(&o.save_every)->default_value(o.save_every),
      "checkpoint every K episodes")("replay", po::value(&o.replay),
                                     "repeat the PPO updates of the latest trace in this database")(
      "json", po::bool_switch(&o.json), "one JSON object per episode on stdout")(
      "quiet,q", po::bool_switch(&o.quiet), "no progress on stderr")(
      "view", po::value(&o.view_port),
      "serve a live view on this port (0: any free one): each checkpoint written (--save-every, "
      "50 unless given) plays one greedy episode in the browser");
  desc.add(view_server_options(o.view));
  return desc;
}

// Throws InputError for the first option out of range.
void check_train_options(const TrainOptions& o) {
  if (o.task != "spectrum" && o.task != "search") {
    throw InputError("", "task", o.task, "expected spectrum or search");
  }
  if (o.episodes < 1)
    throw InputError("", "--episodes", std::to_string(o.episodes), "must be >= 1");
  if (o.slots < 1) throw InputError("", "--slots", std::to_string(o.slots), "must be >= 1");
  if (o.threads < 1) throw InputError("", "--threads", std::to_string(o.threads), "must be >= 1");
  if (o.envs < 1) throw InputError("", "--envs", std::to_string(o.envs), "must be >= 1");
  if (o.rollout_steps < 0) {
    throw InputError("", "--rollout-steps", std::to_string(o.rollout_steps), "must be >= 0");
  }
  if (o.trace_store != "sqlite" && o.trace_store != "memory" && o.trace_store != "none") {
    throw InputError("", "--trace-store", o.trace_store, "expected sqlite, memory or none");
  }
  if (o.save_every < 0) {
    throw InputError("", "--save-every", std::to_string(o.save_every), "must be >= 0");
  }
}

learning::TrainerConfig trainer_config(const TrainOptions& o, const LearningConfig& lc) {
  learning::Algorithm algorithm{};
  try {
    algorithm = learning::parse_algorithm(o.algo);
  } catch (const learning::Error&) {
    throw InputError("", "--algo", o.algo, "expected mappo, ippo, qmix or iql");
  }
  if (lc.imitation_episodes > 0) {
    const std::string v = std::to_string(lc.imitation_episodes);
    if (o.task != "search") {
      throw InputError("", "learning.imitation_episodes", v,
                       "only the search task has a reference policy (greedy) to imitate");
    }
    if (!learning::is_ppo(algorithm)) {
      throw InputError("", "learning.imitation_episodes", v, "needs --algo mappo or ippo");
    }
  }
  if (!o.init.empty() && !learning::is_ppo(algorithm)) {
    throw InputError("", "--init", o.init, "needs --algo mappo or ippo");
  }
  learning::TrainerConfig cfg = scenarios::trainer_config(lc, o.task, algorithm, o.episodes);
  cfg.init_policy = o.init;
  cfg.num_envs = o.envs;
  cfg.rollout_steps = o.rollout_steps;
  cfg.seed = o.seed;
  cfg.threads = o.threads;
  cfg.checkpoint_path = o.out;
  cfg.save_every = o.save_every;
  return cfg;
}

// `--replay DB`: the PPO updates of the latest trace in DB, into the checkpoint.
int replay_latest_trace(const TrainOptions& o, const learning::TaskFactory& factory,
                        const learning::TrainerConfig& cfg) {
  const auto trace = analysis::SqliteTraceStore::latest_trace(o.replay);
  if (!trace) throw InputError(o.replay, "", "", "no training trace in this database");
  analysis::SqliteTraceStore store(o.replay, *trace);
  const learning::TaskSpec spec = factory(0)->spec();
  learning::replay_updates(spec, cfg, store, o.out);
  fmt::print(stderr, "replayed {} rollouts of trace {} from {} into {}\n", store.rollout_count(),
             *trace, o.replay, o.out);
  return 0;
}

// The `runs` row and parameters of a training run; the curve is added episode by episode.
analysis::RunWriter train_run_writer(const Scenario& sc, const TrainOptions& o,
                                     const std::string& trace) {
  analysis::RunInfo info = make_run_info(sc, "train", o.task == "spectrum" ? o.algo : "perfect",
                                         o.task == "search" ? o.algo : "");
  info.episodes = o.episodes;
  info.seed = o.seed;
  info.label = fmt::format("train {} {}", o.task, o.algo);
  info.threads = o.threads;
  analysis::RunWriter writer(std::move(info));
  writer.add_param("task", o.task);
  writer.add_param("algo", o.algo);
  writer.add_param("checkpoint", o.out);
  writer.add_param("trace_store", o.trace_store);
  writer.add_param("trace", trace);
  writer.add_param("envs", std::to_string(o.envs));
  writer.add_param("rollout_steps", std::to_string(o.rollout_steps));
  if (o.task == "spectrum") writer.add_param("slots", std::to_string(o.slots));
  if (!o.init.empty()) writer.add_param("init", o.init);
  return writer;
}

// One finished training episode: its train_episodes row (returned), its JSON line on stdout
// with --json, and the progress status in `status`.
analysis::TrainEpisodeRow report_episode(const TrainOptions& o, bool ppo,
                                         const learning::EpisodeReport& r, double rate,
                                         std::string& status) {
  analysis::TrainEpisodeRow row;
  row.task = o.task;
  row.algo = o.algo;
  row.episode = r.episode;
  row.reward = r.reward;
  row.steps = r.steps;
  row.wall_s = r.wall_s;
  if (ppo) row.imitation = r.imitation;  // the episode's own, from the first one on
  // The learner's figures after the latest update (none before the first).
  if (r.updates > 0 && ppo) {
    row.policy_loss = r.ppo.policy_loss;
    row.value_loss = r.ppo.value_loss;
    row.entropy = r.ppo.entropy;
    // As in the JSON line: the anchor's cross-entropy, when the run has one, after imitation.
    if (!r.imitation && r.ppo.anchor_loss > 0) row.anchor_loss = r.ppo.anchor_loss;
  } else if (r.updates > 0) {
    row.value_loss = r.td_loss;
  }
  if (o.task == "spectrum") {
    row.genie_fraction = metric(r.metrics, "genie_fraction");
    status = fmt::format("reward {:.3f}/step, genie {:.3f}, {:.0f} steps/s", r.mean_reward,
                         *row.genie_fraction, rate);
  } else {
    row.cycles = static_cast<std::int64_t>(metric(r.metrics, "cycles"));
    row.coverage = metric(r.metrics, "coverage");
    status = fmt::format("reward {:.3f}, cycles {}, coverage {:.3f}, {:.0f} steps/s", r.reward,
                         *row.cycles, *row.coverage, rate);
  }
  if (r.updates > 0 && ppo) status += fmt::format(", entropy {:.2f}", r.ppo.entropy);
  if (o.json) {
    std::fputs(train_episode_json(o.task, r, ppo).c_str(), stdout);
    std::fflush(stdout);
  }
  return row;
}

// Trains with SIGINT/SIGTERM asking the trainer to stop; a failure records the run as failed
// (best effort) and rethrows.
learning::TrainResult train_until_done_or_stopped(const learning::TaskFactory& factory,
                                                  learning::TrainerConfig& cfg,
                                                  const learning::EpisodeCallback& on_episode,
                                                  learning::TraceStore* store,
                                                  analysis::RunWriter& writer,
                                                  analysis::Store& results) {
  learning::TrainResult res;
  try {
    // SIGINT/SIGTERM: finish the update in hand, write the checkpoint, keep the curve so far.
    const InterruptGuard interrupt;
    cfg.stop_requested = [&interrupt] { return interrupt.requested(); };
    res = learning::train(factory, cfg, on_episode, store);
  } catch (const std::exception& e) {
    try {
      writer.abandon(results, analysis::RunStatus::kFailed, e.what());
    } catch (...) {
    }
    throw;
  }
  return res;
}

}  // namespace

int cmd_train(const std::vector<std::string>& args) {
  TrainOptions o;
  const po::options_description desc = train_options(o);
  ParsedCommand cmd = parse_command(args, desc, {"task", "scenario"});
  if (cmd.vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  if (cmd.positional.empty()) throw InputError("", "task", "", "expected spectrum or search");
  o.task = cmd.positional[0];
  check_train_options(o);
  if (cmd.vm.count("view")) {
    check_view_port(o.view_port, "--view");
  } else {
    o.view_port = -1;
  }
  // --view plays each checkpoint: without --save-every, one every 50 episodes.
  if (o.view_port >= 0 && o.save_every == 0) o.save_every = 50;
  const std::string path = cmd.positional.size() > 1 ? cmd.positional[1] : std::string();
  std::vector<Override> ov = cmd.overrides;
  const Scenario sc = path.empty() ? Scenario::defaults(ov) : Scenario::load(path, ov);
  if (o.out.empty()) o.out = fmt::format("{}-{}.ckpt", o.task, o.algo);
  learning::TrainerConfig cfg = trainer_config(o, sc.learning);

  learning::TaskFactory factory = [&](int /*env*/) -> std::unique_ptr<learning::Task> {
    if (o.task == "spectrum") return std::make_unique<SpectrumTask>(sc, o.slots);
    return std::make_unique<SearchTask>(sc);
  };
  if (!learning::is_ppo(cfg.algorithm)) {
    // The replay holds whole episodes: one must fit, with its final inputs.
    const int limit = factory(0)->spec().max_steps;
    if (sc.learning.q_buffer_steps < limit + 1) {
      throw InputError(path, "learning.q_buffer_steps", std::to_string(sc.learning.q_buffer_steps),
                       fmt::format("must be at least the episode limit + 1 = {}", limit + 1));
    }
  }
  if (!o.init.empty()) {
    try {  // before anything is written
      learning::check_init_policy(cfg, factory(0)->spec());
    } catch (const learning::Error& e) {
      throw InputError("", "--init", o.init, e.what());
    }
  }
  if (!o.replay.empty()) return replay_latest_trace(o, factory, cfg);

  analysis::Store results(o.db);  // fails early on a foreign file
  const std::string trace =
      fmt::format("train-{}-{}-{}", o.task, analysis::utc_now_iso(), getpid());
  std::unique_ptr<learning::TraceStore> store;
  if (o.trace_store == "sqlite") store = std::make_unique<analysis::SqliteTraceStore>(o.db, trace);
  if (o.trace_store == "memory") store = std::make_unique<learning::MemoryTraceStore>();
  analysis::RunWriter writer = train_run_writer(sc, o, trace);

  // --view: a server on its own thread; each new checkpoint is played into it between episodes.
  std::unique_ptr<TrainView> view;
  if (o.view_port >= 0 && o.replay.empty()) {
    o.view.port = static_cast<std::uint16_t>(o.view_port);
    view = std::make_unique<TrainView>(sc, o.task, o.out, o.view);
    fmt::print(stderr, "view: live at {} (one greedy episode per checkpoint, every {} episodes)\n",
               view->url(), o.save_every);
  }

  Progress progress(fmt::format("train {} {}", o.task, o.algo),
                    static_cast<std::uint64_t>(o.episodes), "episodes");
  progress.set_enabled(!o.quiet);
  std::int64_t steps_total = 0;
  const bool ppo = learning::is_ppo(cfg.algorithm);
  const auto on_episode = [&](const learning::EpisodeReport& r) {
    steps_total += r.steps;
    const double rate = r.wall_s > 0 ? double(steps_total) / r.wall_s : 0;
    std::string status;
    writer.add_train_episode(report_episode(o, ppo, r, rate, status));
    if (r.imitation) status += ", imitating " + sc.learning.imitation_teacher;
    progress.update(static_cast<std::uint64_t>(r.episode + 1), status);
    if (view) view->poll();
  };
  const learning::TrainResult res =
      train_until_done_or_stopped(factory, cfg, on_episode, store.get(), writer, results);

  writer.add_param("env_steps", std::to_string(res.env_steps));
  writer.add_param("updates", std::to_string(res.updates));
  if (res.stopped) {
    progress.finish(fmt::format("interrupted after {} episodes", res.episodes));
    const std::int64_t run_id = writer.commit(
        results, analysis::RunStatus::kInterrupted,
        fmt::format("interrupted by a signal after {} of {} episodes", res.episodes, o.episodes));
    fmt::print(stderr,
               "interrupted: {} episodes trained; checkpoint {}; curve so far: run {} in {} "
               "(status interrupted)\n",
               res.episodes, o.out, run_id, o.db);
    return kInterruptedExitCode;
  }
  progress.finish(fmt::format("{} env steps, {} updates", res.env_steps, res.updates));
  const std::int64_t run_id = writer.commit(results);
  fmt::print(stderr,
             "trained {} episodes in {:.1f} s; checkpoint {}; curve: run {} in {} "
             "(cosearch query {} training_curve)\n",
             res.episodes, res.wall_s, o.out, run_id, o.db, o.db);
  if (view) {
    view->poll();  // the final checkpoint
    view->finish(run_id);
    fmt::print(stderr, "view: {} episodes played; still serving {} (Ctrl-C to stop)\n",
               view->played(), view->url());
    const InterruptGuard interrupt;
    while (!interrupt.requested()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return 0;
}

}  // namespace cosearch::scenarios
