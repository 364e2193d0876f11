#include "scenarios/view/live_feed.h"

#include <thread>

namespace cosearch::scenarios::view {

LiveFeed::LiveFeed(RunMeta meta) : meta_{std::move(meta)} {}

EpisodeData& LiveFeed::episode_for(std::int64_t episode) {
  if (episodes_.empty() || episodes_.back()->episode != episode) {
    auto ep = std::make_shared<EpisodeData>();
    ep->meta = meta_;
    ep->episode = episode;
    ep->has_map_changes = true;
    episodes_.push_back(std::move(ep));
    staging_.clear();
    uav_rows_.clear();
    ++version_;
  }
  return *episodes_.back();
}

CycleFrame& LiveFeed::staged(EpisodeData& ep, std::int64_t cycle) {
  const auto published = static_cast<std::int64_t>(ep.cycles.size());
  const auto i = static_cast<std::size_t>(std::max<std::int64_t>(cycle - published - 1, 0));
  while (staging_.size() <= i) {
    CycleFrame f;
    f.cycle = published + static_cast<std::int64_t>(staging_.size()) + 1;
    f.uavs.resize(static_cast<std::size_t>(meta_.uavs));
    const auto cells = static_cast<std::size_t>(meta_.slots_per_cycle * meta_.uavs);
    if (meta_.trace_level == "full" && cells > 0) {
      f.has_slots = true;
      f.channel.assign(cells, -1);
      f.flags.assign(cells, 0);
      f.jammed.assign(static_cast<std::size_t>(meta_.slots_per_cycle), 0);
    }
    staging_.push_back(std::move(f));
    uav_rows_.push_back(0);
  }
  return staging_[i];
}

void LiveFeed::publish_ready(EpisodeData& ep) {
  bool any = false;
  while (!staging_.empty() && uav_rows_.front() >= meta_.uavs) {
    ep.cycles.push_back(std::move(staging_.front()));
    staging_.erase(staging_.begin());
    uav_rows_.erase(uav_rows_.begin());
    any = true;
  }
  if (any) ++version_;
}

void LiveFeed::notify() {
  if (notify_) notify_();
}

void LiveFeed::on_episode(const analysis::EpisodeRow& row) {
  {
    auto l = lock();
    EpisodeData& ep = episode_for(row.episode);
    ep.initial_coverage = row.initial_coverage;
    ep.complete = true;
    ++version_;
  }
  notify();
}

void LiveFeed::on_cycle(const analysis::CycleRow& row) {
  auto l = lock();
  EpisodeData& ep = episode_for(row.episode);
  CycleFrame& f = staged(ep, row.cycle);
  f.coverage = row.coverage;
  f.time_s = row.time_s;
}

void LiveFeed::on_uav_cycle(const analysis::UavCycleRow& row) {
  bool published = false;
  {
    auto l = lock();
    EpisodeData& ep = episode_for(row.episode);
    if (row.cycle <= static_cast<std::int64_t>(ep.cycles.size())) return;
    CycleFrame& f = staged(ep, row.cycle);
    if (row.uav < 0 || row.uav >= meta_.uavs) return;
    UavAt& u = f.uavs[static_cast<std::size_t>(row.uav)];
    u = UavAt{row.x, row.y, row.mu, row.heading};
    f.uploads_ok += row.mu ? 1 : 0;
    f.uploaded_bits += row.data_bits;
    const auto i = static_cast<std::size_t>(row.cycle - static_cast<std::int64_t>(ep.cycles.size()) - 1);
    ++uav_rows_[i];
    const std::size_t before = ep.cycles.size();
    publish_ready(ep);
    published = ep.cycles.size() != before;
  }
  if (published) {
    notify();
    if (pace_.count() > 0) std::this_thread::sleep_for(pace_);
  }
}

void LiveFeed::on_target(const analysis::TargetRow& row) {
  auto l = lock();
  EpisodeData& ep = episode_for(row.episode);
  ep.targets.push_back({row.x, row.y, row.found ? (*row.found ? 1 : 0) : -1});
}

void LiveFeed::on_tpm_cell(const analysis::TpmCellRow& row) {
  if (row.stage != analysis::TpmStage::kInitial) return;
  bool first = false;
  {
    auto l = lock();
    EpisodeData& ep = episode_for(row.episode);
    if (row.x < 0 || row.x >= meta_.nx || row.y < 0 || row.y >= meta_.ny) return;
    if (ep.initial_p.empty()) {
      ep.initial_p.assign(static_cast<std::size_t>(meta_.nx * meta_.ny), 0.0);
      first = true;
    }
    ep.initial_p[static_cast<std::size_t>(row.y * meta_.nx + row.x)] = row.p;
    ++version_;
  }
  if (first) notify();
}

void LiveFeed::on_tpm_change(const analysis::TpmChangeRow& row) {
  auto l = lock();
  EpisodeData& ep = episode_for(row.episode);
  if (row.cycle <= static_cast<std::int64_t>(ep.cycles.size())) return;
  staged(ep, row.cycle).changes.push_back(MapChange{row.x, row.y, row.p});
}

void LiveFeed::on_slot(const analysis::SlotRow& row) {
  auto l = lock();
  EpisodeData& ep = episode_for(row.episode);
  if (row.cycle <= static_cast<std::int64_t>(ep.cycles.size())) return;
  CycleFrame& f = staged(ep, row.cycle);
  if (!f.has_slots || row.slot < 0 || row.slot >= meta_.slots_per_cycle || row.uav < 0 ||
      row.uav >= meta_.uavs) {
    return;
  }
  const auto k = static_cast<std::size_t>(row.slot * meta_.uavs + row.uav);
  f.channel[k] = static_cast<std::int16_t>(row.channel);
  f.flags[k] = static_cast<std::uint8_t>((row.jammed ? 1 : 0) | (row.collided ? 2 : 0));
}

void LiveFeed::on_jammer_slot(const analysis::JammerSlotRow& row) {
  auto l = lock();
  EpisodeData& ep = episode_for(row.episode);
  if (row.cycle <= static_cast<std::int64_t>(ep.cycles.size())) return;
  CycleFrame& f = staged(ep, row.cycle);
  if (!f.has_slots || row.slot < 0 || row.slot >= meta_.slots_per_cycle || row.channel < 0 ||
      row.channel >= 64) {
    return;
  }
  f.jammed[static_cast<std::size_t>(row.slot)] |= std::uint64_t{1} << row.channel;
}

void LiveFeed::finish(std::int64_t run_id) {
  {
    auto l = lock();
    finished_ = true;
    for (auto& ep : episodes_) {
      ep->meta.run_id = run_id;
      ep->meta.status = run_id >= 0 ? "done" : "failed";
    }
    ++version_;
  }
  notify();
}

}  // namespace cosearch::scenarios::view
