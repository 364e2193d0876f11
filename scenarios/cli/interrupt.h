#pragma once

#include <atomic>

namespace cosearch::scenarios {

/// The exit status of a long command stopped by SIGINT or SIGTERM (128 + SIGINT, the shell's
/// convention for Ctrl-C; SIGTERM gets the same, so scripts test one value).
inline constexpr int kInterruptedExitCode = 130;

/// While alive, SIGINT and SIGTERM raise a flag instead of ending the process, so that a long
/// command (run, sweep, train) stops at its next check, records its run as `interrupted` and
/// exits with kInterruptedExitCode. The previous handlers come back when the guard is
/// destroyed, whichever way the command leaves. One guard at a time per process (asserted).
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  /// True once a signal arrived or request() was called.
  bool requested() const { return flag().load(); }
  /// The flag itself, for loops that poll it (World::run_episode).
  const std::atomic<bool>& flag() const;
  /// Raises the flag as a signal would (a sweep's first error stops its other jobs).
  void request();
  /// The signal that raised the flag (SIGINT or SIGTERM), 0 when none did.
  int signal_number() const;
};

}  // namespace cosearch::scenarios
