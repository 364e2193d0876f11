#include "des/time.h"

#include <cmath>

namespace cosearch::des {

Time Time::from_seconds(double s) { return Time{static_cast<std::int64_t>(std::llround(s * 1e9))}; }

}  // namespace cosearch::des
