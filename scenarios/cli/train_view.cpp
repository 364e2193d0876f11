#include "scenarios/cli/train_view.h"

#include <filesystem>
#include <system_error>

#include <fmt/format.h>

#include "analysis/run_writer.h"
#include "scenarios/cli/cli.h"
#include "scenarios/world/world.h"

namespace cosearch::scenarios {
namespace {

// The checkpoint as a policy value: the naming rule reads a value with '/' or ending in
// ".ckpt" as a file (docs/RELIABILITY.md), so a bare file name gets "./".
std::string as_policy_path(const std::string& path) {
  if (path.find('/') != std::string::npos || path.ends_with(".ckpt")) return path;
  return "./" + path;
}

// The view's scenario: the training one, stored at the level the page needs (the map and
// trails for search; the channel waterfall too for spectrum).
Scenario view_scenario(const Scenario& s, const std::string& task) {
  Scenario v = s;
  v.run.trace = task == "spectrum" ? des::TraceLevel::kFull : des::TraceLevel::kCycles;
  return v;
}

}  // namespace

TrainView::TrainView(const Scenario& scenario, const std::string& task, std::string checkpoint,
                     view::ViewOptions options)
    : scenario_{view_scenario(scenario, task)}, checkpoint_{std::move(checkpoint)} {
  // Search: the checkpoint with perfect spectrum, as the search task trains; spectrum: the
  // checkpoint with the scenario's search policy.
  const std::string policy = as_policy_path(checkpoint_);
  spectrum_ = task == "spectrum" ? policy : "perfect";
  search_ = task == "spectrum" ? scenario_.run.search : policy;
  analysis::RunInfo info = make_run_info(scenario_, "run", spectrum_, search_);
  info.episodes = 0;  // one per checkpoint, as training goes
  feed_ = std::make_unique<view::LiveFeed>(live_run_meta(info, "train", scenario_.run.seed));
  server_ = std::make_unique<view::ViewServer>(options, "", feed_.get());
  feed_->set_notify([v = server_.get()] { v->wake_live(); });
  server_->start_background();
  url_ = server_->url();
}

TrainView::~TrainView() = default;

void TrainView::poll() {
  std::error_code ec;
  const auto size = std::filesystem::file_size(checkpoint_, ec);
  if (ec) return;  // none written yet
  const auto time = std::filesystem::last_write_time(checkpoint_, ec);
  if (ec) return;
  const std::string stamp = fmt::format("{} {}", size, time.time_since_epoch().count());
  if (stamp == stamp_) return;
  stamp_ = stamp;
  play();
}

void TrainView::play() {
  // A fresh world per checkpoint: it loads the file as it is now.
  World world(scenario_, spectrum_, search_);
  analysis::RunWriter writer(make_run_info(scenario_, "run", spectrum_, search_));
  writer.set_observer(feed_.get());
  EpisodeStats stats;
  world.run_episode(played_, &writer, stats);
  writer.set_observer(nullptr);
  ++played_;
}

void TrainView::finish(std::int64_t run_id) { feed_->finish(run_id); }

}  // namespace cosearch::scenarios
