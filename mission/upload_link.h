#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "des/time.h"
#include "mission/grid.h"

namespace cosearch::mission {

/// The upload window T2 as the mission sees it (MODEL §2, §3 upload success): the mission
/// calls begin_upload at the start of T2 and reads mu() at T3. The assembly implements it with
/// the radio's N_c spectrum slots on the same kernel: begin_upload schedules its own slot
/// events from `start` on, and mu() must be final by the fuse offset. mission never sees radio.
class UploadLink {
 public:
  virtual ~UploadLink() = default;
  /// T2 of search cycle `cycle` starts now (= `start`), the UAVs at `uavs` (their sensing
  /// positions). The span is valid until the mission's next decision.
  virtual void begin_upload(std::uint64_t cycle, std::span<const UavState> uavs,
                            des::Time start) = 0;
  /// mu_i of the last window, one per UAV: 1 when UAV i's upload succeeded (paper Eq. 26).
  virtual std::span<const std::uint8_t> mu() const = 0;
};

/// "Perfect spectrum collaboration": every upload succeeds (mu_i = 1 for all i).
class PerfectUploadLink final : public UploadLink {
 public:
  void begin_upload(std::uint64_t cycle, std::span<const UavState> uavs, des::Time start) override;
  std::span<const std::uint8_t> mu() const override { return mu_; }

 private:
  std::vector<std::uint8_t> mu_;
};

/// A fixed, scripted outcome: mu_i = script[cycle % script.size()][i]. For tests and for
/// studying fusion under chosen losses.
class ScriptedUploadLink final : public UploadLink {
 public:
  explicit ScriptedUploadLink(std::vector<std::vector<std::uint8_t>> script)
      : script_{std::move(script)} {}
  void begin_upload(std::uint64_t cycle, std::span<const UavState> uavs, des::Time start) override;
  std::span<const std::uint8_t> mu() const override { return mu_; }

 private:
  std::vector<std::vector<std::uint8_t>> script_;
  std::vector<std::uint8_t> mu_;
};

}  // namespace cosearch::mission
