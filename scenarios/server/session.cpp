#include "scenarios/server/session.h"

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include <fmt/format.h>

#include "core/random.h"
#include "des/error.h"
#include "scenarios/tasks/tasks.h"

namespace cosearch::scenarios::server {
namespace {

/// Per-reset options of a task beyond the scenario ("slots"; "time_cost" overrides the
/// scenario's learning.search_time_cost).
struct TaskOptions {
  int slots = 1000;
  std::optional<double> time_cost{};
};

/// One servable task: how to build it and what its step info holds. A joint task is one
/// more row here.
struct TaskKind {
  std::string_view name;
  std::unique_ptr<learning::Task> (*make)(const Scenario&, const TaskOptions&);
  /// The step's "info": figures of the episode so far, the same names in the same order at
  /// every step (a compact reply sends only the values, in the order the reset reply names).
  void (*info)(learning::Task&, std::vector<learning::Metric>& out);
};

void write_metrics(JsonWriter& w, const std::vector<learning::Metric>& metrics) {
  for (const learning::Metric& m : metrics) w.key(m.name).value(m.value);
}

/// Sets out[k] to (name, value), reusing the names' storage after the first call.
void set_metric(std::vector<learning::Metric>& out, std::size_t k, std::string_view name,
                double value) {
  if (out.size() <= k) out.resize(k + 1);
  if (out[k].name != name) out[k].name.assign(name);
  out[k].value = value;
}

const std::array<TaskKind, 2> kTasks = {{
    {"spectrum",
     [](const Scenario& s, const TaskOptions& o) -> std::unique_ptr<learning::Task> {
       return std::make_unique<SpectrumTask>(s, o.slots);
     },
     [](learning::Task& t, std::vector<learning::Metric>& out) {
       // The episode's figures so far: genie fraction (the total rate over the total interference-free rate, MODEL §5)
       // and the mean sum rate.
       t.episode_metrics(out);
     }},
    {"search",
     [](const Scenario& s, const TaskOptions& o) -> std::unique_ptr<learning::Task> {
       if (!o.time_cost) return std::make_unique<SearchTask>(s);
       Scenario with_cost = s;
       with_cost.learning.search_time_cost = *o.time_cost;
       return std::make_unique<SearchTask>(with_cost);
     },
     [](learning::Task& t, std::vector<learning::Metric>& out) {
       const mission::EpisodeSummary s = static_cast<SearchTask&>(t).mission().summary();
       set_metric(out, 0, "coverage", s.final_coverage);
       set_metric(out, 1, "cycles", static_cast<double>(s.cycles));
       set_metric(out, 2, "targets_found", static_cast<double>(s.targets_found));
       out.resize(3);
     }},
}};

constexpr std::array<std::string_view, kTasks.size()> kTaskNames = {"spectrum", "search"};

void append_override_value(const JsonView& v, std::string_view key, std::string& out) {
  if (v.is_string()) {
    out.append(v.string());
  } else if (v.is_bool()) {
    out.append(v.boolean() ? "true" : "false");
  } else if (v.is_number()) {
    const double x = v.number();
    if (x == std::floor(x) && std::fabs(x) < 1e15) {
      fmt::format_to(std::back_inserter(out), "{}", static_cast<std::int64_t>(x));
    } else {
      fmt::format_to(std::back_inserter(out), "{}", x);
    }
  } else {
    throw ProtocolError(fmt::format("override \"{}\": the value must be a string, number or bool",
                                    key));
  }
}

std::uint64_t parse_seed(const JsonView& v) {
  if (v.is_string()) {
    // Full 64-bit seeds travel as decimal text (JSON numbers are exact only up to 2^53).
    const std::string_view s = v.string();
    std::uint64_t x = 0;
    if (s.empty() || s.size() > 20) throw ProtocolError("seed: expected decimal digits");
    for (const char c : s) {
      if (c < '0' || c > '9') throw ProtocolError("seed: expected decimal digits");
      const auto d = static_cast<std::uint64_t>(c - '0');
      if (x > (std::numeric_limits<std::uint64_t>::max() - d) / 10) {
        throw ProtocolError("seed: larger than 2^64 - 1");
      }
      x = x * 10 + d;
    }
    return x;
  }
  return static_cast<std::uint64_t>(v.integer("seed", 0, std::int64_t{1} << 53));
}

}  // namespace

std::span<const std::string_view> served_tasks() { return kTaskNames; }

Session::Session(const ServeConfig& config) : config_{config} {}
Session::~Session() = default;

bool Session::handle(std::span<const std::uint8_t> payload, MessageWriter& out) {
  try {
    decode_message(payload, request_);
    return dispatch(request_, out);
  } catch (const ProtocolError& e) {
    out.error(e.what(), /*fatal=*/false);
  } catch (const InputError& e) {
    out.error(e.what(), /*fatal=*/false);
  } catch (const std::exception& e) {
    // A task failing inside its step leaves its state unknown: end the episode.
    running_ = ended_ = false;
    out.error(fmt::format("internal error: {}", e.what()), /*fatal=*/false);
  }
  return true;
}

bool Session::dispatch(const Message& request, MessageWriter& out) {
  const JsonView h = request.header();
  switch (request.type) {
    case MessageType::kHello: {
      // Without "version" the session speaks version 1 (what every version-1 client expects).
      JsonView v = h;
      int version = 1;
      if (h.find("version", v)) {
        const std::int64_t asked = v.integer("version", 0, 1 << 30);
        if (asked < kMinProtocolVersion || asked > kProtocolVersion) {
          throw ProtocolError(fmt::format("protocol version {} is not supported (this server "
                                          "speaks versions {} to {})", asked,
                                          kMinProtocolVersion, kProtocolVersion));
        }
        version = static_cast<int>(asked);
      }
      version_ = version;
      out.begin("hello");
      out.header().key("version").value(version).key("versions").begin_array();
      for (int k = kMinProtocolVersion; k <= kProtocolVersion; ++k) out.header().value(k);
      out.header().end_array().key("server").value("cosearch");
      out.header().key("tasks").begin_array();
      for (const std::string_view t : kTaskNames) out.header().value(t);
      out.header().end_array();
      out.header().key("max_message").value(static_cast<std::uint64_t>(config_.max_message));
      out.finish();
      return true;
    }
    case MessageType::kReset:
      reset(request, out);
      return true;
    case MessageType::kStep:
      step(request, out);
      return true;
    case MessageType::kClose:
      running_ = ended_ = false;
      out.begin("close");
      out.finish();
      return false;
  }
  return true;
}

void Session::reset(const Message& request, MessageWriter& out) {
  const JsonView h = request.header();
  JsonView v = h;
  int kind = task_kind_;
  if (h.find("task", v)) {
    if (!v.is_string()) throw ProtocolError("reset: \"task\" must be a string");
    kind = -1;
    for (std::size_t k = 0; k < kTasks.size(); ++k) {
      if (v.string() == kTasks[k].name) kind = static_cast<int>(k);
    }
    if (kind < 0) {
      throw ProtocolError(fmt::format("reset: unknown task \"{}\" (served: {})", v.string(),
                                      fmt::join(kTaskNames, ", ")));
    }
  } else if (kind < 0) {
    throw ProtocolError("reset: the first reset must name a \"task\"");
  }
  TaskOptions opt;
  opt.slots = config_.spectrum_slots;
  if (h.find("slots", v)) opt.slots = static_cast<int>(v.integer("reset: slots", 1, 10'000'000));
  if (h.find("time_cost", v)) {
    if (!v.is_number()) throw ProtocolError("reset: \"time_cost\" must be a number");
    opt.time_cost = v.number();
  }
  // The key that decides whether the current task instance can be reused.
  key_scratch_.clear();
  fmt::format_to(std::back_inserter(key_scratch_), "{}\n{}\n{}\n", kind, opt.slots,
                 opt.time_cost ? fmt::format("{}", *opt.time_cost) : std::string("scenario"));
  JsonView ov = h;
  const bool has_overrides = h.find("overrides", ov);
  if (has_overrides) {
    if (!ov.is_object()) throw ProtocolError("reset: \"overrides\" must be an object");
    for (std::uint32_t i = 0; i < ov.size(); ++i) {
      const std::string_view key = ov.key_at(i, v);
      key_scratch_.append(key);
      key_scratch_.push_back('=');
      append_override_value(v, key, key_scratch_);
      key_scratch_.push_back('\n');
    }
  }
  // The seed and episode are read before anything changes, so a bad one leaves the session
  // as it was.
  std::uint64_t seed = 0;
  const bool has_seed = h.find("seed", v);
  if (has_seed) seed = parse_seed(v);
  std::optional<std::uint64_t> episode;
  if (h.find("episode", v)) {
    episode = static_cast<std::uint64_t>(v.integer("reset: episode", 0, std::int64_t{1} << 53));
  }

  running_ = ended_ = false;
  if (!task_ || key_scratch_ != task_key_) {
    task_.reset();
    task_key_.clear();
    overrides_ = config_.overrides;
    if (has_overrides) {
      for (std::uint32_t i = 0; i < ov.size(); ++i) {
        const std::string_view key = ov.key_at(i, v);
        Override o{std::string(key), {}};
        append_override_value(v, key, o.value);
        overrides_.push_back(std::move(o));
      }
    }
    const Scenario sc = config_.scenario_text.empty()
                            ? Scenario::defaults(overrides_)
                            : Scenario::parse(config_.scenario_text, config_.scenario_name, overrides_);
    task_ = kTasks[static_cast<std::size_t>(kind)].make(sc, opt);
    task_kind_ = kind;
    task_key_ = key_scratch_;
    if (!has_seed) {
      seed_ = sc.run.seed;
      next_episode_ = 0;
    }
  }
  // Episode k of seed S, by the rule `cosearch run --seed S` and `cosearch train --seed S`
  // follow (des::episode_seeds): a reset with a seed starts at its episode 0 (or the one
  // asked for), and each reset without one plays the next episode of the current seed.
  if (has_seed) {
    seed_ = seed;
    next_episode_ = 0;
  }
  const std::uint64_t k = episode.value_or(next_episode_);
  next_episode_ = k + 1;
  task_->reset(core::episode_seed(seed_, k));
  spec_ = task_->spec();
  const auto n = static_cast<std::size_t>(spec_.num_agents);
  actions_.resize(n);
  rewards_.resize(n);
  mask_.resize(static_cast<std::size_t>(spec_.num_actions));
  running_ = true;
  step_ = 0;

  out.begin("reset");
  JsonWriter& w = out.header();
  w.key("task").value(kTasks[static_cast<std::size_t>(kind)].name);
  w.key("seed").value(seed_).key("episode").value(k);
  w.key("spec").begin_object();
  w.key("num_agents").value(spec_.num_agents).key("obs_dim").value(spec_.obs_dim);
  w.key("state_dim").value(spec_.state_dim).key("num_actions").value(spec_.num_actions);
  w.key("max_steps").value(spec_.max_steps);
  w.key("obs_map").begin_array().value(spec_.obs_map.height).value(spec_.obs_map.width).value(spec_.obs_map.channels).end_array();
  w.key("state_map").begin_array().value(spec_.state_map.height).value(spec_.state_map.width).value(spec_.state_map.channels).end_array();
  w.end_object();
  if (version_ >= kCompactVersion) {
    // The names of a compact step reply's info values, in order.
    kTasks[static_cast<std::size_t>(kind)].info(*task_, info_);
    w.key("info_names").begin_array();
    for (const learning::Metric& m : info_) w.value(m.name);
    w.end_array();
  }
  write_arrays(out);
  out.finish();
}

void Session::step(const Message& request, MessageWriter& out) {
  if (!task_ || (!running_ && !ended_)) {
    throw ProtocolError("step before reset: send a reset first");
  }
  if (ended_) {
    throw ProtocolError(fmt::format("step after the episode ended (at step {}): send a reset",
                                    step_));
  }
  // Validate every action before touching the task, so an invalid step changes nothing.
  const auto n = static_cast<std::uint32_t>(spec_.num_agents);
  const auto check = [&](std::uint32_t i, double x) {
    if (x < 0 || x >= spec_.num_actions) {
      throw ProtocolError(fmt::format("step: agent {}: action {} out of range [0, {})", i, x,
                                      spec_.num_actions));
    }
    const int act = static_cast<int>(x);
    task_->action_mask(static_cast<int>(i), mask_);
    if (!mask_[static_cast<std::size_t>(act)]) {
      throw ProtocolError(fmt::format("step: agent {}: action {} is masked (not allowed now)", i, act));
    }
    actions_[i] = act;
  };
  const auto wrong_count = [&](std::uint32_t got) {
    return ProtocolError(fmt::format("step: wrong number of actions: got {}, the task has {} agents",
                                     got, spec_.num_agents));
  };
  if (request.compact) {
    if (version_ < kCompactVersion) {
      throw ProtocolError(fmt::format("compact step: needs protocol version {}: send "
                                      "{{\"type\":\"hello\",\"version\":{}}} first",
                                      kCompactVersion, kCompactVersion));
    }
    const ArrayView& a = request.arrays.front();
    if (a.shape[0] != n) throw wrong_count(a.shape[0]);
    for (std::uint32_t i = 0; i < n; ++i) {
      std::int32_t x;
      std::memcpy(&x, a.bytes.data() + 4 * std::size_t{i}, 4);
      check(i, x);
    }
  } else {
    const JsonView h = request.header();
    JsonView a = h;
    if (!h.find("actions", a) || !a.is_array()) {
      throw ProtocolError("step: \"actions\" must be a list with one action per agent");
    }
    if (a.size() != n) throw wrong_count(a.size());
    std::uint32_t i = 0;
    for (JsonView e = a.at(0); i < n; ++i) {
      if (i > 0) e = a.at(i);
      if (!e.is_number() || e.number() != std::floor(e.number())) {
        throw ProtocolError(fmt::format("step: agent {}: the action must be an integer", i));
      }
      check(i, e.number());
    }
  }
  const learning::StepOutcome outcome = task_->step(actions_, rewards_);
  ++step_;
  if (outcome.done()) {
    running_ = false;
    ended_ = true;
  }
  kTasks[static_cast<std::size_t>(task_kind_)].info(*task_, info_);
  if (request.compact && !outcome.done()) {
    // The compact reply (version 2): the same figures without a JSON header. The step that
    // ends the episode gets the full reply below, with its metrics.
    write_compact(out, outcome);
    return;
  }
  out.begin("step");
  JsonWriter& w = out.header();
  w.key("step").value(step_).key("terminated").value(outcome.terminated);
  w.key("truncated").value(outcome.truncated);
  w.key("info").begin_object();
  write_metrics(w, info_);
  w.end_object();
  if (outcome.done()) {
    task_->episode_metrics(metrics_);
    w.key("metrics").begin_object();
    write_metrics(w, metrics_);
    w.end_object();
  }
  const auto r = out.add_f32("reward", {n});
  std::copy(rewards_.begin(), rewards_.end(), r.begin());
  write_arrays(out);
  out.finish();
}

void Session::write_compact(MessageWriter& out, const learning::StepOutcome& outcome) {
  const CompactStepSizes z{.info = static_cast<std::uint32_t>(info_.size()),
                           .agents = static_cast<std::uint32_t>(spec_.num_agents),
                           .obs_dim = static_cast<std::uint32_t>(spec_.obs_dim),
                           .actions = static_cast<std::uint32_t>(spec_.num_actions),
                           .state_dim = static_cast<std::uint32_t>(spec_.state_dim)};
  const std::uint32_t flags = (outcome.terminated ? kCompactTerminated : 0u) |
                              (outcome.truncated ? kCompactTruncated : 0u);
  const MessageWriter::CompactStepReply r =
      out.begin_compact(z, flags, static_cast<std::uint64_t>(step_));
  for (std::size_t k = 0; k < info_.size(); ++k) {
    std::memcpy(r.info.data() + 8 * k, &info_[k].value, 8);
  }
  std::copy(rewards_.begin(), rewards_.end(), r.reward.begin());
  const std::size_t d = z.obs_dim, m = z.actions;
  for (std::size_t i = 0; i < z.agents; ++i) {
    task_->observation(static_cast<int>(i), r.obs.subspan(i * d, d));
    task_->action_mask(static_cast<int>(i), r.mask.subspan(i * m, m));
  }
  task_->state(r.state);
}

void Session::write_arrays(MessageWriter& out) {
  const auto n = static_cast<std::uint32_t>(spec_.num_agents);
  const auto d = static_cast<std::uint32_t>(spec_.obs_dim);
  const auto m = static_cast<std::uint32_t>(spec_.num_actions);
  const auto obs = out.add_f32("obs", {n, d});
  for (std::uint32_t i = 0; i < n; ++i) task_->observation(static_cast<int>(i), obs.subspan(i * d, d));
  const auto mask = out.add_u8("mask", {n, m});
  for (std::uint32_t i = 0; i < n; ++i) task_->action_mask(static_cast<int>(i), mask.subspan(i * m, m));
  const auto st = out.add_f32("state", {static_cast<std::uint32_t>(spec_.state_dim)});
  task_->state(st);
}

}  // namespace cosearch::scenarios::server
