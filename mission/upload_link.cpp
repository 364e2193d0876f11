#include "mission/upload_link.h"

namespace cosearch::mission {

void PerfectUploadLink::begin_upload(std::uint64_t /*cycle*/, std::span<const UavState> uavs,
                                     des::Time /*start*/) {
  if (mu_.size() != uavs.size()) mu_.assign(uavs.size(), 1);  // once per team size
}

void ScriptedUploadLink::begin_upload(std::uint64_t cycle, std::span<const UavState> uavs,
                                      des::Time /*start*/) {
  if (mu_.size() != uavs.size()) mu_.assign(uavs.size(), 1);
  if (script_.empty()) return;
  const auto& row = script_[cycle % script_.size()];
  for (std::size_t i = 0; i < mu_.size(); ++i) mu_[i] = i < row.size() ? row[i] : 1;
}

}  // namespace cosearch::mission
