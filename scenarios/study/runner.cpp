#include "scenarios/study/runner.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include "analysis/merge.h"
#include "analysis/sqlite.h"
#include "analysis/store.h"
#include "des/error.h"
#include "des/random.h"

namespace cosearch::scenarios::study {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

enum class State : std::uint8_t { kPending, kRunning, kDone, kFailed, kElsewhere };

// "12.3s", "3m05s", "1h02m" (as the CLI's progress line).
std::string duration(double s) {
  if (s < 60) return fmt::format("{:.1f}s", s);
  const auto t = static_cast<long long>(s + 0.5);
  if (t < 3600) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}h{:02}m", t / 3600, (t % 3600) / 60);
}

std::string part_path(const Plan& plan, const Cell& c) {
  return (fs::path(plan.work_dir) / fmt::format("{:016x}.part.db", des::fnv1a64(c.key))).string();
}

void remove_db(const std::string& path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(path + suffix, ec);
}

/// The last "K/N episodes" a child's progress printed to its log: K / N, or 0.
double child_fraction(const std::string& log) {
  std::ifstream in(log, std::ios::binary | std::ios::ate);
  if (!in) return 0;
  const std::streamoff size = in.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - 4096);
  in.seekg(from);
  std::string tail(static_cast<std::size_t>(size - from), '\0');
  in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  const auto at = tail.rfind(" episodes");
  if (at == std::string::npos) return 0;
  std::size_t b = at;
  while (b > 0 && (std::isdigit(static_cast<unsigned char>(tail[b - 1])) || tail[b - 1] == '/')) --b;
  const std::string frac = tail.substr(b, at - b);
  const auto slash = frac.find('/');
  if (slash == std::string::npos) return 0;
  try {
    const double k = std::stod(frac.substr(0, slash));
    const double n = std::stod(frac.substr(slash + 1));
    return n > 0 ? std::clamp(k / n, 0.0, 1.0) : 0;
  } catch (const std::exception&) {
    return 0;
  }
}

std::string last_lines(const std::string& log, int n) {
  std::ifstream in(log);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  std::string out;
  for (std::size_t i = lines.size() > std::size_t(n) ? lines.size() - std::size_t(n) : 0;
       i < lines.size(); ++i) {
    out += "    " + lines[i] + "\n";
  }
  return out;
}

pid_t launch(const RunOptions& opt, const Cell& c, const std::string& part, const std::string& log) {
  std::vector<std::string> argv_s = {opt.program};
  argv_s.insert(argv_s.end(), c.args.begin(), c.args.end());
  argv_s.push_back("--db");
  argv_s.push_back(part);
  std::vector<char*> argv;
  for (std::string& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(fmt::format("fork failed: {}", std::strerror(errno)));
  if (pid == 0) {
    // A study killed outright takes its cells with it; its own group keeps a terminal's
    // Ctrl-C for the study, which stops the cells itself.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(1);
    ::setpgid(0, 0);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int null = ::open("/dev/null", O_RDONLY);
    if (fd < 0 || null < 0) ::_exit(126);
    ::dup2(null, 0);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

}  // namespace

RunSummary run_plan(const Plan& plan, const RunOptions& opt) {
  const auto t0 = Clock::now();
  fs::create_directories(plan.work_dir);
  analysis::Store store(opt.db);
  std::set<std::string> recorded;
  for (const auto& row : store.query("SELECT cell FROM study_cells").rows) {
    recorded.insert(std::get<std::string>(row.at(0)));
  }
  const std::size_t n = plan.cells.size();
  std::vector<State> state(n, State::kPending);
  RunSummary sum;
  sum.cells = static_cast<int>(n);
  double total_cost = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (recorded.count(plan.cells[i].key) != 0 ||
        (!opt.assume_done.empty() && opt.assume_done[i] != 0)) {
      state[i] = State::kDone;
      ++sum.skipped;
    } else if (!opt.include.empty() && opt.include[i] == 0) {
      state[i] = State::kElsewhere;
    } else {
      total_cost += plan.cells[i].cost_s;
    }
  }
  struct Running {
    std::size_t cell;
    Clock::time_point start;
    std::string part, log;
    bool signalled = false;
  };
  std::map<pid_t, Running> running;
  double done_cost = 0;
  const bool tty = ::isatty(2) != 0;
  auto last_draw = Clock::now() - std::chrono::hours(1);
  const auto draw = [&](bool force) {
    if (opt.quiet) return;
    const auto now = Clock::now();
    const double since = std::chrono::duration<double>(now - last_draw).count();
    if (!force && since < (tty ? 0.5 : 5.0)) return;
    last_draw = now;
    double work = done_cost;
    std::string names;
    for (const auto& [pid, r] : running) {
      const double f = child_fraction(r.log);
      work += f * plan.cells[r.cell].cost_s;
      if (names.size() < 120) {
        names += fmt::format("{}{} {:.0f}%", names.empty() ? "" : ", ", plan.cells[r.cell].label,
                             100 * f);
      }
    }
    const double elapsed = std::chrono::duration<double>(now - t0).count();
    const double frac = total_cost > 0 ? std::clamp(work / total_cost, 0.0, 1.0) : 1.0;
    const std::string eta = frac > 0.005 ? duration(elapsed * (1 - frac) / frac)
                                         : std::string("?");
    const int finished = sum.skipped + sum.ran;
    std::string line = fmt::format("study: {}/{} cells, {} running{}{}{}, {:.0f}% of the work, {} "
                                   "elapsed, ETA {}",
                                   finished, n, running.size(), names.empty() ? "" : " (", names,
                                   names.empty() ? "" : ")", 100 * frac,
                                   duration(elapsed), eta);
    if (tty) {
      if (line.size() > 160) line = line.substr(0, 157) + "...";
      fmt::print(stderr, "\r\033[K{}", line);
    } else {
      fmt::print(stderr, "{}\n", line);
    }
    std::fflush(stderr);
  };

  const auto ready = [&](std::size_t i) {
    if (state[i] != State::kPending) return false;
    for (std::size_t d : plan.cells[i].deps) {
      if (state[d] != State::kDone) return false;
    }
    return true;
  };
  const auto blocked = [&](std::size_t i) {
    for (std::size_t d : plan.cells[i].deps) {
      if (state[d] == State::kFailed) return true;
    }
    return false;
  };
  const auto finish_cell = [&](pid_t pid, int status, double cpu_s) {
    Running r = running.at(pid);
    running.erase(pid);
    const Cell& c = plan.cells[r.cell];
    const double wall = std::chrono::duration<double>(Clock::now() - r.start).count();
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (ok && !(opt.stop && opt.stop->load())) {
      try {
        analysis::merge_database(store, r.part, [&](analysis::Connection& conn,
                                                    const analysis::MergeResult& m) {
          if (m.run_ids.size() != 1) {
            throw std::runtime_error(fmt::format("cell {} stored {} runs, expected 1", c.label,
                                                 m.run_ids.size()));
          }
          std::string command = "cosearch";
          for (const std::string& a : c.args) command += " " + a;
          analysis::Statement& st = conn.cached(
              "INSERT INTO study_cells(cell, study, kind, section, task, algo, seed, params, "
              "spectrum, search, spectrum_learned, search_learned, train_seed, run_id, wall_s, "
              "cpu_s, finished_at, command) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
              "?, ?)");
          const bool train = c.kind == CellKind::kTrain;
          st.bind_text(1, c.key);
          st.bind_text(2, plan.path);
          st.bind_text(3, train ? "train" : "eval");
          st.bind_text(4, c.section);
          st.bind_text_or_null(5, c.task);
          st.bind_text_or_null(6, c.algo);
          st.bind_int(7, c.seed);
          st.bind_text(8, c.params);
          st.bind_text_or_null(9, c.spectrum);
          st.bind_text_or_null(10, c.search);
          if (train) {
            st.bind_null(11);
            st.bind_null(12);
            st.bind_null(13);
          } else {
            st.bind_int(11, c.spectrum_learned ? 1 : 0);
            st.bind_int(12, c.search_learned ? 1 : 0);
            st.bind_int(13, c.train_seed);
          }
          st.bind_int(14, m.run_ids.begin()->second);
          st.bind_double(15, wall);
          st.bind_double(16, cpu_s);
          st.bind_text(17, analysis::utc_now_iso());
          st.bind_text(18, command);
          st.run();
        });
        state[r.cell] = State::kDone;
        ++sum.ran;
        done_cost += c.cost_s;
      } catch (const std::exception& e) {
        state[r.cell] = State::kFailed;
        ++sum.failed;
        fmt::print(stderr, "{}study: cell {}: merging its results failed: {}\n", tty ? "\n" : "",
                   c.label, e.what());
      }
    } else if (opt.stop && opt.stop->load()) {
      state[r.cell] = State::kFailed;
      ++sum.discarded;
    } else {
      state[r.cell] = State::kFailed;
      ++sum.failed;
      const std::string how = WIFEXITED(status) ? fmt::format("exit status {}", WEXITSTATUS(status))
                                                : fmt::format("signal {}", WTERMSIG(status));
      fmt::print(stderr, "{}study: cell {} failed ({}); its log {} ends:\n{}", tty ? "\n" : "",
                 c.label, how, r.log, last_lines(r.log, 4));
    }
    remove_db(r.part);
    draw(true);
  };

  draw(true);
  for (;;) {
    const bool stopping = opt.stop && opt.stop->load();
    if (!stopping) {
      while (static_cast<int>(running.size()) < opt.jobs) {
        // Longest expected first among the cells whose checkpoints exist.
        std::size_t best = n;
        for (std::size_t i = 0; i < n; ++i) {
          if (ready(i) && (best == n || plan.cells[i].cost_s > plan.cells[best].cost_s)) best = i;
        }
        if (best == n) break;
        const Cell& c = plan.cells[best];
        for (std::size_t d : c.deps) {
          if (!fs::exists(plan.cells[d].checkpoint)) {
            throw InputError(plan.cells[d].checkpoint, "", "",
                             fmt::format("checkpoint of finished cell {} is missing (was {} "
                                         "removed?); delete its study_cells row to train it again",
                                         plan.cells[d].label, plan.work_dir));
          }
        }
        Running r{best, Clock::now(), part_path(plan, c),
                  (fs::path(plan.work_dir) / fmt::format("{:016x}.log", des::fnv1a64(c.key))).string(),
                  /*signalled=*/false};
        remove_db(r.part);  // a part left by a killed study
        const pid_t pid = launch(opt, c, r.part, r.log);
        state[best] = State::kRunning;
        running.emplace(pid, std::move(r));
      }
    } else {
      for (auto& [pid, r] : running) {
        if (!r.signalled) {
          ::kill(pid, SIGTERM);
          r.signalled = true;
        }
      }
    }
    if (running.empty()) {
      // Nothing runs and nothing can start: done, stopped, or blocked by failed cells.
      for (std::size_t i = 0; i < n; ++i) {
        if (!stopping && state[i] == State::kPending && blocked(i)) {
          state[i] = State::kFailed;
          ++sum.blocked;
        }
      }
      bool any_ready = false;
      for (std::size_t i = 0; i < n; ++i) any_ready = any_ready || ready(i);
      if (stopping || !any_ready) break;
      continue;
    }
    int status = 0;
    struct rusage ru {};
    const pid_t pid = ::wait4(-1, &status, WNOHANG, &ru);
    if (pid > 0 && running.count(pid) != 0) {
      // CPU time (user + system) of the cell: its cost on a machine shared with others.
      const double cpu = double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                         1e-6 * double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
      finish_cell(pid, status, cpu);
      continue;
    }
    if (pid < 0 && errno != EINTR && errno != ECHILD) {
      throw std::runtime_error(fmt::format("waitpid failed: {}", std::strerror(errno)));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    draw(false);
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (state[i] == State::kElsewhere || (!opt.include.empty() && state[i] == State::kPending)) {
      ++sum.elsewhere;
    }
  }
  sum.interrupted = opt.stop && opt.stop->load();
  sum.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (!opt.quiet && tty) fmt::print(stderr, "\n");
  return sum;
}

}  // namespace cosearch::scenarios::study
