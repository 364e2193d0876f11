#pragma once

// A fresh directory under the system temp dir for one test, removed with everything in it.
#include <cstdlib>  // mkdtemp (POSIX, declared by <stdlib.h>)
#include <filesystem>
#include <string>

namespace cosearch::analysis::testing {

class TempDir {
 public:
  TempDir() {
    std::string tmpl =
        (std::filesystem::temp_directory_path() / "cosearch-analysis-XXXXXX").string();
    path_ = mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace cosearch::analysis::testing
