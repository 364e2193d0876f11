#include "scenarios/cluster/part_file.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <vector>

#include <unistd.h>

#include <fmt/format.h>

namespace cosearch::scenarios::cluster {

PartFile::PartFile(const std::string& tag) {
  const char* tmp = std::getenv("TMPDIR");
  std::string pattern = fmt::format("{}/cosearch-{}-XXXXXX", tmp && *tmp ? tmp : "/tmp", tag);
  std::vector<char> buf(pattern.begin(), pattern.end());
  buf.push_back('\0');
  const int fd = ::mkstemp(buf.data());
  if (fd < 0) {
    throw std::runtime_error(fmt::format("cannot create {}: {}", pattern, std::strerror(errno)));
  }
  ::close(fd);
  path_ = buf.data();
}

PartFile::PartFile(const std::string& tag, const std::string& bytes) : PartFile(tag) {
  std::ofstream out(path_, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error(fmt::format("cannot write {}", path_));
}

PartFile::~PartFile() {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
    std::filesystem::remove(path_ + suffix, ec);
  }
}

std::string PartFile::read() const {
  std::ifstream in(path_, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("cannot read {}", path_));
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace cosearch::scenarios::cluster
