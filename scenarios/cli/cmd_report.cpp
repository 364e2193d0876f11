// `cosearch report DB --out DIR`: draws the paper's figures from a results database by running
// analysis/report.py (Python 3 with matplotlib) with the same arguments. The C++ side never
// links a plotting library; it finds the script and an interpreter and passes its exit status
// through (0 written, 1 plotting failed, 2 bad input such as a foreign database file).
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>
#include <sys/wait.h>
#include <system_error>
#include <unistd.h>
#include <vector>

#include <fmt/format.h>

#include "scenarios/cli/cli.h"

#ifndef COSEARCH_REPORT_SCRIPT
#define COSEARCH_REPORT_SCRIPT ""
#endif

namespace cosearch::scenarios {
namespace {

namespace fs = std::filesystem;

/// The report script: the source tree's analysis/report.py (fixed at build time), else
/// ../share/cosearch/report.py next to the binary (an installed tree). Empty if neither exists.
std::string find_report_script() {
  std::error_code ec;
  const fs::path built_in = COSEARCH_REPORT_SCRIPT;
  if (!built_in.empty() && fs::is_regular_file(built_in, ec)) return built_in.string();
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed =
        self.parent_path().parent_path() / "share" / "cosearch" / "report.py";
    if (fs::is_regular_file(installed, ec)) return installed.string();
  }
  return {};
}

/// Debian's /usr/bin/python3 (where python3-matplotlib installs) when present, else the
/// first python3 on PATH.
std::string find_python() {
  if (::access("/usr/bin/python3", X_OK) == 0) return "/usr/bin/python3";
  return "python3";
}

}  // namespace

int cmd_report(const std::vector<std::string>& args) {
  const std::string script = find_report_script();
  if (script.empty()) {
    fmt::print(stderr,
               "error: cosearch report: analysis/report.py not found (looked for '{}' and "
               "../share/cosearch/report.py next to the binary)\n",
               COSEARCH_REPORT_SCRIPT);
    return 1;
  }
  const std::string python = find_python();
  std::vector<std::string> argv_strings = {python, script};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  argv.reserve(argv_strings.size() + 1);
  for (std::string& s : argv_strings) argv.push_back(s.data());
  argv.push_back(nullptr);

  const pid_t pid = ::fork();
  if (pid < 0) {
    fmt::print(stderr, "error: cosearch report: fork failed: {}\n", std::strerror(errno));
    return 1;
  }
  if (pid == 0) {
    ::execvp(argv[0], argv.data());
    fmt::print(stderr, "error: cosearch report: cannot run {}: {}\n", python, std::strerror(errno));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      fmt::print(stderr, "error: cosearch report: waitpid failed: {}\n", std::strerror(errno));
      return 1;
    }
  }
  if (WIFEXITED(status)) {
    const int code = WEXITSTATUS(status);
    return code == 127 ? 1 : code;
  }
  fmt::print(stderr, "error: cosearch report: {} ended by signal {}\n", python, WTERMSIG(status));
  return 1;
}

}  // namespace cosearch::scenarios
