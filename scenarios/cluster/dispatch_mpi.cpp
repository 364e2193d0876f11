// run() on Boost.MPI: rank 0 hands out cells and records results, the other ranks run them.
// Only each process's main thread calls MPI (MPI_THREAD_FUNNELED); cells run on threads of
// their own. docs/CLUSTER.md describes the protocol and what happens when a rank dies.
#include "scenarios/cluster/dispatch.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <future>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

#include <unistd.h>

#include <boost/mpi/communicator.hpp>
#include <boost/mpi/environment.hpp>
#include <boost/serialization/string.hpp>
#include <boost/serialization/vector.hpp>
#include <fmt/format.h>

namespace boost::serialization {

template <class Archive>
void serialize(Archive& ar, cosearch::scenarios::cluster::CellResult& r, unsigned /*version*/) {
  ar & r.status;
  ar & r.message;
  ar & r.figures;
  ar & r.bytes;
}

}  // namespace boost::serialization

namespace cosearch::scenarios::cluster {
namespace {

namespace mpi = boost::mpi;
using Clock = std::chrono::steady_clock;

// Message tags. Worker -> 0: kHello (once), kBeat (each second), kResult. 0 -> worker: kCell,
// kStop (the last message a worker receives).
enum Tag : int { kHello = 1, kCell = 2, kStop = 3, kBeat = 4, kResult = 5 };

struct Hello {
  long pid = 0;
  std::string host;
  int jobs = 1;
  template <class Archive>
  void serialize(Archive& ar, unsigned /*version*/) {
    ar & pid;
    ar & host;
    ar & jobs;
  }
};

struct Finished {
  std::size_t cell = 0;
  CellResult result;
  template <class Archive>
  void serialize(Archive& ar, unsigned /*version*/) {
    ar & cell;
    ar & result;
  }
};

std::string host_name() {
  char buf[256] = {};
  ::gethostname(buf, sizeof buf - 1);
  return buf;
}

double env_double(const char* name, double fallback) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return fallback;
  try {
    return std::stod(v);
  } catch (const std::exception&) {
    return fallback;
  }
}

CellResult run_guarded(const Grid& g, std::size_t cell) {
  try {
    return g.run(cell);
  } catch (const std::exception& e) {
    CellResult r;
    r.status = 1;
    r.message = e.what();
    return r;
  }
}

// Cells running on threads of this process; finished ones are collected by the main thread.
class LocalSlots {
 public:
  explicit LocalSlots(const Grid& g) : grid_(g) {}
  void start(std::size_t cell) {
    running_.emplace(cell, std::async(std::launch::async, [this, cell] {
                       return run_guarded(grid_, cell);
                     }));
  }
  std::size_t busy() const { return running_.size(); }
  std::vector<Finished> collect() {
    std::vector<Finished> out;
    for (auto it = running_.begin(); it != running_.end();) {
      if (it->second.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
        out.push_back(Finished{it->first, it->second.get()});
        it = running_.erase(it);
      } else {
        ++it;
      }
    }
    return out;
  }

 private:
  const Grid& grid_;
  std::map<std::size_t, std::future<CellResult>> running_;
};

Outcome run_worker(const Grid& g, mpi::communicator& world) {
  world.send(0, kHello, Hello{static_cast<long>(::getpid()), host_name(), std::max(1, g.jobs)});
  LocalSlots slots(g);
  bool stop = false;
  int lost_ranks = 0;
  auto last_beat = Clock::now();
  for (;;) {
    bool idle = true;
    while (const auto st = world.iprobe(0, mpi::any_tag)) {
      idle = false;
      if (st->tag() == kCell) {
        std::size_t cell = 0;
        world.recv(0, kCell, cell);
        slots.start(cell);
      } else if (st->tag() == kStop) {
        int lost = 0;
        world.recv(0, kStop, lost);
        stop = true;
        lost_ranks = lost;
      } else {
        world.recv(0, st->tag());
      }
    }
    for (Finished& f : slots.collect()) {
      idle = false;
      world.send(0, kResult, f);
    }
    if (stop && slots.busy() == 0) break;
    if (Clock::now() - last_beat > std::chrono::seconds(1)) {
      world.send(0, kBeat);
      last_beat = Clock::now();
    }
    if (idle) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  Outcome o;
  o.root = false;
  o.ranks = world.size();
  o.lost_ranks = lost_ranks;
  return o;
}

enum class State : std::uint8_t { kSkip, kPending, kRunning, kDone, kFailed, kBlocked };

struct Rank {
  bool hello = false, alive = true, stopped = false;
  long pid = 0;
  std::string host;
  int slots = 0;
  std::vector<std::size_t> cells;  // in its hands
  Clock::time_point heard = Clock::now();
};

Outcome run_root(const Grid& g, mpi::communicator& world) {
  const std::size_t n = g.cost_s.size();
  const double timeout_s = env_double("COSEARCH_MPI_TIMEOUT_S", 60);
  const int root_jobs = static_cast<int>(env_double("COSEARCH_MPI_ROOT_JOBS", g.jobs));
  const std::string me = host_name();
  std::vector<State> state(n, State::kPending);
  std::vector<int> lost(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!g.todo.empty() && g.todo[i] == 0) state[i] = State::kSkip;
    if (!g.done_before.empty() && g.done_before[i] != 0) state[i] = State::kDone;
  }
  std::vector<Rank> ranks(static_cast<std::size_t>(world.size()));
  Outcome o;
  o.ranks = world.size();
  LocalSlots local(g);
  std::map<std::size_t, CellResult> held;  // in_order: results waiting for earlier cells
  std::size_t next_take = 0;

  const auto ready = [&](std::size_t i) {
    if (state[i] != State::kPending) return false;
    if (g.deps.empty()) return true;
    for (std::size_t d : g.deps[i]) {
      if (state[d] != State::kDone) return false;
    }
    return true;
  };
  // Longest expected first; equal costs in cell order.
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return g.cost_s[a] > g.cost_s[b]; });
  const auto next_ready = [&]() -> std::optional<std::size_t> {
    for (std::size_t i : order) {
      if (ready(i)) return i;
    }
    return std::nullopt;
  };
  const auto fail = [&](std::size_t cell, const std::string& why) {
    state[cell] = State::kFailed;
    ++o.failed;
    if (g.on_failed) g.on_failed(cell, why);
  };
  const auto record = [&](std::size_t cell, CellResult& r) {
    if (r.status != 0) {
      fail(cell, r.message);
      return;
    }
    bool ok = false;
    try {
      ok = g.take(cell, r);
    } catch (const std::exception& e) {
      fail(cell, e.what());
      return;
    }
    if (ok) {
      state[cell] = State::kDone;
      ++o.done;
    } else {
      fail(cell, "recording its results failed");
    }
  };
  // in_order: record every held result whose predecessors are all finished.
  const auto drain = [&] {
    while (next_take < n) {
      const State s = state[next_take];
      if (s == State::kSkip || s == State::kFailed || s == State::kBlocked || s == State::kDone) {
        ++next_take;
        continue;
      }
      auto it = held.find(next_take);
      if (it == held.end()) return;
      record(next_take, it->second);
      held.erase(it);
      ++next_take;
    }
  };
  const auto arrived = [&](Finished& f) {
    if (g.in_order && f.result.status == 0) {
      held.emplace(f.cell, std::move(f.result));
      state[f.cell] = State::kRunning;  // finished, waiting for its turn
      drain();
    } else {
      record(f.cell, f.result);
      if (g.in_order) drain();
    }
  };
  const auto lose_rank = [&](std::size_t r, const std::string& how) {
    Rank& k = ranks[r];
    k.alive = false;
    ++o.lost_ranks;
    std::string what;
    for (std::size_t c : k.cells) {
      if (++lost[c] < 2) {
        state[c] = State::kPending;
        ++o.rerun;
        what += fmt::format(" cell {} handed out again;", c);
      } else {
        fail(c, fmt::format("lost twice: rank {} died running it", r));
        what += fmt::format(" cell {} lost twice, failed;", c);
      }
    }
    k.cells.clear();
    fmt::print(stderr, "\ncluster: rank {} (pid {} on {}) {};{}\n", r, k.pid, k.host, how,
               what.empty() ? " it held no cell" : what);
    if (g.in_order) drain();
  };

  // A worker has one unsent stop at most; idle workers with nothing left to run get it.
  const auto all_finished = [&] {
    for (std::size_t i = 0; i < n; ++i) {
      if (state[i] == State::kPending || state[i] == State::kRunning) return false;
    }
    return held.empty();
  };
  auto last_check = Clock::now();
  std::vector<Finished> inbox;
  for (;;) {
    bool busy = false;
    // Messages. Results are recorded after the next cells are handed out, so that no rank
    // waits for this one's writing.
    while (const auto st = world.iprobe(mpi::any_source, mpi::any_tag)) {
      busy = true;
      const auto src = static_cast<std::size_t>(st->source());
      Rank& k = ranks[src];
      k.heard = Clock::now();
      if (st->tag() == kHello) {
        Hello h;
        world.recv(st->source(), kHello, h);
        k.hello = true;
        k.pid = h.pid;
        k.host = h.host;
        k.slots = h.jobs;
      } else if (st->tag() == kResult) {
        Finished f;
        world.recv(st->source(), kResult, f);
        if (!k.alive) continue;  // declared dead: its cells went elsewhere
        k.cells.erase(std::remove(k.cells.begin(), k.cells.end(), f.cell), k.cells.end());
        inbox.push_back(std::move(f));
      } else {
        world.recv(st->source(), st->tag());
      }
    }
    for (Finished& f : local.collect()) {
      busy = true;
      inbox.push_back(std::move(f));
    }
    // Liveness: a PID gone on this host, or silence past the timeout anywhere.
    const auto now = Clock::now();
    if (now - last_check > std::chrono::milliseconds(200)) {
      last_check = now;
      for (std::size_t r = 1; r < ranks.size(); ++r) {
        Rank& k = ranks[r];
        if (!k.alive || k.stopped) continue;
        if (k.hello && k.host == me && ::kill(static_cast<pid_t>(k.pid), 0) != 0 &&
            errno == ESRCH) {
          lose_rank(r, "died");
        } else if (std::chrono::duration<double>(now - k.heard).count() > timeout_s) {
          lose_rank(r, fmt::format("sent nothing for {:.0f} s (COSEARCH_MPI_TIMEOUT_S)",
                                   timeout_s));
        }
      }
    }
    const bool stopping = g.stop && g.stop();
    if (stopping) o.stopped = true;
    // Hand out cells: the workers first, then this rank's own slots.
    if (!stopping) {
      for (std::size_t r = 1; r < ranks.size(); ++r) {
        Rank& k = ranks[r];
        while (k.hello && k.alive && !k.stopped &&
               static_cast<int>(k.cells.size()) < k.slots) {
          const auto c = next_ready();
          if (!c) break;
          world.send(static_cast<int>(r), kCell, *c);
          state[*c] = State::kRunning;
          k.cells.push_back(*c);
          busy = true;
        }
      }
      while (static_cast<int>(local.busy()) < root_jobs) {
        const auto c = next_ready();
        if (!c) break;
        state[*c] = State::kRunning;
        local.start(*c);
        busy = true;
      }
    }
    for (Finished& f : inbox) arrived(f);
    inbox.clear();
    // Cells waiting for a failed cell will never start.
    if (!g.deps.empty()) {
      for (std::size_t i = 0; i < n; ++i) {
        if (state[i] != State::kPending) continue;
        for (std::size_t d : g.deps[i]) {
          if (state[d] == State::kFailed || state[d] == State::kBlocked) {
            state[i] = State::kBlocked;
            ++o.blocked;
            break;
          }
        }
      }
    }
    // Finished (or stopped with nothing in hand): every worker gets its stop.
    bool nothing_in_hand = local.busy() == 0;
    for (std::size_t r = 1; r < ranks.size(); ++r) {
      if (ranks[r].alive && !ranks[r].cells.empty()) nothing_in_hand = false;
    }
    const bool done = all_finished() || (stopping && nothing_in_hand);
    if (done) {
      for (std::size_t r = 1; r < ranks.size(); ++r) {
        Rank& k = ranks[r];
        if (k.hello && k.alive && !k.stopped) {
          world.send(static_cast<int>(r), kStop, o.lost_ranks);
          k.stopped = true;
        }
      }
    }
    if (done) {
      bool waiting = false;  // ranks that have not said hello yet still need their stop
      for (std::size_t r = 1; r < ranks.size(); ++r) {
        if (ranks[r].alive && !ranks[r].stopped) waiting = true;
      }
      if (!waiting) break;
    }
    if (!busy) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (state[i] == State::kPending) ++o.not_started;
  }
  return o;
}

}  // namespace

bool available() { return true; }

Outcome run(const Grid& g) {
  // Rank 0 records results while its own cells run on other threads: only the main thread
  // calls MPI. No MPI_Abort on an exception: the command reports it.
  auto* env = new mpi::environment(mpi::threading::funneled, /*abort_on_exception=*/false);
  mpi::communicator world;
  // A peer's failure shows as an error code (an exception here), not an abort of the job.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  const Outcome o = world.rank() != 0 ? run_worker(g, world) : run_root(g, world);
  // After a rank's death Open MPI 4.1's MPI_Finalize can wait forever for it (seen here):
  // then every rank, told by rank 0's stop, leaves MPI unfinalized (mpirun then reports the
  // job as ended improperly; every result is already committed). Otherwise finalize.
  if (o.lost_ranks == 0) delete env;
  return o;
}

}  // namespace cosearch::scenarios::cluster
