#include "mission/search_mission.h"

#include <stdexcept>

#include <fmt/format.h>

namespace cosearch::mission {
namespace {
MissionConfig checked(MissionConfig cfg) {
  check(cfg);  // throws InputError on the first problem
  return cfg;
}
}  // namespace

SearchMission::SearchMission(des::Kernel& kernel, MissionConfig cfg, UploadLink& link,
                             SearchPolicy& policy)
    : kernel_{kernel},
      cfg_{checked(std::move(cfg))},
      link_{&link},
      policy_{&policy},
      grid_{make_grid(cfg_.area)},
      footprint_{make_footprint(cfg_.sensor.radius_m, cfg_.area.cell_m)},
      model_{make_tpm_model(cfg_.sensor, cfg_.tpm)},
      starts_{mission::start_cells(cfg_)},
      cycle_{des::Time::from_seconds(cfg_.timing.cycle_s)},
      t_sense_{des::Time::from_seconds(cfg_.timing.sense_offset_s)},
      t_upload_{des::Time::from_seconds(cfg_.timing.upload_offset_s)},
      t_fuse_{des::Time::from_seconds(cfg_.timing.fuse_offset_s)},
      t_broadcast_{des::Time::from_seconds(cfg_.timing.broadcast_offset_s)},
      t_decide_{des::Time::from_seconds(cfg_.timing.decide_offset_s)} {
  ev_sense_ = kernel_.register_handler<Sense>(*this, "mission.sense");
  ev_upload_ = kernel_.register_handler<Upload>(*this, "mission.upload");
  ev_fuse_ = kernel_.register_handler<Fuse>(*this, "mission.fuse");
  ev_broadcast_ = kernel_.register_handler<Broadcast>(*this, "mission.broadcast");
  ev_decide_ = kernel_.register_handler<Decide>(*this, "mission.decide");

  const auto n_uav = static_cast<std::size_t>(cfg_.uav.count);
  const auto n_cells = static_cast<std::size_t>(grid_.cells());
  gtpm_ = Tpm{grid_, std::vector<double>(n_cells, 0.0)};
  initial_ = gtpm_;
  ltpm_.assign(n_uav, gtpm_);
  pending_updates_.reserve(n_uav);
  for (std::size_t i = 0; i < n_uav; ++i) pending_updates_.push_back(make_pending_updates(grid_));
  sensor_rng_.assign(n_uav, des::Rng{});
  uavs_.assign(n_uav, UavState{});
  masks_.assign(n_uav, ActionMask{});
  actions_.assign(n_uav, kHover);
  mu_.assign(n_uav, 0);
  u_.assign(n_cells, 0.0);
  unresolved_.reserve(n_cells);
  fusion_ = make_fusion_work(grid_);
  dirty_.reserve(n_cells);
  dirty_mark_.assign(n_cells, 0);
  scratch_cells_.assign(footprint_.offsets.size(), 0);
  layout_ = make_layout(grid_, {});
}

des::Time SearchMission::stage_time(std::uint64_t cycle, des::Time offset) const {
  return episode_start_ + cycle_ * static_cast<std::int64_t>(cycle) + offset;
}

void SearchMission::start_episode(const des::SeedTree& seeds) {
  des::Rng rng = cfg_.tpm.layout_seed ? des::SeedTree(*cfg_.tpm.layout_seed).stream("mission.targets")
                                      : seeds.stream("mission.targets");
  start_episode(seeds, draw_layout(grid_, cfg_.tpm, rng));
}

void SearchMission::start_episode(const des::SeedTree& seeds, TargetLayout layout) {
  kernel_.cancel(pending_);
  layout_ = std::move(layout);
  des::Rng prior_rng = seeds.stream("mission.prior_error");
  const auto centres = prior_centres(layout_, cfg_.tpm, prior_rng);
  initial_ = initial_tpm(grid_, centres, cfg_.tpm);
  gtpm_.q = initial_.q;
  for (Tpm& l : ltpm_) l.q = initial_.q;
  for (PendingUpdates& p : pending_updates_) clear(p);
  for (std::size_t i = 0; i < uavs_.size(); ++i) {
    sensor_rng_[i] = seeds.stream(fmt::format("mission.sensor/uav={}", i));
    uavs_[i] = UavState{starts_[i], cfg_.uav.start_heading, false, true};
  }
  update_masks();
  std::fill(mu_.begin(), mu_.end(), std::uint8_t{0});
  resolved_ = resolved_cells(gtpm_, model_);
  false_alarms_ = tally_targets(gtpm_, layout_, model_).false_alarms;
  // u of every cell; the filler cells all share one value, so most exponentials are skipped.
  total_u_ = 0.0;
  double last_q = 0.0, last_u = uncertainty(0.0, model_);
  for (std::size_t c = 0; c < u_.size(); ++c) {
    const double q = gtpm_.q[c];
    if (q != last_q) {
      last_q = q;
      last_u = uncertainty(q, model_);
    }
    u_[c] = last_u;
    total_u_ += last_u;
  }
  rebuild_unresolved();
  initial_coverage_ = static_cast<double>(resolved_) / static_cast<double>(grid_.cells());
  episode_start_ = kernel_.now();
  next_cycle_ = 0;
  result_ = CycleResult{};
  result_.coverage = initial_coverage_;
  result_.total_uncertainty = total_u_;
  result_.resolved_cells = resolved_;
  result_.uavs = uavs_;
  result_.mu = mu_;
  summary_ = EpisodeSummary{};
  summary_.initial_coverage = initial_coverage_;
  summary_.final_coverage = initial_coverage_;
  summary_.targets = static_cast<int>(layout_.targets.size());
  done_ = false;
  policy_->begin_episode(view());
  pending_ = kernel_.schedule_at(stage_time(0, t_sense_), ev_sense_, Sense{{0}});
}

bool SearchMission::run_cycle() {
  if (done_) return false;
  kernel_.run_until(stage_time(next_cycle_, t_decide_));
  return !done_;
}

EpisodeSummary SearchMission::run_episode() {
  while (run_cycle()) {
  }
  return summary();
}

EpisodeSummary SearchMission::summary() const { return summary_; }

SearchView SearchMission::view() const {
  const std::uint64_t cycle = next_cycle_ == 0 ? 0 : next_cycle_ - 1;
  return SearchView{grid_, footprint_, model_, cycle,       uavs_,          masks_,
                    ltpm_, gtpm_,      u_,     unresolved_, layout_.targets};
}

void SearchMission::rebuild_unresolved() {
  unresolved_.clear();
  for (int c = 0; c < grid_.cells(); ++c) {
    if (!is_resolved(gtpm_.q[static_cast<std::size_t>(c)], model_)) unresolved_.push_back(c);
  }
}

void SearchMission::update_masks() {
  for (std::size_t i = 0; i < uavs_.size(); ++i) masks_[i] = action_mask(uavs_[i], grid_);
}

void SearchMission::mark_dirty(int cell) {
  const auto c = static_cast<std::size_t>(cell);
  if (dirty_mark_[c] != dirty_epoch_) {
    dirty_mark_[c] = dirty_epoch_;
    dirty_.push_back(cell);
  }
}

void SearchMission::operator()(const Sense& e) {
  ++dirty_epoch_;
  dirty_.clear();
  result_.total_uncertainty = total_u_;  // u(t), for the reward below
  for (std::size_t i = 0; i < uavs_.size(); ++i) {
    const int n = sense(uavs_[i], layout_, footprint_, cfg_.sensor, model_, ltpm_[i],
                        pending_updates_[i], sensor_rng_[i], scratch_cells_);
    for (int k = 0; k < n; ++k) mark_dirty(scratch_cells_[static_cast<std::size_t>(k)]);
  }
  pending_ = kernel_.schedule_at(stage_time(e.cycle, t_upload_), ev_upload_, Upload{{e.cycle}});
}

void SearchMission::operator()(const Upload& e) {
  link_->begin_upload(e.cycle, uavs_, kernel_.now());
  // Lowest priority: a radio slot that ends exactly at the fuse instant still counts.
  pending_ = kernel_.schedule_at(stage_time(e.cycle, t_fuse_), ev_fuse_, Fuse{{e.cycle}},
                                 des::kLowestPriority);
}

void SearchMission::operator()(const Fuse& e) {
  const auto mu = link_->mu();
  if (mu.size() != mu_.size()) {
    throw std::logic_error("mission: UploadLink::mu() must hold one entry per UAV");
  }
  for (std::size_t i = 0; i < mu_.size(); ++i) mu_[i] = mu[i] != 0 ? 1 : 0;
  fuse_updates(gtpm_, pending_updates_, mu_, model_, cfg_.tpm.retain_unsent_updates, fusion_);
  int changed = 0, newly = 0, reopened = 0;
  for (std::size_t k = 0; k < fusion_.cells.size(); ++k) {
    const int cell = fusion_.cells[k];
    const double before = fusion_.old_q[k];
    const double after = gtpm_.q[static_cast<std::size_t>(cell)];
    mark_dirty(cell);
    if (after == before) continue;
    ++changed;
    const double u_after = uncertainty(after, model_);
    double& u = u_[static_cast<std::size_t>(cell)];
    total_u_ += u_after - u;
    u = u_after;
    const int r = (is_resolved(after, model_) ? 1 : 0) - (is_resolved(before, model_) ? 1 : 0);
    resolved_ += r;
    newly += r > 0 ? 1 : 0;
    reopened += r < 0 ? 1 : 0;
    if (layout_.is_target[static_cast<std::size_t>(cell)] == 0) {
      false_alarms_ +=
          (resolved_present(after, model_) ? 1 : 0) - (resolved_present(before, model_) ? 1 : 0);
    }
  }
  if (reopened > 0) {
    rebuild_unresolved();  // only without freeze_resolved
  } else if (newly > 0) {
    std::erase_if(unresolved_, [this](int c) {
      return is_resolved(gtpm_.q[static_cast<std::size_t>(c)], model_);
    });
  }
  result_.cells_changed = changed;
  result_.newly_resolved = newly;
  pending_ =
      kernel_.schedule_at(stage_time(e.cycle, t_broadcast_), ev_broadcast_, Broadcast{{e.cycle}});
}

void SearchMission::operator()(const Broadcast& e) {
  broadcast(gtpm_, ltpm_, dirty_);
  CycleResult& r = result_;
  r.cycle = e.cycle;
  r.time = kernel_.now();
  r.uncertainty_drop = r.total_uncertainty - total_u_;
  r.total_uncertainty = total_u_;
  r.resolved_cells = resolved_;
  r.coverage = static_cast<double>(resolved_) / static_cast<double>(grid_.cells());
  int found = 0, cleared = 0;
  for (Cell c : layout_.targets) {
    const double q = gtpm_.q[static_cast<std::size_t>(grid_.index(c))];
    found += resolved_present(q, model_) ? 1 : 0;
    cleared += resolved_absent(q, model_) ? 1 : 0;
  }
  r.targets_found = found;
  r.targets_wrongly_cleared = cleared;
  r.false_alarms = false_alarms_;
  r.mu = mu_;
  r.uavs = uavs_;
  r.terminated = resolved_ == grid_.cells();
  r.truncated = !r.terminated && e.cycle + 1 >= static_cast<std::uint64_t>(cfg_.max_cycles);
  next_cycle_ = e.cycle + 1;

  summary_.cycles = next_cycle_;
  summary_.final_coverage = r.coverage;
  summary_.targets_found = found;
  summary_.targets_wrongly_cleared = cleared;
  summary_.false_alarms = false_alarms_;
  summary_.truncated = r.truncated;
  if (r.terminated) summary_.cycles_to_completion = next_cycle_;
  done_ = r.terminated || r.truncated;

  if (observer_ != nullptr) observer_->on_cycle(r, view());
  if (done_) {
    pending_ = des::EventId{};
    return;
  }
  pending_ = kernel_.schedule_at(stage_time(e.cycle, t_decide_), ev_decide_, Decide{{e.cycle}});
}

void SearchMission::operator()(const Decide& e) {
  policy_->choose(view(), actions_);
  for (std::size_t i = 0; i < uavs_.size(); ++i) {
    if (!masks_[i].allows(actions_[i])) {
      throw std::logic_error(
          fmt::format("mission: policy chose action {} for UAV {}, which its "
                      "mask {:#x} forbids",
                      actions_[i], i, masks_[i].bits));
    }
    uavs_[i] = apply_action(uavs_[i], actions_[i]);
  }
  update_masks();
  pending_ =
      kernel_.schedule_at(stage_time(e.cycle + 1, t_sense_), ev_sense_, Sense{{e.cycle + 1}});
}

}  // namespace cosearch::mission
