#pragma once

// How much of a run the trace records. It lives in des, beside the trace-sink interface, so
// that the scenario reader (scenarios/config) can name a level without depending on the
// results store that honours it (analysis).

#include <optional>
#include <string_view>

namespace cosearch::des {

/// How much of a run is stored. Each level includes the ones before it:
/// kSummary: runs, run_params, episodes, train_episodes;
/// kCycles (the default): + cycles, uav_cycles, targets, tpm (initial and final maps);
/// kFull: + slots, jammer_slots, events, event_types.
enum class TraceLevel { kSummary = 0, kCycles = 1, kFull = 2 };

/// "summary", "cycles" or "full".
std::string_view trace_level_name(TraceLevel level);
/// The level named `name`, or nullopt when it is none of "summary", "cycles", "full".
std::optional<TraceLevel> trace_level_from_name(std::string_view name);

}  // namespace cosearch::des
