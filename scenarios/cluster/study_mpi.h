#pragma once

#include <optional>

#include "scenarios/study/runner.h"
#include "scenarios/study/study_file.h"

namespace cosearch::scenarios::cluster {

/// study::run_plan() over the ranks of an MPI job: rank 0 alone opens the study database and
/// hands out the cells not yet recorded (longest expected first, an evaluation once the cells
/// whose checkpoints it plays are recorded); a rank runs a cell as run_plan() does (a child
/// process and its part), into a one-cell study database whose bytes it sends to rank 0, which
/// merges them with the cell's study_cells row in one transaction. Checkpoints are files in
/// the study's work folder, which every rank must see (one machine, or a shared file system).
/// Returns the summary on rank 0 and nothing on the other ranks.
std::optional<study::RunSummary> run_study(const study::Plan& plan,
                                           const study::RunOptions& options);

}  // namespace cosearch::scenarios::cluster
