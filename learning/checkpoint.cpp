#include "learning/checkpoint.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <iterator>
#include <sstream>
#include <unistd.h>

#include <Eigen/Core>

#include "learning/error.h"

namespace cosearch::learning {
namespace {
constexpr char kMagic[8] = {'C', 'S', 'L', 'E', 'A', 'R', 'N', '\0'};
}

CheckpointWriter::CheckpointWriter() {
  raw(kMagic, sizeof kMagic);
  u32(kCheckpointVersion);
}

void CheckpointWriter::str(std::string_view s) {
  i64(static_cast<std::int64_t>(s.size()));
  raw(s.data(), s.size());
}

void CheckpointWriter::matrix(const MatrixF& m) {
  i64(m.rows());
  i64(m.cols());
  raw(m.data(), sizeof(float) * static_cast<std::size_t>(m.size()));
}

void CheckpointWriter::matrix_half(const MatrixF& m) {
  i64(m.rows());
  i64(m.cols());
  for (Eigen::Index k = 0; k < m.size(); ++k) {
    const std::uint16_t bits = Eigen::numext::bit_cast<std::uint16_t>(Eigen::half(m.data()[k]));
    raw(&bits, sizeof bits);
  }
}

void CheckpointWriter::ints(const std::vector<int>& v) {
  i64(static_cast<std::int64_t>(v.size()));
  for (int x : v) i64(x);
}

void CheckpointWriter::rng(const Rng& r) {
  const Rng::State s = r.state();
  for (std::uint64_t w : s.s) i64(static_cast<std::int64_t>(w));
  f64(s.cached_normal);
  u32(s.has_cached_normal ? 1 : 0);
}

void CheckpointWriter::save(const std::string& path) const {
  // Written beside the target, flushed, then renamed over it (atomic within one file
  // system): a failure (disk full) or a kill mid-way leaves the previous checkpoint whole.
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const auto fail = [&](const char* what) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw Error("checkpoint " + path + ": " + what + ": " + why +
                " (the previous checkpoint, if any, is unchanged)");
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("cannot open a temporary file beside it for writing");
  std::size_t done = 0;
  while (done < buf_.size()) {
    const ssize_t n = ::write(fd, buf_.data() + done, buf_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      fail("write failed");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    fail("write failed");
  }
  if (::close(fd) != 0) fail("write failed");
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot rename the temporary file over it");
}

CheckpointReader CheckpointReader::open(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error("checkpoint " + path + ": cannot open");
  std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return CheckpointReader(std::move(bytes), path);
}

CheckpointReader::CheckpointReader(std::string bytes, std::string origin)
    : buf_{std::move(bytes)}, origin_{std::move(origin)} {
  char magic[8];
  if (buf_.size() < sizeof magic + 4) fail("too short to be a checkpoint");
  raw(magic, sizeof magic);
  if (std::memcmp(magic, kMagic, sizeof magic) != 0) fail("not a cosearch learner checkpoint");
  const std::uint32_t version = u32();
  if (version != kCheckpointVersion) {
    fail("format version " + std::to_string(version) + ", this build reads version " +
         std::to_string(kCheckpointVersion));
  }
}

void CheckpointReader::fail(const std::string& what) const {
  throw Error("checkpoint " + origin_ + ": " + what);
}

void CheckpointReader::raw(void* p, std::size_t n) {
  if (buf_.size() - pos_ < n) fail("truncated (needs " + std::to_string(n) + " more bytes)");
  std::memcpy(p, buf_.data() + pos_, n);
  pos_ += n;
}

std::uint32_t CheckpointReader::u32() {
  std::uint32_t v;
  raw(&v, sizeof v);
  return v;
}

std::int64_t CheckpointReader::i64() {
  std::int64_t v;
  raw(&v, sizeof v);
  return v;
}

double CheckpointReader::f64() {
  double v;
  raw(&v, sizeof v);
  return v;
}

std::string CheckpointReader::str() {
  const std::int64_t n = i64();
  if (n < 0 || static_cast<std::size_t>(n) > buf_.size() - pos_) fail("bad string length");
  std::string s(static_cast<std::size_t>(n), '\0');
  raw(s.data(), s.size());
  return s;
}

void CheckpointReader::tag(std::string_view name) {
  const std::string got = str();
  if (got != name) fail("expected section '" + std::string(name) + "', found '" + got + "'");
}

void CheckpointReader::expect_shape(const MatrixF& m, const std::string& what) {
  const std::int64_t rows = i64();
  const std::int64_t cols = i64();
  if (rows != m.rows() || cols != m.cols()) {
    std::ostringstream os;
    os << what << " has shape " << rows << "x" << cols << ", expected " << m.rows() << "x"
       << m.cols();
    fail(os.str());
  }
}

void CheckpointReader::matrix_into(MatrixF& m, const std::string& what) {
  expect_shape(m, what);
  raw(m.data(), sizeof(float) * static_cast<std::size_t>(m.size()));
}

void CheckpointReader::matrix_half_into(MatrixF& m, const std::string& what) {
  expect_shape(m, what);
  for (Eigen::Index k = 0; k < m.size(); ++k) {
    std::uint16_t bits = 0;
    raw(&bits, sizeof bits);
    m.data()[k] = static_cast<float>(Eigen::numext::bit_cast<Eigen::half>(bits));
  }
}

std::vector<int> CheckpointReader::ints() {
  const std::int64_t n = i64();
  if (n < 0 || n > 1 << 20) fail("bad list length");
  std::vector<int> v(static_cast<std::size_t>(n));
  for (int& x : v) x = static_cast<int>(i64());
  return v;
}

void CheckpointReader::rng(Rng& r) {
  Rng::State s{};
  for (std::uint64_t& w : s.s) w = static_cast<std::uint64_t>(i64());
  s.cached_normal = f64();
  s.has_cached_normal = u32() != 0;
  r.set_state(s);
}

void CheckpointReader::expect_i64(std::int64_t expected, const std::string& what) {
  const std::int64_t got = i64();
  if (got != expected) {
    fail(what + " is " + std::to_string(got) + ", expected " + std::to_string(expected));
  }
}

}  // namespace cosearch::learning
