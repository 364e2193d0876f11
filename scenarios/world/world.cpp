#include "scenarios/world/world.h"

#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "analysis/event_recorder.h"
#include "des/error.h"
#include "scenarios/tasks/tasks.h"
#include "scenarios/world/learned_policies.h"

namespace cosearch::scenarios {

// ---- RadioUploadLink ----------------------------------------------------------------------

RadioUploadLink::RadioUploadLink(radio::SlotEngine& slots, double cell_m, double altitude_m)
    : slots_{slots}, cell_m_{cell_m}, altitude_m_{altitude_m} {
  pos_.resize(slots.uav_count());
  mu_.assign(slots.uav_count(), 0);
}

void RadioUploadLink::begin_upload(std::uint64_t cycle, std::span<const mission::UavState> uavs,
                                   des::Time start) {
  // Cell centres in metres, origin at the area's south-west corner (as the radio's Point).
  for (std::size_t i = 0; i < uavs.size(); ++i) {
    pos_[i] = radio::UavPosition{(uavs[i].cell.x + 0.5) * cell_m_, (uavs[i].cell.y + 0.5) * cell_m_,
                                 altitude_m_};
  }
  slots_.set_uav_positions(pos_);
  cycle_ = cycle;
  slot_in_window_ = 0;
  std::fill(mu_.begin(), mu_.end(), std::uint8_t{0});
  slots_.schedule_window(start, &RadioUploadLink::on_window, this);
}

void RadioUploadLink::on_window(void* ctx, const radio::WindowResult& w) {
  auto* self = static_cast<RadioUploadLink*>(ctx);
  for (std::size_t i = 0; i < w.uavs.size(); ++i) self->mu_[i] = w.uavs[i].mu ? 1 : 0;
}

// ---- the recorder -------------------------------------------------------------------------

/// Watches slots and cycles: always accumulates the episode's statistics; stores rows in the
/// writer at its trace level.
class World::Recorder final : public mission::CycleObserver {
 public:
  explicit Recorder(World& w) : world_{w} {}

  void begin(std::int64_t episode, analysis::RunWriter* writer, EpisodeStats* stats) {
    episode_ = episode;
    writer_ = writer;
    stats_ = stats;
    pending_.clear();
    map_started_ = false;
    full_ = writer_ != nullptr && writer_->wants(analysis::TraceLevel::kFull);
    cycles_ = writer_ != nullptr && writer_->wants(analysis::TraceLevel::kCycles);
    if (full_) events_ = std::make_unique<analysis::EventRecorder>(*writer_, world_.kernel_, episode);
  }

  void end() {
    flush_pending(-1);
    events_.reset();
    if (!cycles_) return;
    const auto& m = *world_.mission_;
    const mission::Grid& g = m.grid();
    // Targets with their outcome, and the initial and final maps.
    for (std::size_t k = 0; k < m.layout().targets.size(); ++k) {
      const mission::Cell c = m.layout().targets[k];
      const double q = m.gtpm().q[static_cast<std::size_t>(g.index(c))];
      analysis::TargetRow row{episode_, static_cast<std::int64_t>(k), c.x, c.y, {}};
      if (mission::resolved_present(q, m.model())) row.found = true;
      else if (mission::resolved_absent(q, m.model())) row.found = false;
      writer_->add_target(row);
    }
    if (!map_started_) add_map(analysis::TpmStage::kInitial, m.initial_map());
    add_map(analysis::TpmStage::kFinal, m.gtpm());
  }

  static void on_slot(void* ctx, const radio::SlotResult& slot) {
    static_cast<Recorder*>(ctx)->slot(slot);
  }

  void on_cycle(const mission::CycleResult& r, const mission::SearchView& /*view*/) override {
    EpisodeStats& s = *stats_;
    s.uav_cycles += r.mu.size();
    for (std::uint8_t m : r.mu) s.uploads_ok += m;
    s.total_reward += r.uncertainty_drop;
    if (!cycles_) return;
    const auto cycle = static_cast<std::int64_t>(r.cycle) + 1;
    int ok = 0;
    for (std::uint8_t m : r.mu) ok += m;
    writer_->add_cycle(analysis::CycleRow{episode_, cycle, r.time.seconds(), r.coverage,
                                          r.total_uncertainty, ok, r.uncertainty_drop});
    add_map_changes(cycle);
    // The heading chosen at the end of the previous cycle is where this one's UAVs came from.
    flush_pending(1);
    const radio::WindowResult* w = world_.radio_link_ ? &world_.radio_link_->last_window() : nullptr;
    for (std::size_t i = 0; i < r.uavs.size(); ++i) {
      analysis::UavCycleRow row{episode_, cycle, static_cast<std::int64_t>(i), r.uavs[i].cell.x,
                                r.uavs[i].cell.y, -1, r.mu[i] != 0, 0.0, 0.0};
      if (w != nullptr && i < w->uavs.size()) {
        row.data_bits = w->uavs[i].data_bits;
        row.r_max_bits = w->uavs[i].r_max_bits;
      }
      pending_.push_back(row);
    }
  }

 private:
  void slot(const radio::SlotResult& slot) {
    // A window's sensing slot carries no upload: no statistic, no stored row.
    if (slot.listen_only) return;
    EpisodeStats& s = *stats_;
    ++s.slots;
    const auto free = world_.slots_->free_rate_bps();
    for (std::size_t i = 0; i < slot.uavs.size(); ++i) {
      const radio::UavSlotResult& u = slot.uavs[i];
      s.sum_rate_bps_total += u.rate_bps;
      s.genie_rate_bps_total += free[i];
      s.switches += u.switched;
      s.jammed += u.jammed;
      s.collided += u.collided;
    }
    RadioUploadLink& link = *world_.radio_link_;
    const int in_window = link.slot_in_window();
    link.count_slot();
    if (!full_) return;
    const auto cycle = static_cast<std::int64_t>(link.cycle()) + 1;
    for (std::size_t i = 0; i < slot.uavs.size(); ++i) {
      const radio::UavSlotResult& u = slot.uavs[i];
      writer_->add_slot(analysis::SlotRow{episode_, cycle, in_window, static_cast<std::int64_t>(i),
                                          u.channel, slot.start.seconds(), u.sinr_db, u.rate_bps,
                                          u.jammed, u.collided, u.switched});
    }
    // Jammers at the slot's end; with hops on slot boundaries (the paper) these are the
    // channels of the whole slot. A hop inside the slot: the share of its last sub-interval.
    const double share = slot.sub_intervals.empty()
                             ? 1.0
                             : des::ratio(slot.sub_intervals.back().length, slot.length);
    for (std::size_t j = 0; j < slot.jammer_channels.size(); ++j) {
      writer_->add_jammer_slot(analysis::JammerSlotRow{episode_, cycle, in_window,
                                                       static_cast<std::int64_t>(j),
                                                       slot.jammer_channels[j], share});
    }
  }

  void flush_pending(int from_state) {
    if (pending_.empty()) return;
    const auto uavs = world_.mission_->uavs();
    for (std::size_t i = 0; i < pending_.size(); ++i) {
      if (from_state > 0 && i < uavs.size()) {
        pending_[i].heading = uavs[i].hovered ? mission::kActionCount - 1 : uavs[i].last_heading;
      }
      writer_->add_uav_cycle(pending_[i]);
    }
    pending_.clear();
  }

  // The initial map goes out with the first cycle (a live view needs it then), and after each
  // cycle the cells whose GTPM log-odds changed, in key order (x, then y).
  void add_map_changes(std::int64_t cycle) {
    const auto& m = *world_.mission_;
    if (!map_started_) {
      add_map(analysis::TpmStage::kInitial, m.initial_map());
      last_q_ = m.initial_map().q;
      map_started_ = true;
    }
    const mission::Tpm& g = m.gtpm();
    const std::int64_t nx = g.grid.nx, ny = g.grid.ny;
    for (std::int64_t x = 0; x < nx; ++x) {
      for (std::int64_t y = 0; y < ny; ++y) {
        const auto k = static_cast<std::size_t>(y * nx + x);
        if (g.q[k] == last_q_[k]) continue;
        last_q_[k] = g.q[k];
        writer_->add_tpm_change(analysis::TpmChangeRow{
            episode_, cycle, x, y, mission::probability_from_log_odds(g.q[k])});
      }
    }
  }

  void add_map(analysis::TpmStage stage, const mission::Tpm& tpm) {
    std::vector<double> p(tpm.q.size());
    for (std::size_t k = 0; k < p.size(); ++k) p[k] = mission::probability_from_log_odds(tpm.q[k]);
    writer_->add_tpm(episode_, stage, tpm.grid.nx, tpm.grid.ny, p);
  }

  World& world_;
  std::int64_t episode_ = 0;
  analysis::RunWriter* writer_ = nullptr;
  EpisodeStats* stats_ = nullptr;
  bool full_ = false, cycles_ = false, map_started_ = false;
  std::vector<double> last_q_;
  std::vector<analysis::UavCycleRow> pending_;
  std::unique_ptr<analysis::EventRecorder> events_;
};

// ---- World --------------------------------------------------------------------------------

namespace {

// A value that names a checkpoint (names_checkpoint) must be a file: never a policy instead.
void require_checkpoint(const char* key, const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) {
    throw InputError("", key, path, fmt::format("no such checkpoint file ({})", kPolicyRule));
  }
}

}  // namespace

World::World(const Scenario& scenario, const std::string& spectrum, const std::string& search)
    : scenario_{scenario}, perfect_{spectrum == "perfect"}, kernel_{4096} {
  const des::SeedTree seeds(scenario_.run.seed);
  const mission::MissionConfig& mc = scenario_.mission;
  const auto n = static_cast<std::size_t>(mc.uav.count);
  if (perfect_) {
    link_ = std::make_unique<mission::PerfectUploadLink>();
  } else {
    slots_ = std::make_unique<radio::SlotEngine>(kernel_, scenario_.radio, n, seeds);
    radio::PolicyOptions opt;
    opt.uav_count = mc.uav.count;
    opt.channel_count = scenario_.radio.channels;
    opt.rng = seeds.stream("radio.policy");
    if (names_checkpoint(spectrum)) {
      require_checkpoint("--spectrum", spectrum);
      channel_policy_ =
          std::make_unique<LearnedChannelPolicy>(spectrum, mc.uav.count, scenario_.radio.channels);
    } else {
      try {
        channel_policy_ = radio::make_channel_policy(spectrum, opt);
      } catch (const InputError&) {
        std::string names = "perfect";
        for (auto nm : radio::channel_policy_names()) names += fmt::format(", {}", nm);
        throw InputError("", "--spectrum", spectrum,
                         fmt::format("unknown channel policy (one of {}; {})", names, kPolicyRule));
      }
    }
    slots_->set_policy(*channel_policy_);
  }
  if (names_checkpoint(search)) {
    require_checkpoint("--search", search);
    search_policy_ =
        std::make_unique<LearnedSearchPolicy>(search, mc.uav.count, mission::make_grid(mc.area));
  } else {
    try {
      search_policy_ = mission::make_search_policy(search, mc.rollout);
    } catch (const InputError&) {
      std::string names;
      for (auto nm : mission::search_policy_names()) {
        names += fmt::format("{}{}", names.empty() ? "" : ", ", nm);
      }
      throw InputError("", "--search", search,
                       fmt::format("unknown search policy (one of {}; {})", names, kPolicyRule));
    }
  }
  if (!perfect_) {
    auto radio_link = std::make_unique<RadioUploadLink>(*slots_, mc.area.cell_m, mc.uav.altitude_m);
    radio_link_ = radio_link.get();
    link_ = std::move(radio_link);
  }
  mission_ = std::make_unique<mission::SearchMission>(kernel_, mc, *link_, *search_policy_);
  recorder_ = std::make_unique<Recorder>(*this);
  mission_->set_cycle_observer(recorder_.get());
  if (slots_) slots_->set_slot_observer(&Recorder::on_slot, recorder_.get());
  kernel_.add_observer(
      +[](void* ctx, const des::EventInfo& e) {
        auto& f = *static_cast<std::uint64_t*>(ctx);
        f = des::splitmix64(f ^ static_cast<std::uint64_t>(e.time.ns()) ^
                            (static_cast<std::uint64_t>(e.type) << 56));
      },
      &fingerprint_);
}

World::~World() = default;

des::SeedTree World::episode_seeds(std::int64_t e) const {
  return des::episode_seeds(scenario_.run.seed, static_cast<std::uint64_t>(e));
}

bool World::run_episode(std::int64_t episode, analysis::RunWriter* writer, EpisodeStats& out,
                        const std::atomic<bool>* stop) {
  out = EpisodeStats{};
  const des::SeedTree seeds = episode_seeds(episode);
  if (slots_) {
    // A new episode: fresh observations, the policy's memory cleared, jammer phases drawn
    // for this episode (MODEL §1: phases from the seed).
    des::Rng phase_rng = seeds.stream("radio.jammer_phases");
    const std::vector<int> phases = radio::jammer_start_channels(scenario_.radio, phase_rng);
    slots_->reset_observations();
    channel_policy_->reset();
    slots_->start_jammers(kernel_.now(), phases);
  }
  recorder_->begin(episode, writer, &out);
  mission_->start_episode(seeds);
  if (bounds_) {
    const mission::SearchMission& m = *mission_;
    out.bounds = mission::completion_bounds(m.initial_map(), m.layout(), m.start_cells(),
                                            m.footprint(), m.model());
  }
  while (mission_->run_cycle()) {
    if (stop != nullptr && stop->load(std::memory_order_relaxed)) return false;
  }
  out.search = mission_->summary();
  recorder_->end();
  if (writer != nullptr) {
    const mission::EpisodeSummary& s = out.search;
    analysis::EpisodeRow row;
    row.episode = episode;
    row.seed = seeds.seed();
    row.cycles = static_cast<std::int64_t>(s.cycles);
    row.completed = s.cycles_to_completion.has_value();
    row.initial_coverage = s.initial_coverage;
    row.final_coverage = s.final_coverage;
    row.targets = s.targets;
    row.targets_found = s.targets_found;
    row.wrongly_cleared = s.targets_wrongly_cleared;
    row.slots = static_cast<std::int64_t>(out.slots);
    row.mean_sum_rate_bps = out.mean_sum_rate_bps();
    row.genie_sum_rate_bps = out.slots ? out.genie_rate_bps_total / double(out.slots) : 0.0;
    row.upload_success_rate = out.upload_success();
    row.switches = static_cast<std::int64_t>(out.switches);
    row.jammed_uav_slots = static_cast<std::int64_t>(out.jammed);
    row.collided_uav_slots = static_cast<std::int64_t>(out.collided);
    row.total_reward = out.total_reward;
    writer->add_episode(row);
    if (out.bounds) {
      const mission::CompletionBounds& b = *out.bounds;
      analysis::EpisodeBoundRow br;
      br.episode = episode;
      br.look_count = b.look_count;
      br.confirmation = b.confirmation;
      br.reach = b.reach;
      if (b.tour) br.tour = *b.tour;
      br.best = b.best();
      writer->add_episode_bounds(br);
    }
  }
  return true;
}

analysis::RunInfo make_run_info(const Scenario& s, const std::string& kind,
                                const std::string& spectrum, const std::string& search) {
  analysis::RunInfo info;
  info.kind = kind;
  info.scenario_path = s.path;
  info.scenario_text = s.resolved_text();
  info.overrides = s.overrides_text();
  info.seed = s.run.seed;
  info.git_revision = git_revision();
  info.spectrum_policy = spectrum;
  info.search_policy = search;
  info.episodes = s.run.episodes;
  info.trace_level = s.run.trace;
  info.uavs = s.mission.uav.count;
  info.channels = s.radio.channels;
  info.jammers = s.radio.jammer.count;
  info.grid_x = std::llround(s.mission.area.width_m / s.mission.area.cell_m);
  info.grid_y = std::llround(s.mission.area.height_m / s.mission.area.cell_m);
  info.slots_per_cycle = s.radio.upload_slots;
  info.cycle_limit = s.mission.max_cycles;
  return info;
}

}  // namespace cosearch::scenarios
