#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "scenarios/config/scenario.h"
#include "scenarios/view/live_feed.h"
#include "scenarios/view/view_server.h"

namespace cosearch::scenarios {

/// `cosearch train ... --view P`: each time the trainer writes its checkpoint, one greedy
/// episode of that checkpoint is played in the co-simulation and shown live in the browser
/// (docs/VIEW.md). Episode k of the view is `cosearch run SCENARIO --search CKPT` (or
/// `--spectrum CKPT`) episode k of the scenario's run.seed, with the checkpoint as it was
/// then; nothing of it is stored, and training is unchanged (its own streams and episodes).
class TrainView {
 public:
  /// `task` is "spectrum" or "search"; `checkpoint` the file the trainer writes.
  TrainView(const Scenario& scenario, const std::string& task, std::string checkpoint,
            view::ViewOptions options);
  ~TrainView();

  /// Plays one episode if the checkpoint changed since the last one (called on the
  /// trainer's thread, between episodes).
  void poll();
  /// The training run was stored as `run_id` (< 0: failed or interrupted).
  void finish(std::int64_t run_id);
  const std::string& url() const { return url_; }
  std::int64_t played() const { return played_; }

 private:
  void play();

  Scenario scenario_;
  std::string checkpoint_;
  std::string spectrum_, search_;  ///< the policies each play uses (one is the checkpoint)
  std::unique_ptr<view::LiveFeed> feed_;
  std::unique_ptr<view::ViewServer> server_;
  std::string url_;
  std::int64_t played_ = 0;
  std::string stamp_;  ///< the checkpoint's size and time when last played
};

}  // namespace cosearch::scenarios
