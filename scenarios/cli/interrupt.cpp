#include "scenarios/cli/interrupt.h"

#include <signal.h>

#include "core/assert.h"

namespace cosearch::scenarios {
namespace {

// A signal handler may touch only lock-free atomics (and sig_atomic_t).
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
std::atomic<bool> g_active{false};
struct sigaction g_old_int;
struct sigaction g_old_term;

extern "C" void on_interrupt(int sig) {
  int none = 0;
  g_signal.compare_exchange_strong(none, sig);
  g_stop.store(true);
}

static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free);

}  // namespace

InterruptGuard::InterruptGuard() {
  const bool was_active = g_active.exchange(true);
  COSEARCH_ASSERT(!was_active, "one InterruptGuard at a time");
  (void)was_active;
  g_stop.store(false);
  g_signal.store(0);
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // a write() in flight completes rather than failing with EINTR
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
  g_active.store(false);
}

const std::atomic<bool>& InterruptGuard::flag() const { return g_stop; }

void InterruptGuard::request() { g_stop.store(true); }

int InterruptGuard::signal_number() const { return g_signal.load(); }

}  // namespace cosearch::scenarios
