#include "des/trace_level.h"

namespace cosearch::des {

std::string_view trace_level_name(TraceLevel level) {
  switch (level) {
    case TraceLevel::kSummary:
      return "summary";
    case TraceLevel::kCycles:
      return "cycles";
    case TraceLevel::kFull:
      return "full";
  }
  return "cycles";
}

std::optional<TraceLevel> trace_level_from_name(std::string_view name) {
  if (name == "summary") return TraceLevel::kSummary;
  if (name == "cycles") return TraceLevel::kCycles;
  if (name == "full") return TraceLevel::kFull;
  return std::nullopt;
}

}  // namespace cosearch::des
