#pragma once

#include <optional>
#include <span>

#include "mission/grid.h"
#include "mission/sensor.h"
#include "mission/tpm.h"

namespace cosearch::mission {

/// Lower bounds on the search cycles needed to resolve every cell of an initial map from given
/// start cells (MODEL §6), so results can be reported as a fraction of what is possible. All
/// assume ideal readings (every reading agrees with the truth: a target needs its detections,
/// an empty cell its misses) and ignore the turn limit; "cycles" count sensing cycles.
struct CompletionBounds {
  /// Readings the unresolved cells need / readings all footprints give per cycle, rounded up.
  int look_count = 0;
  /// Looks the target cells need / (UAVs x most target cells one footprint can hold): every
  /// target centre needs its confirming looks (3 from the prior p = 0.159), at most one per
  /// footprint per cycle at the default separation; 45 / 3 = 15 cycles for the paper.
  int confirmation = 0;
  /// The latest cell: earliest cycle any UAV can see it + ceil(looks / UAVs).
  int reach = 0;
  /// The minimum-makespan team tour over the unresolved targets (dynamic programming over
  /// subsets, exact for its model): each target is watched by one UAV for the cycles its
  /// looks need, one target per UAV per cycle, flights at one cell per cycle between
  /// footprints (Chebyshev). Empty when there are more than 16 such targets.
  std::optional<int> tour;

  /// The largest of the bounds.
  int best() const;
};

/// The bounds for `initial` with ground truth `truth` and the team at `starts`.
CompletionBounds completion_bounds(const Tpm& initial, const TargetLayout& truth,
                                   std::span<const Cell> starts, const Footprint& footprint,
                                   const TpmModel& model);

/// Readings cell Q `q` needs to resolve under ideal readings (detections for a target,
/// misses otherwise); 0 when it is already resolved.
int looks_needed(double q, bool target, const TpmModel& model);

}  // namespace cosearch::mission
