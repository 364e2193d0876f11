#include "scenarios/cli/progress.h"

#include <unistd.h>

#include <cstdio>

#include <fmt/format.h>

namespace cosearch::scenarios {

Progress::Progress(std::string label, std::uint64_t total, std::string unit, double interval_s)
    : label_{std::move(label)},
      unit_{std::move(unit)},
      total_{total},
      interval_s_{interval_s},
      tty_{isatty(STDERR_FILENO) == 1},
      start_{std::chrono::steady_clock::now()},
      last_draw_{start_} {}

Progress::~Progress() {
  if (!finished_) finish();
}

std::string Progress::format_duration(double s) {
  if (!(s >= 0) || s > 1e7) return "--";
  if (s < 60) return fmt::format("{:.1f}s", s);
  const auto t = static_cast<long>(s + 0.5);
  if (t < 3600) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}h{:02}m", t / 3600, (t % 3600) / 60);
}

void Progress::update(std::uint64_t done, const std::string& status) {
  done_ = done;
  if (!status.empty()) status_ = status;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_draw_).count();
  // A terminal gets up to 10 redraws a second; a log file one line per interval.
  if (since >= (tty_ ? 0.1 : interval_s_)) {
    last_draw_ = now;
    draw(false);
  }
}

void Progress::finish(const std::string& status) {
  if (finished_) return;
  finished_ = true;
  if (!status.empty()) status_ = status;
  draw(true);
}

void Progress::draw(bool final) {
  if (!enabled_) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done_) / elapsed : 0.0;
  const double eta = rate > 0 && total_ > done_ ? static_cast<double>(total_ - done_) / rate : 0;
  const double frac = total_ > 0 ? static_cast<double>(done_) / static_cast<double>(total_) : 1;
  std::string line;
  if (tty_) {
    constexpr int kWidth = 24;
    const int filled = static_cast<int>(frac * kWidth + 0.5);
    line = fmt::format("\r{} [{:#<{}}{:-<{}}] {}/{} {} {:.1f}/s ", label_, "", filled, "",
                       kWidth - filled, done_, total_, unit_, rate);
  } else {
    line = fmt::format("{}: {}/{} {} ({:.0f}%), {:.1f}/s, ", label_, done_, total_, unit_,
                       100 * frac, rate);
  }
  line += final ? fmt::format("done in {}", format_duration(elapsed))
                : fmt::format("ETA {}", format_duration(eta));
  if (!status_.empty()) line += "  " + status_;
  if (tty_) line += "\x1b[K";  // clear the rest of the terminal line
  if (!tty_ || final) line += "\n";
  std::fputs(line.c_str(), stderr);
  std::fflush(stderr);
}

}  // namespace cosearch::scenarios
