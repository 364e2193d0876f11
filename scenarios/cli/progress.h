#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace cosearch::scenarios {

/// Progress of a long job on stderr: a live bar redrawn in place on a terminal, otherwise one
/// plain line every `interval` seconds (and at the end), with done/total, rate and ETA.
class Progress {
 public:
  /// `label` names the job ("train spectrum"); `unit` the counted items ("episodes").
  Progress(std::string label, std::uint64_t total, std::string unit, double interval_s = 5.0);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Sets the count done and an optional status text ("reward 0.82, genie 0.97").
  void update(std::uint64_t done, const std::string& status = {});
  /// Prints the final line (called by the destructor if not called before).
  void finish(const std::string& status = {});
  /// Silences all output (for --quiet, or tests).
  void set_enabled(bool on) { enabled_ = on; }

  /// Formats seconds as "1h02m", "3m05s" or "12.3s".
  static std::string format_duration(double seconds);

 private:
  void draw(bool final);

  std::string label_, unit_, status_;
  std::uint64_t total_, done_ = 0;
  double interval_s_;
  bool tty_, enabled_ = true, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace cosearch::scenarios
