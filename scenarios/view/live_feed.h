#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "analysis/rows.h"
#include "scenarios/view/episode.h"

namespace cosearch::scenarios::view {

/// A run as it happens: watches the rows a RunWriter keeps (RowObserver) and builds the same
/// EpisodeData a replay reads from the views, so the page sees one format either way. The
/// run's thread adds rows; the view server's thread reads under lock(). Cycle k is published
/// once its UAV rows are in (the writer adds them at the start of cycle k + 1 or at the end).
class LiveFeed final : public analysis::RowObserver {
 public:
  /// `meta` describes the run (sizes, policies, scene); run_id is 0 until the commit.
  explicit LiveFeed(RunMeta meta);

  /// Called (on the run's thread, outside the lock) after each published cycle and episode.
  void set_notify(std::function<void()> notify) { notify_ = std::move(notify); }
  /// Sleeps this long after each published cycle, so a viewer can follow a fast run (wall
  /// time only: the simulation does not change).
  void set_pace(std::chrono::milliseconds pace) { pace_ = pace; }

  void on_episode(const analysis::EpisodeRow& row) override;
  void on_cycle(const analysis::CycleRow& row) override;
  void on_uav_cycle(const analysis::UavCycleRow& row) override;
  void on_target(const analysis::TargetRow& row) override;
  void on_tpm_cell(const analysis::TpmCellRow& row) override;
  void on_tpm_change(const analysis::TpmChangeRow& row) override;
  void on_slot(const analysis::SlotRow& row) override;
  void on_jammer_slot(const analysis::JammerSlotRow& row) override;

  /// Marks the run finished (committed as `run_id`, or failed when run_id < 0).
  void finish(std::int64_t run_id);

  /// The lock under which the episodes may be read.
  std::unique_lock<std::mutex> lock() const { return std::unique_lock(mutex_); }
  /// Episodes so far (the last one may be running); read under lock(). Published cycles
  /// only: episodes()[e]->cycles holds complete frames.
  const std::vector<std::shared_ptr<EpisodeData>>& episodes() const { return episodes_; }
  bool finished() const { return finished_; }
  std::uint64_t version() const { return version_; }

 private:
  EpisodeData& episode_for(std::int64_t episode);
  CycleFrame& staged(EpisodeData& ep, std::int64_t cycle);
  void publish_ready(EpisodeData& ep);
  void notify();

  RunMeta meta_;
  mutable std::mutex mutex_;
  std::vector<std::shared_ptr<EpisodeData>> episodes_;
  std::vector<CycleFrame> staging_;  ///< cycles of the running episode not yet published
  std::vector<std::int64_t> uav_rows_;
  bool finished_ = false;
  std::uint64_t version_ = 0;
  std::function<void()> notify_;
  std::chrono::milliseconds pace_{0};
};

}  // namespace cosearch::scenarios::view
