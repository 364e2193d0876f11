#pragma once

#include <string>

#include "learning/trainer.h"

/// The `--json` lines of the CLI that are not result tables (those go through
/// analysis::format_result). Every one is written by analysis::JsonWriter, so it parses with
/// any JSON reader: NaN and infinities print as null.
namespace cosearch::scenarios {

/// One line (ending in a newline) for a training episode of `task` ("spectrum" or "search"):
/// episode, reward, steps, wall_s, the task's figures, and under "learner" the latest update's
/// figures ({} before the first update; PPO's losses when `ppo`, else QMIX/IQL's TD loss and
/// epsilon). A figure that is undefined (a diverged loss is NaN) is null.
std::string train_episode_json(const std::string& task, const learning::EpisodeReport& r, bool ppo);

}  // namespace cosearch::scenarios
